# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""darkstore_console: the operator's web console and the Foxglove bridge of the graph."""
