# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""numba's ``njit`` with its on-disk cache where one can be written, in memory where not.

numba keeps compiled code in the package's ``__pycache__`` or, if that cannot be written, in
the user's cache folder; ``NUMBA_CACHE_DIR`` overrides both. When no such folder can be written
(a read-only install tree and no home folder, say) ``njit(cache=True)`` raises at import, which
would stop every node that imports the kernel. :func:`njit_cached` then compiles without the
cache (once per process, on the first call) and warns once per function.
"""

from __future__ import annotations

from typing import Callable
import warnings

import numba


def njit_cached(fn: Callable) -> Callable:
    """Return ``numba.njit(cache=True)(fn)``, or ``numba.njit(fn)`` where nothing can be cached."""
    try:
        return numba.njit(cache=True)(fn)
    except RuntimeError as exc:          # numba: "cannot cache function ...: no locator ..."
        warnings.warn(f'{fn.__qualname__} is compiled without an on-disk cache ({exc}); '
                      'set NUMBA_CACHE_DIR to a writable folder to keep it between runs',
                      RuntimeWarning, stacklevel=2)
        return numba.njit(fn)
