# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The console's web server: one page, a WebSocket, the operator API. ROS-free.

aiohttp on the asyncio loop. The ROS side (:mod:`darkstore_console.console_node`)
hands messages in with ``loop.call_soon_threadsafe(server.ingest, ...)`` and
offers the graph's interfaces through a :class:`Backend`; this module never
imports rclpy, so it is tested with a fake backend as well as with the graph.

Live updates: each WebSocket client gets the layout when it connects or
changes, and the latest state at most ``rate`` times a second, only when
something changed, and only after it acknowledged (``ack``) the previous one.
A slow client is sent less often, never a backlog: the state is rendered once
per change and every client takes the newest one.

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
``POST /api/pick_lists``                   operator  submit (publish on ``pick_list``)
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
from collections import deque
from dataclasses import dataclass
import itertools
import json
import math
from pathlib import Path
import shutil
import time
from typing import Any, Callable, Protocol

from aiohttp import web, WSMsgType

from darkstore_console.auth import AuditLog, AuthError, Principal, TokenStore
from darkstore_console.replay import apply, list_bags, replay_frames, resolve_bag
from darkstore_console.state import ConsoleState
from darkstore_console.uploads import new_upload_dir, safe_file_name, validate_upload

MAX_ID_LENGTH = 128
ACK_TIMEOUT = 5.0
"""Seconds to wait for a page's ``ack`` before sending it the newest state anyway."""


class BackendError(Exception):
    """The graph could not do what was asked: ``status`` (e.g. 503) and the reason."""

    def __init__(self, status: int, reason: str) -> None:
        super().__init__(reason)
        self.status = status
        self.reason = reason


class Backend(Protocol):
    """The graph's interfaces, as the console node offers them (all awaitable)."""

    async def submit(self, pick_list: dict[str, Any]) -> str:
        """Publish a pick-list; return a short note."""

    async def cancel(self, pick_list_id: str) -> dict[str, Any]:
        """Call ``cancel_pick_list``; return ``{"success", "message"}``."""

    async def pause(self, robot_id: str, paused: bool) -> dict[str, Any]:
        """Call ``set_robot_paused``; return ``{"success", "message"}``."""

    async def recompute(self, data_dir: str, fmt: str, n_skus: int,
                        progress: Callable[[str, float, float], None] | None = None
                        ) -> dict[str, Any]:
        """Slot again from ``data_dir``; ``progress(stage, share, best)`` on the loop thread."""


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


def parse_pick_list(doc: Any) -> dict[str, Any]:
    """Check the shape of a submitted pick-list; ``ValueError`` with the reason.

    ``{"id": str, "skus": [int, ...], "quantities": [int, ...], "robot_id": str,
    "priority": 0 | 1 | 2}``; only ``skus`` is required. What the SKUs mean
    (stored, reachable, duplicates) is the picker's check: it answers on
    ``pick_list_status``.
    """
    if not isinstance(doc, dict):
        raise ValueError('expected a JSON object')
    skus = doc.get('skus')
    if not isinstance(skus, list) or not all(isinstance(s, int) and not isinstance(s, bool)
                                             for s in skus):
        raise ValueError('"skus" must be a list of integer product ids')
    qty = doc.get('quantities', [])
    if not isinstance(qty, list) or not all(isinstance(q, int) and q >= 0 for q in qty):
        raise ValueError('"quantities" must be a list of non-negative integers')
    pid = doc.get('id') or f'console-{int(time.time() * 1000)}'
    if not isinstance(pid, str) or len(pid) > MAX_ID_LENGTH:
        raise ValueError(f'"id" must be a string of at most {MAX_ID_LENGTH} characters')
    robot = doc.get('robot_id', '')
    if not isinstance(robot, str):
        raise ValueError('"robot_id" must be a string')
    priority = doc.get('priority', 1)
    if priority not in (0, 1, 2):
        raise ValueError('"priority" must be 0 (low), 1 (normal) or 2 (high)')
    return {'id': pid, 'skus': skus, 'quantities': qty, 'robot_id': robot,
            'priority': priority}


def _finite(value: Any) -> Any:
    """Return ``value``, or None for a NaN or infinite float (JSON has neither)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _error(status: int, reason: str, **extra: Any) -> web.Response:
    return web.json_response({'error': reason, **extra}, status=status)


class ConsoleServer:
    """State, tokens, audit log and backend behind one aiohttp application."""

    def __init__(self, config: ServerConfig, backend: Backend,
                 state: ConsoleState | None = None) -> None:
        self.config = config
        self.backend = backend
        self.state = state or ConsoleState()
        self.tokens = TokenStore(config.state_dir / 'tokens.json')
        self.audit = AuditLog(config.state_dir / 'audit.jsonl')
        self.jobs: deque[dict[str, Any]] = deque(maxlen=10)
        self.paused: dict[str, bool] = {}
        """Robot -> paused, as this console last set it (the picker publishes no such state)."""
        self.jobs_version = 0
        self._job_ids = itertools.count(1)
        self._clients: set[asyncio.Event] = set()
        self._cache: tuple[tuple[int, int, int], str] | None = None
        self._tasks: set[asyncio.Task] = set()
        self.sent = 0

    # ------------------------------------------------------------ input
    def ingest(self, topic: str, msg: Any, received: float) -> None:
        """Fold one graph message into the state (on the loop thread) and wake the clients."""
        if apply(self.state, topic, msg, received):
            self._wake()

    def _wake(self) -> None:
        for event in self._clients:
            event.set()

    # ------------------------------------------------------------- app
    def app(self) -> web.Application:
        """Return the aiohttp application."""
        app = web.Application(client_max_size=self.config.max_upload_bytes + 1024 * 1024)
        app.add_routes([
            web.get('/', self.index), web.get('/ws', self.websocket),
            web.get('/api/state', self.get_state), web.get('/api/layout', self.get_layout),
            web.get('/api/audit', self.get_audit), web.get('/api/bags', self.get_bags),
            web.get('/api/replay', self.get_replay),
            web.post('/api/pick_lists', self.post_pick_list),
            web.post('/api/pick_lists/{pid}/cancel', self.post_cancel),
            web.post('/api/robots/pause', self.post_pause),
            web.post('/api/upload', self.post_upload),
            web.static('/static', self.config.web_dir),
        ])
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
        key = (self.state.version, self.audit.version, self.jobs_version)
        if self._cache is None or self._cache[0] != key:
            snap = self.state.snapshot()
            snap['audit'] = list(self.audit.recent)[-25:][::-1]
            snap['jobs'] = list(self.jobs)[::-1]
            snap['paused'] = dict(self.paused)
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
            return _error(exc.status, exc.reason)
        ws = web.WebSocketResponse(heartbeat=20.0)
        await ws.prepare(request)
        event = asyncio.Event()
        event.set()
        acked = asyncio.Event()
        acked.set()
        self._clients.add(event)
        period = 1.0 / self.config.rate
        sender = asyncio.ensure_future(self._send_loop(ws, who, event, acked, period))
        try:
            async for msg in ws:
                if msg.type == WSMsgType.ERROR:
                    break
                if msg.type == WSMsgType.TEXT and msg.data == 'ack':
                    acked.set()
        finally:
            self._clients.discard(event)
            sender.cancel()
        return ws

    async def _send_loop(self, ws: web.WebSocketResponse, who: Principal,
                         event: asyncio.Event, acked: asyncio.Event, period: float) -> None:
        """Send the newest state when it changed, at most once per ``period``.

        One state message is in flight at a time: the page answers ``ack`` when it
        has drawn one, and only then gets the next (the newest, whatever came in
        between), so neither socket buffers nor the page's event queue fill up.
        """
        sent_layout = None
        sent_key = None
        await ws.send_str(json.dumps({'type': 'hello', 'who': who.label, 'role': who.role,
                                      'rate': self.config.rate}))
        try:
            while not ws.closed:
                await event.wait()
                try:
                    await asyncio.wait_for(acked.wait(), ACK_TIMEOUT)
                except asyncio.TimeoutError:
                    pass  # a page that never acks (an old one) still gets one a while
                event.clear()
                started = time.monotonic()
                layout = self.state.layout
                if layout is not None and layout['hash'] != sent_layout:
                    await ws.send_str(json.dumps({'type': 'layout', 'layout': layout},
                                                 separators=(',', ':')))
                    sent_layout = layout['hash']
                text = self.state_text()
                if self._cache[0] != sent_key:
                    sent_key = self._cache[0]
                    acked.clear()
                    await ws.send_str(text)
                    self.sent += 1
                await asyncio.sleep(max(0.0, period - (time.monotonic() - started)))
        except (ConnectionResetError, RuntimeError):
            return  # the client went away mid-send

    async def get_state(self, request: web.Request) -> web.Response:
        """Return the state snapshot."""
        try:
            self.principal(request, 'viewer', 'view the console')
        except AuthError as exc:
            return _error(exc.status, exc.reason)
        return web.Response(text=self.state_text(), content_type='application/json')

    async def get_layout(self, request: web.Request) -> web.Response:
        """Return the layout the page draws (404 until one arrived)."""
        try:
            self.principal(request, 'viewer', 'view the console')
        except AuthError as exc:
            return _error(exc.status, exc.reason)
        if self.state.layout is None:
            return _error(404, 'no layout received from the graph yet')
        return web.json_response(self.state.layout)

    async def get_audit(self, request: web.Request) -> web.Response:
        """Return the latest audit entries, newest first."""
        try:
            self.principal(request, 'viewer', 'view the audit log')
        except AuthError as exc:
            return _error(exc.status, exc.reason)
        return web.json_response(list(self.audit.recent)[::-1])

    async def get_bags(self, request: web.Request) -> web.Response:
        """List the bags under the bag folder."""
        try:
            self.principal(request, 'viewer', 'list bags')
        except AuthError as exc:
            return _error(exc.status, exc.reason)
        return web.json_response({'root': str(self.config.bag_dir),
                                  'bags': list_bags(self.config.bag_dir)})

    async def get_replay(self, request: web.Request) -> web.Response:
        """One bag as console frames."""
        try:
            self.principal(request, 'viewer', 'replay bags')
            path = resolve_bag(self.config.bag_dir, request.query.get('bag', ''))
        except AuthError as exc:
            return _error(exc.status, exc.reason)
        except FileNotFoundError as exc:
            return _error(404, str(exc))
        except ValueError as exc:
            return _error(400, str(exc))
        loop = asyncio.get_running_loop()
        try:
            frames = await loop.run_in_executor(None, replay_frames, path)
        except ValueError as exc:
            return _error(422, str(exc))
        return web.json_response(frames, dumps=lambda d: json.dumps(d, separators=(',', ':')))

    # ---------------------------------------------------------- actions
    async def _json_body(self, request: web.Request) -> Any:
        try:
            return await request.json()
        except ValueError:
            raise ValueError('the request body is not JSON') from None

    async def post_pick_list(self, request: web.Request) -> web.Response:
        """Submit a pick-list: it is published on ``pick_list``."""
        try:
            who = self.principal(request, 'operator', 'submit pick-lists')
            pick_list = parse_pick_list(await self._json_body(request))
            note = await self.backend.submit(pick_list)
        except AuthError as exc:
            return _error(exc.status, exc.reason)
        except ValueError as exc:
            return _error(400, str(exc))
        except BackendError as exc:
            return _error(exc.status, exc.reason)
        self.audit.write(who, 'submit pick-list', pick_list, note)
        self._wake()
        return web.json_response({'id': pick_list['id'], 'message': note}, status=202)

    async def post_cancel(self, request: web.Request) -> web.Response:
        """Cancel a pick-list through the picker's ``cancel_pick_list`` service."""
        pid = request.match_info['pid']
        try:
            who = self.principal(request, 'operator', 'cancel pick-lists')
            result = await self.backend.cancel(pid)
        except AuthError as exc:
            return _error(exc.status, exc.reason)
        except BackendError as exc:
            return _error(exc.status, exc.reason)
        self.audit.write(who, 'cancel pick-list', {'id': pid},
                         ('ok: ' if result['success'] else 'refused: ') + result['message'])
        self._wake()
        return web.json_response(result, status=200 if result['success'] else 409)

    async def post_pause(self, request: web.Request) -> web.Response:
        """Pause or resume a robot through ``set_robot_paused``."""
        try:
            who = self.principal(request, 'operator', 'pause robots')
            doc = await self._json_body(request)
            if not isinstance(doc, dict) or not isinstance(doc.get('paused'), bool):
                raise ValueError('expected {"robot_id": str, "paused": true|false}')
            robot = doc.get('robot_id', '')
            if not isinstance(robot, str):
                raise ValueError('"robot_id" must be a string')
            result = await self.backend.pause(robot, doc['paused'])
        except AuthError as exc:
            return _error(exc.status, exc.reason)
        except ValueError as exc:
            return _error(400, str(exc))
        except BackendError as exc:
            return _error(exc.status, exc.reason)
        if result['success']:
            self.paused[robot] = doc['paused']
            self.jobs_version += 1  # the state message carries it
        action = 'pause robot' if doc['paused'] else 'resume robot'
        self.audit.write(who, action, {'robot_id': robot},
                         ('ok: ' if result['success'] else 'refused: ') + result['message'])
        self._wake()
        return web.json_response(result, status=200 if result['success'] else 409)

    async def post_upload(self, request: web.Request) -> web.Response:
        """Upload a transaction log (multipart), validate it, then re-slot in the background.

        Fields: ``format`` (``instacart`` | ``csv``), optional ``n_skus``, and the
        ``.csv`` files. Answers 202 with the job (progress on the page) when the
        files are valid, 422 with the validation report when they are not.
        """
        try:
            who = self.principal(request, 'admin', 'upload transaction logs')
        except AuthError as exc:
            return _error(exc.status, exc.reason)
        if not request.content_type.startswith('multipart/'):
            return _error(400, 'expected multipart/form-data with the .csv files')
        folder = new_upload_dir(self.config.state_dir / 'uploads')
        try:
            fields, files = await self._receive_files(request, folder)
            fmt = fields.get('format', 'instacart')
            n_skus = int(fields.get('n_skus') or 0)
            if n_skus < 0:
                raise ValueError('"n_skus" must be 0 (the node\'s default) or more')
            if not files:
                raise ValueError('no .csv file in the upload')
        except _TooLargeError as exc:
            shutil.rmtree(folder, ignore_errors=True)
            return _error(413, str(exc))
        except ValueError as exc:
            shutil.rmtree(folder, ignore_errors=True)
            return _error(400, str(exc))
        job = {'id': next(self._job_ids), 'who': who.label, 'files': files, 'format': fmt,
               'stage': 'validating', 'report': None, 'result': None, 'started': time.time()}
        self._job_update(job)
        loop = asyncio.get_running_loop()
        try:
            report = await loop.run_in_executor(None, validate_upload, folder, fmt)
        except ValueError as exc:
            report = {'ok': False, 'error': str(exc)}
        job['report'] = report
        if not report['ok']:
            job['stage'] = 'rejected'
            self._job_update(job)
            shutil.rmtree(folder, ignore_errors=True)
            self.audit.write(who, 'upload transaction log', {'files': files, 'format': fmt},
                             f'rejected: {report["error"]}')
            return _error(422, f'validation failed: {report["error"]}', job=job)
        job['stage'] = 'slotting'
        self._job_update(job)
        self.audit.write(who, 'upload transaction log', {'files': files, 'format': fmt},
                         f'valid: {report["lines"]} order lines; re-slotting')
        task = asyncio.ensure_future(self._reslot(job, who, str(folder), fmt, n_skus))
        self._tasks.add(task)
        task.add_done_callback(self._tasks.discard)
        return web.json_response({'job': job}, status=202)

    async def _receive_files(self, request: web.Request, folder: Path
                             ) -> tuple[dict[str, str], list[str]]:
        reader = await request.multipart()
        fields: dict[str, str] = {}
        files: list[str] = []
        total = 0
        limit = self.config.max_upload_bytes
        while (part := await reader.next()) is not None:
            if part.filename is None:
                fields[part.name or ''] = (await part.text())[:100]
                continue
            name = safe_file_name(part.filename)
            if name in files:
                raise ValueError(f'file {name} sent twice')
            with open(folder / name, 'wb') as f:
                while chunk := await part.read_chunk(1 << 16):
                    total += len(chunk)
                    if total > limit:
                        raise _TooLargeError(f'upload larger than the limit of {limit:,} bytes')
                    f.write(chunk)
            files.append(name)
        return fields, files

    async def _reslot(self, job: dict[str, Any], who: Principal, folder: str, fmt: str,
                      n_skus: int) -> None:
        def progress(stage: str, share: float, best: float) -> None:
            job['progress'] = {'stage': stage, 'share': _finite(round(share, 3)),
                               'best': _finite(best)}
            self._job_update(job)

        try:
            result = await self.backend.recompute(folder, fmt, n_skus, progress)
        except BackendError as exc:
            result = {'success': False, 'message': exc.reason}
        result = {k: _finite(v) for k, v in result.items()}
        job['result'] = result
        job['stage'] = 'switched in' if result.get('success') else 'failed'
        job['finished'] = time.time()
        self._job_update(job)
        self.audit.write(who, 're-slot', {'job': job['id'], 'format': fmt},
                         (f'new layout {result.get("layout_hash", "")[:12]}'
                          if result.get('success') else f'failed: {result.get("message")}'))
        self._wake()

    def _job_update(self, job: dict[str, Any]) -> None:
        if job not in self.jobs:
            self.jobs.append(job)
        self.jobs_version += 1
        self._wake()


class _TooLargeError(Exception):
    pass
