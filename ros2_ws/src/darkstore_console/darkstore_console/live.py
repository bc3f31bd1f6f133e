# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Live updates to the pages: the newest state at a capped rate, never a backlog. ROS-free.

The graph changes the state hundreds of times a second (every ``robot_state``
of every robot); a page wants the newest picture a few times a second.
:class:`LiveFeed` decouples the two:

* :meth:`LiveFeed.changed` only marks the state dirty (cheap: it is called for
  every message);
* one task renders the state at most ``rate`` times a second, and only when it
  changed: rendering costs the same with 1 page or 100;
* each page is sent the newest rendering when it has acknowledged (``ack``) the
  previous one; a page that is slow to draw skips renderings rather than
  queueing them, so neither the socket buffers nor the page's event queue fill
  up. A page that never acks (an old page) is sent the newest one every
  ``ack_timeout`` seconds.

A page that connects gets the layout and the current state at once.
"""

from __future__ import annotations

import asyncio
from dataclasses import dataclass, field
import json
import time
from typing import Any, Callable

from aiohttp import web, WSMsgType

ACK_TIMEOUT = 5.0
"""Seconds to wait for a page's ``ack`` before sending it the newest state anyway."""


@dataclass(eq=False)
class _Page:
    ws: web.WebSocketResponse
    wake: asyncio.Event = field(default_factory=asyncio.Event)
    acked: asyncio.Event = field(default_factory=asyncio.Event)


class LiveFeed:
    """Render the state at most ``rate`` times a second; send each page the newest rendering.

    ``render()`` returns the state message as JSON text; ``layout()`` the layout
    the pages draw (a dict with a ``hash``) or None.
    """

    def __init__(self, render: Callable[[], str], layout: Callable[[], dict[str, Any] | None],
                 rate: float, ack_timeout: float = ACK_TIMEOUT) -> None:
        if not 0 < rate <= 200:
            raise ValueError(f'rate must be in (0, 200] updates per second, got {rate}')
        if ack_timeout <= 0:
            raise ValueError('ack_timeout must be positive')
        self._render = render
        self._layout = layout
        self.period = 1.0 / rate
        self.ack_timeout = ack_timeout
        self.text = ''
        self.seq = 0
        """Number of the newest rendering (0: none yet)."""
        self.renders = 0
        self.sent = 0
        self._pages: set[_Page] = set()
        self._dirty: asyncio.Event | None = None
        self._task: asyncio.Task | None = None

    @property
    def pages(self) -> int:
        """Pages connected now."""
        return len(self._pages)

    def changed(self) -> None:
        """Mark the state changed (any thread-safe caller on the loop's thread)."""
        if self._dirty is not None:
            self._dirty.set()

    def _ensure_running(self) -> None:
        if self._task is None or self._task.done():
            self._dirty = self._dirty or asyncio.Event()
            self._dirty.set()
            self._task = asyncio.ensure_future(self._run())

    async def _run(self) -> None:
        """Render when dirty, at most once a period, and wake every page."""
        assert self._dirty is not None
        while True:
            await self._dirty.wait()
            self._dirty.clear()
            started = time.monotonic()
            self.render_now()
            for page in self._pages:
                page.wake.set()
            await asyncio.sleep(max(0.0, self.period - (time.monotonic() - started)))

    def render_now(self) -> str:
        """Render the state now (also what ``GET /api/state`` answers)."""
        self.text = self._render()
        self.seq += 1
        self.renders += 1
        return self.text

    async def stop(self) -> None:
        """Stop rendering."""
        if self._task is not None:
            self._task.cancel()
            try:
                await self._task
            except asyncio.CancelledError:
                pass
            self._task = None

    async def serve(self, ws: web.WebSocketResponse, hello: dict[str, Any]) -> None:
        """Feed one prepared WebSocket until it closes: ``hello``, layout, states."""
        self._ensure_running()
        page = _Page(ws)
        page.acked.set()
        page.wake.set()  # a page opened late gets the current state at once
        self._pages.add(page)
        sender = asyncio.ensure_future(self._send_loop(page, hello))
        try:
            async for msg in ws:
                if msg.type == WSMsgType.ERROR:
                    break
                if msg.type == WSMsgType.TEXT and msg.data == 'ack':
                    page.acked.set()
        finally:
            self._pages.discard(page)
            sender.cancel()

    async def _send_loop(self, page: _Page, hello: dict[str, Any]) -> None:
        """Send the newest rendering when there is one the page has not had and it acked."""
        ws = page.ws
        sent_layout = None
        sent_seq = 0
        try:
            await ws.send_str(json.dumps(hello))
            while not ws.closed:
                await page.wake.wait()
                try:
                    await asyncio.wait_for(page.acked.wait(), self.ack_timeout)
                except asyncio.TimeoutError:
                    pass  # a page that never acks (an old one) still gets one a while
                page.wake.clear()
                layout = self._layout()
                if layout is not None and layout['hash'] != sent_layout:
                    await ws.send_str(json.dumps({'type': 'layout', 'layout': layout},
                                                 separators=(',', ':')))
                    sent_layout = layout['hash']
                if self.seq == 0:
                    self.render_now()
                if self.seq != sent_seq:
                    sent_seq = self.seq
                    page.acked.clear()
                    await ws.send_str(self.text)
                    self.sent += 1
        except (ConnectionResetError, RuntimeError):
            return  # the page went away mid-send
