# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The console's web server: one page, a WebSocket, the operator API. ROS-free.

aiohttp on the asyncio loop. The ROS side (:mod:`darkstore_console.console_node`)
hands messages in with ``loop.call_soon_threadsafe(server.ingest_batch, ...)``
and offers the graph's interfaces through a
:class:`~darkstore_console.actions.Backend`; this module never imports rclpy,
so it is tested with a fake backend as well as with the graph.

This module is the read side (the page, the snapshots, bags, replay, who is
asking); :mod:`darkstore_console.live` sends the pages the newest state at a
capped rate; :mod:`darkstore_console.actions` is the write side (the ``POST``
routes).

Routes (a token is ``Authorization: Bearer <token>``; the WebSocket takes
``?token=`` as browsers cannot set headers on it):

=========================================  ========  =================================
route                                      role      what
=========================================  ========  =================================
``GET /``, ``/static/*``                   none      the page and its assets
``GET /ws``                                viewer    live layout + state
``GET /api/state``                         viewer    the state snapshot (JSON)
``GET /api/layout``                        viewer    the layout the page draws
``GET /api/audit``                         viewer    the latest audit entries
``GET /api/bags``, ``/api/replay?bag=``    viewer    recorded bags, one as frames
``POST /api/pick_lists``                   operator  submit (``execute_pick_list`` goal,
                                                     else publish on ``pick_list``)
``POST /api/pick_lists/{id}/cancel``       operator  ``cancel_pick_list`` service
``POST /api/robots/pause``                 operator  ``set_robot_paused`` service
``POST /api/upload``                       admin     upload a log, validate, re-slot
=========================================  ========  =================================

A refused request is 401 (no or unknown token) or 403 (role too low) with
``{"error": reason}``; bad input is 400, an upload over the limit 413, an
upload that fails validation 422 (the report says why; nothing changes), a
missing interface of the graph 503. Every accepted action is audited.
"""

from __future__ import annotations

import asyncio
from dataclasses import dataclass
import json
from pathlib import Path
import time
from typing import Any, Iterable

from aiohttp import web

from darkstore_console.actions import Backend, error, OperatorApi
from darkstore_console.auth import AuditLog, AuthError, Principal, TokenStore
from darkstore_console.live import LiveFeed
from darkstore_console.replay import apply, list_bags, replay_frames, resolve_bag
from darkstore_console.state import ConsoleState


@dataclass
class ServerConfig:
    """Settings of one console server."""

    state_dir: Path
    bag_dir: Path
    web_dir: Path
    rate: float = 20.0
    max_upload_bytes: int = 200 * 1024 * 1024

    def __post_init__(self) -> None:
        if not 0 < self.rate <= 200:
            raise ValueError(f'rate must be in (0, 200] updates per second, got {self.rate}')
        if self.max_upload_bytes < 1:
            raise ValueError('max_upload_bytes must be positive')


class ConsoleServer:
    """State, tokens, audit log, live feed and operator API behind one aiohttp application."""

    def __init__(self, config: ServerConfig, backend: Backend,
                 state: ConsoleState | None = None) -> None:
        self.config = config
        self.state = state or ConsoleState()
        self.tokens = TokenStore(config.state_dir / 'tokens.json')
        self.audit = AuditLog(config.state_dir / 'audit.jsonl')
        self.feed = LiveFeed(self.state_text, lambda: self.state.layout, config.rate)
        self.ops = OperatorApi(backend, self.audit, config.state_dir / 'uploads',
                               config.max_upload_bytes, self.principal, self.feed.changed)
        self._cache: tuple[tuple[int, int, int], str] | None = None

    # ------------------------------------------------------------ input
    def ingest(self, topic: str, msg: Any, received: float) -> None:
        """Fold one graph message into the state (on the loop thread)."""
        if apply(self.state, topic, msg, received):
            self.feed.changed()

    def ingest_batch(self, batch: Iterable[tuple[str, Any, float]]) -> None:
        """Fold messages ``(topic, msg, received)`` in, in order (one wake-up of the loop)."""
        folded = False
        for topic, msg, received in batch:
            folded = apply(self.state, topic, msg, received) or folded
        if folded:
            self.feed.changed()

    # ------------------------------------------------------------- app
    def app(self) -> web.Application:
        """Return the aiohttp application."""
        app = web.Application(client_max_size=self.config.max_upload_bytes + 1024 * 1024)
        app.add_routes([
            web.get('/', self.index), web.get('/ws', self.websocket),
            web.get('/api/state', self.get_state), web.get('/api/layout', self.get_layout),
            web.get('/api/audit', self.get_audit), web.get('/api/bags', self.get_bags),
            web.get('/api/replay', self.get_replay),
            *self.ops.routes(),
            web.static('/static', self.config.web_dir),
        ])
        app.on_cleanup.append(lambda _app: self.feed.stop())
        return app

    def principal(self, request: web.Request, role: str, action: str) -> Principal:
        """Return who sent ``request``; :class:`AuthError` when refused."""
        header = request.headers.get('Authorization', '')
        token = header[7:].strip() if header.lower().startswith('bearer ') else None
        if token is None and request.path == '/ws':
            token = request.query.get('token')
        who = self.tokens.authenticate(token)
        TokenStore.require(who, role, action)
        return who

    async def index(self, request: web.Request) -> web.StreamResponse:
        """Serve the page (it holds no data: everything comes over the WebSocket)."""
        return web.FileResponse(self.config.web_dir / 'index.html')

    def state_text(self) -> str:
        """Return the state message as JSON text, rendered once per change."""
        key = (self.state.version, self.audit.version, self.ops.version)
        if self._cache is None or self._cache[0] != key:
            snap = self.state.snapshot()
            snap['lists'] = self.ops.annotate(snap['lists'])
            snap['audit'] = list(self.audit.recent)[-25:][::-1]
            snap['jobs'] = list(self.ops.jobs)[::-1]
            snap['paused'] = dict(self.ops.paused)
            snap['type'] = 'state'
            snap['rendered'] = time.time()
            # allow_nan=False: a NaN that slipped in fails here, loudly, not in every page
            self._cache = (key, json.dumps(snap, separators=(',', ':'), allow_nan=False))
        return self._cache[1]

    async def websocket(self, request: web.Request) -> web.StreamResponse:
        """Live updates: the layout and the latest state, at most ``rate`` per second."""
        try:
            who = self.principal(request, 'viewer', 'view the console')
        except AuthError as exc:
            return error(exc.status, exc.reason)
        ws = web.WebSocketResponse(heartbeat=20.0)
        await ws.prepare(request)
        await self.feed.serve(ws, {'type': 'hello', 'who': who.label, 'role': who.role,
                                   'rate': self.config.rate})
        return ws

    async def get_state(self, request: web.Request) -> web.Response:
        """Return the state snapshot."""
        try:
            self.principal(request, 'viewer', 'view the console')
        except AuthError as exc:
            return error(exc.status, exc.reason)
        return web.Response(text=self.state_text(), content_type='application/json')

    async def get_layout(self, request: web.Request) -> web.Response:
        """Return the layout the page draws (404 until one arrived)."""
        try:
            self.principal(request, 'viewer', 'view the console')
        except AuthError as exc:
            return error(exc.status, exc.reason)
        if self.state.layout is None:
            return error(404, 'no layout received from the graph yet')
        return web.json_response(self.state.layout)

    async def get_audit(self, request: web.Request) -> web.Response:
        """Return the latest audit entries, newest first."""
        try:
            self.principal(request, 'viewer', 'view the audit log')
        except AuthError as exc:
            return error(exc.status, exc.reason)
        return web.json_response(list(self.audit.recent)[::-1])

    async def get_bags(self, request: web.Request) -> web.Response:
        """List the bags under the bag folder."""
        try:
            self.principal(request, 'viewer', 'list bags')
        except AuthError as exc:
            return error(exc.status, exc.reason)
        return web.json_response({'root': str(self.config.bag_dir),
                                  'bags': list_bags(self.config.bag_dir)})

    async def get_replay(self, request: web.Request) -> web.Response:
        """One bag as console frames."""
        try:
            self.principal(request, 'viewer', 'replay bags')
            path = resolve_bag(self.config.bag_dir, request.query.get('bag', ''))
        except AuthError as exc:
            return error(exc.status, exc.reason)
        except FileNotFoundError as exc:
            return error(404, str(exc))
        except ValueError as exc:
            return error(400, str(exc))
        loop = asyncio.get_running_loop()
        try:
            frames = await loop.run_in_executor(None, replay_frames, path)
        except ValueError as exc:
            return error(422, str(exc))
        return web.json_response(frames, dumps=lambda d: json.dumps(d, separators=(',', ':')))
