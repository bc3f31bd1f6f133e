# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The operator API: submit, cancel, pause, upload + re-slot. ROS-free.

:class:`OperatorApi` holds the write side of the console: the ``POST`` routes,
what they started (pick-list goals with their feedback and result, re-slot
jobs with their progress) and the robots this console paused. Every route
checks the role first, answers bad input 400 with the reason, and writes
each accepted action to the audit log. The graph is reached through a
:class:`Backend` (the console node in the graph, a fake in tests).

A pick-list goes to the picker's ``execute_pick_list`` action when the graph
offers it: the action's feedback (picks, steps, cell) and its result (the
final status) are kept per pick-list and shown in the pick-list's row. A
graph without that action (the fleet dispatcher takes pick-lists on the
``pick_list`` topic only) gets the pick-list published on the topic; its row
then follows ``pick_list_status`` alone.
"""

from __future__ import annotations

import asyncio
from collections import deque, OrderedDict
from dataclasses import dataclass
import itertools
import math
from pathlib import Path
import shutil
import time
from typing import Any, Awaitable, Callable, Protocol

from aiohttp import web

from darkstore_console.auth import AuditLog, AuthError, Principal
from darkstore_console.uploads import new_upload_dir, safe_file_name, validate_upload

MAX_ID_LENGTH = 128
MAX_GOALS = 200
"""Pick-list goals whose feedback and result are kept (the newest)."""


class BackendError(Exception):
    """The graph could not do what was asked: ``status`` (e.g. 503) and the reason."""

    def __init__(self, status: int, reason: str) -> None:
        super().__init__(reason)
        self.status = status
        self.reason = reason


@dataclass
class Submission:
    """How the graph took a pick-list.

    ``via`` is ``execute_pick_list`` (an action goal: ``result`` awaits its final
    status as a dict; None when the goal's answer never came and the row follows
    ``pick_list_status``) or ``pick_list`` (published on the topic: ``result`` is None).
    """

    note: str
    via: str
    result: Awaitable[dict[str, Any]] | None = None


Feedback = Callable[[dict[str, Any]], None]
"""Called on the loop thread with ``{"robot_id", "picks_done", "picks_total", "steps",
"row", "col"}`` for each feedback of a pick-list goal."""


class Backend(Protocol):
    """The graph's interfaces, as the console node offers them (all awaitable)."""

    async def submit(self, pick_list: dict[str, Any], feedback: Feedback) -> Submission:
        """Send a pick-list (the ``execute_pick_list`` action, else the topic)."""

    async def cancel(self, pick_list_id: str) -> dict[str, Any]:
        """Call ``cancel_pick_list``; return ``{"success", "message"}``."""

    async def pause(self, robot_id: str, paused: bool) -> dict[str, Any]:
        """Call ``set_robot_paused``; return ``{"success", "message"}``."""

    async def recompute(self, data_dir: str, fmt: str, n_skus: int,
                        progress: Callable[[str, float, float], None] | None = None
                        ) -> dict[str, Any]:
        """Slot again from ``data_dir``; ``progress(stage, share, best)`` on the loop thread."""


def parse_pick_list(doc: Any) -> dict[str, Any]:
    """Check the shape of a submitted pick-list; ``ValueError`` with the reason.

    ``{"id": str, "skus": [int, ...], "quantities": [int, ...], "robot_id": str,
    "priority": 0 | 1 | 2}``; only ``skus`` is required. What the SKUs mean
    (stored, reachable, duplicates) is the picker's check: it answers on
    ``pick_list_status`` (and in the goal's result).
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


def finite(value: Any) -> Any:
    """Return ``value``, or None for a NaN or infinite float (JSON has neither)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def error(status: int, reason: str, **extra: Any) -> web.Response:
    """Return the JSON answer of a refused request."""
    return web.json_response({'error': reason, **extra}, status=status)


class _TooLargeError(Exception):
    pass


class OperatorApi:
    """The ``POST`` routes and what they started.

    ``principal(request, role, action)`` authenticates (raises :class:`AuthError`);
    ``changed()`` tells the live feed that what the pages show changed.
    """

    def __init__(self, backend: Backend, audit: AuditLog, upload_dir: Path,
                 max_upload_bytes: int,
                 principal: Callable[[web.Request, str, str], Principal],
                 changed: Callable[[], None]) -> None:
        self.backend = backend
        self.audit = audit
        self.upload_dir = upload_dir
        self.max_upload_bytes = max_upload_bytes
        self.principal = principal
        self._changed = changed
        self.jobs: deque[dict[str, Any]] = deque(maxlen=10)
        self.goals: OrderedDict[str, dict[str, Any]] = OrderedDict()
        """Pick-list id -> ``{"via", "feedback", "result"}`` of the goals this console sent."""
        self.paused: dict[str, bool] = {}
        """Robot -> paused, as this console last set it (the picker publishes no such state)."""
        self.version = 0
        self._job_ids = itertools.count(1)
        self._tasks: set[asyncio.Task] = set()

    def routes(self) -> list[web.RouteDef]:
        """Return the routes of the operator API."""
        return [web.post('/api/pick_lists', self.post_pick_list),
                web.post('/api/pick_lists/{pid}/cancel', self.post_cancel),
                web.post('/api/robots/pause', self.post_pause),
                web.post('/api/upload', self.post_upload)]

    def changed(self) -> None:
        """Something the state message carries changed."""
        self.version += 1
        self._changed()

    def _spawn(self, coro: Awaitable[None]) -> None:
        task = asyncio.ensure_future(coro)
        self._tasks.add(task)
        task.add_done_callback(self._tasks.discard)

    # ------------------------------------------------------- pick-lists
    async def _json_body(self, request: web.Request) -> Any:
        try:
            return await request.json()
        except ValueError:
            raise ValueError('the request body is not JSON') from None

    async def post_pick_list(self, request: web.Request) -> web.Response:
        """Submit a pick-list: an ``execute_pick_list`` goal, or published on ``pick_list``."""
        try:
            who = self.principal(request, 'operator', 'submit pick-lists')
            pick_list = parse_pick_list(await self._json_body(request))
            pid = pick_list['id']
            goal: dict[str, Any] = {'via': '', 'feedback': None, 'result': None}

            def feedback(fb: dict[str, Any]) -> None:
                goal['feedback'] = fb
                self.changed()

            sub = await self.backend.submit(pick_list, feedback)
        except AuthError as exc:
            return error(exc.status, exc.reason)
        except ValueError as exc:
            return error(400, str(exc))
        except BackendError as exc:
            return error(exc.status, exc.reason)
        goal['via'] = sub.via
        if sub.result is not None:
            self.goals[pid] = goal
            self.goals.move_to_end(pid)
            while len(self.goals) > MAX_GOALS:
                self.goals.popitem(last=False)
            self._spawn(self._goal_result(goal, sub.result))
        self.audit.write(who, 'submit pick-list', pick_list, sub.note)
        self.changed()
        return web.json_response({'id': pid, 'via': sub.via, 'message': sub.note}, status=202)

    async def _goal_result(self, goal: dict[str, Any], result: Awaitable[dict[str, Any]]
                           ) -> None:
        try:
            goal['result'] = await result
        except BackendError as exc:
            goal['result'] = {'state': 'UNKNOWN', 'error': '', 'reason': exc.reason}
        self.changed()

    def annotate(self, lists: list[dict[str, Any]]) -> list[dict[str, Any]]:
        """Return the pick-list rows, with the goal (feedback, result) of those sent here."""
        return [{**row, 'goal': self.goals[row['id']]} if row['id'] in self.goals else row
                for row in lists]

    async def post_cancel(self, request: web.Request) -> web.Response:
        """Cancel a pick-list through the picker's ``cancel_pick_list`` service."""
        pid = request.match_info['pid']
        try:
            who = self.principal(request, 'operator', 'cancel pick-lists')
            result = await self.backend.cancel(pid)
        except AuthError as exc:
            return error(exc.status, exc.reason)
        except BackendError as exc:
            return error(exc.status, exc.reason)
        self.audit.write(who, 'cancel pick-list', {'id': pid},
                         ('ok: ' if result['success'] else 'refused: ') + result['message'])
        self.changed()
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
            return error(exc.status, exc.reason)
        except ValueError as exc:
            return error(400, str(exc))
        except BackendError as exc:
            return error(exc.status, exc.reason)
        if result['success']:
            self.paused[robot] = doc['paused']
        action = 'pause robot' if doc['paused'] else 'resume robot'
        self.audit.write(who, action, {'robot_id': robot},
                         ('ok: ' if result['success'] else 'refused: ') + result['message'])
        self.changed()
        return web.json_response(result, status=200 if result['success'] else 409)

    # ------------------------------------------------ upload and re-slot
    async def post_upload(self, request: web.Request) -> web.Response:
        """Upload a transaction log (multipart), validate it, then re-slot in the background.

        Fields: ``format`` (``instacart`` | ``csv``), optional ``n_skus``, and the
        ``.csv`` files. Answers 202 with the job (progress on the page) when the
        files are valid, 422 with the validation report when they are not.
        """
        try:
            who = self.principal(request, 'admin', 'upload transaction logs')
        except AuthError as exc:
            return error(exc.status, exc.reason)
        if not request.content_type.startswith('multipart/'):
            return error(400, 'expected multipart/form-data with the .csv files')
        folder = new_upload_dir(self.upload_dir)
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
            return error(413, str(exc))
        except ValueError as exc:
            shutil.rmtree(folder, ignore_errors=True)
            return error(400, str(exc))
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
            return error(422, f'validation failed: {report["error"]}', job=job)
        job['stage'] = 'slotting'
        self._job_update(job)
        self.audit.write(who, 'upload transaction log', {'files': files, 'format': fmt},
                         f'valid: {report["lines"]} order lines; re-slotting')
        self._spawn(self._reslot(job, who, str(folder), fmt, n_skus))
        return web.json_response({'job': job}, status=202)

    async def _receive_files(self, request: web.Request, folder: Path
                             ) -> tuple[dict[str, str], list[str]]:
        reader = await request.multipart()
        fields: dict[str, str] = {}
        files: list[str] = []
        total = 0
        limit = self.max_upload_bytes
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
            job['progress'] = {'stage': stage, 'share': finite(round(share, 3)),
                               'best': finite(best)}
            self._job_update(job)

        try:
            result = await self.backend.recompute(folder, fmt, n_skus, progress)
        except BackendError as exc:
            result = {'success': False, 'message': exc.reason}
        result = {k: finite(v) for k, v in result.items()}
        job['result'] = result
        job['stage'] = 'switched in' if result.get('success') else 'failed'
        job['finished'] = time.time()
        self._job_update(job)
        self.audit.write(who, 're-slot', {'job': job['id'], 'format': fmt},
                         (f'new layout {result.get("layout_hash", "")[:12]}'
                          if result.get('success') else f'failed: {result.get("message")}'))
        self.changed()

    def _job_update(self, job: dict[str, Any]) -> None:
        if job not in self.jobs:
            self.jobs.append(job)
        self.changed()
