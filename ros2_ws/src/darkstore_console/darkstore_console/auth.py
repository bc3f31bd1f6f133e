# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Roles, tokens (stored hashed) and the audit log of the console. ROS-free.

Three roles, each allowed what the one below may do and more:

* ``viewer``: sees the page, the state, the audit log and recorded bags;
* ``operator``: submits and cancels pick-lists, pauses and resumes robots;
* ``admin``: uploads transaction logs and re-slots the store.

A token is 32 random bytes (URL-safe text) shown once when created
(``darkstore console --create-token ROLE``); the token file keeps only its
SHA-256 (a token is random, so a salt adds nothing), its role, a label and
the creation time. The audit log is JSON Lines: one accepted action per line
(who, what, when, the outcome).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
import hashlib
import hmac
import json
import os
from pathlib import Path
import secrets
import time
from typing import Any

ROLES = ('viewer', 'operator', 'admin')
"""Roles from least to most allowed."""


def default_state_dir() -> Path:
    """Return ``$ROS_HOME/darkstore/console`` (``~/.ros/darkstore/console`` by default)."""
    ros_home = os.environ.get('ROS_HOME') or str(Path.home() / '.ros')
    return Path(ros_home) / 'darkstore' / 'console'


def _digest(token: str) -> str:
    return hashlib.sha256(token.encode()).hexdigest()


@dataclass(frozen=True)
class Principal:
    """Who made a request: the token's label and role."""

    label: str
    role: str

    def may(self, role: str) -> bool:
        """Return whether this principal has ``role`` or a stronger one."""
        return ROLES.index(self.role) >= ROLES.index(role)


class AuthError(Exception):
    """A refused request: ``status`` is 401 (who are you?) or 403 (not allowed)."""

    def __init__(self, status: int, reason: str) -> None:
        super().__init__(reason)
        self.status = status
        self.reason = reason


class TokenStore:
    """The token file: ``{"tokens": [{"sha256", "role", "label", "created"}]}``."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._entries: list[dict[str, Any]] = []
        self._mtime: float | None = None
        self.reload()

    def reload(self) -> None:
        """Read the file again if it changed (tokens created while the console runs)."""
        try:
            mtime = self.path.stat().st_mtime
        except FileNotFoundError:
            self._entries, self._mtime = [], None
            return
        if mtime == self._mtime:
            return
        try:
            doc = json.loads(self.path.read_text())
            entries = doc['tokens']
            if not isinstance(entries, list):
                raise TypeError('"tokens" is not a list')
        except (ValueError, KeyError, TypeError) as exc:
            raise ValueError(f'token file {self.path} is not valid: {exc}') from None
        self._entries, self._mtime = entries, mtime

    def create(self, role: str, label: str = '') -> str:
        """Add a token for ``role`` and return it (the only time it is seen in clear)."""
        if role not in ROLES:
            raise ValueError(f'unknown role {role!r}; expected one of {", ".join(ROLES)}')
        self.reload()
        token = secrets.token_urlsafe(32)
        label = label or f'{role}-{len(self._entries) + 1}'
        if any(e.get('label') == label for e in self._entries):
            raise ValueError(f'a token labelled {label!r} exists already')
        self._entries.append({'sha256': _digest(token), 'role': role, 'label': label,
                              'created': time.strftime('%Y-%m-%dT%H:%M:%SZ', time.gmtime())})
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_suffix('.tmp')
        tmp.write_text(json.dumps({'tokens': self._entries}, indent=1) + '\n')
        os.chmod(tmp, 0o600)
        tmp.replace(self.path)
        self._mtime = self.path.stat().st_mtime
        return token

    def __len__(self) -> int:
        """Return how many tokens exist."""
        return len(self._entries)

    def authenticate(self, token: str | None) -> Principal:
        """Return who ``token`` is, or raise :class:`AuthError` (401) with the reason."""
        if not token:
            raise AuthError(401, 'no token: send "Authorization: Bearer <token>" '
                                 '(create one with `darkstore console --create-token ROLE`)')
        self.reload()
        digest = _digest(token)
        for entry in self._entries:
            if hmac.compare_digest(str(entry.get('sha256', '')), digest):
                role = entry.get('role')
                if role not in ROLES:
                    raise AuthError(401, f'token has an unknown role {role!r}')
                return Principal(str(entry.get('label', '')), role)
        raise AuthError(401, 'unknown token')

    @staticmethod
    def require(principal: Principal, role: str, action: str) -> None:
        """Raise :class:`AuthError` (403) unless ``principal`` may act as ``role``."""
        if not principal.may(role):
            raise AuthError(403, f'role {principal.role} may not {action} (needs {role})')


class AuditLog:
    """Accepted actions, appended to a JSON Lines file; the latest kept in memory."""

    def __init__(self, path: str | Path, keep: int = 200) -> None:
        self.path = Path(path)
        self.recent: deque[dict[str, Any]] = deque(maxlen=keep)
        self.version = 0
        if self.path.is_file():
            for line in self.path.read_text().splitlines()[-keep:]:
                try:
                    self.recent.append(json.loads(line))
                except ValueError:
                    continue  # a torn last line from a crash

    def write(self, who: Principal, action: str, detail: dict[str, Any],
              outcome: str) -> dict[str, Any]:
        """Append one entry (who, what, when, outcome) and return it."""
        entry = {'when': time.strftime('%Y-%m-%dT%H:%M:%SZ', time.gmtime()),
                 'who': who.label, 'role': who.role, 'action': action, 'detail': detail,
                 'outcome': outcome}
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with open(self.path, 'a') as f:
            f.write(json.dumps(entry, default=str) + '\n')
        self.recent.append(entry)
        self.version += 1
        return entry
