# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""A Foxglove WebSocket server carrying the graph's topics as they are. ROS-free.

Each topic becomes a ``foxglove-sdk`` channel with ``cdr`` message encoding and
its ``ros2msg`` schema (the full definition text, dependencies after lines of
80 ``=``, as rosbag2 and Foxglove expect), so Foxglove decodes our messages
with no plugin. The console node hands the raw CDR bytes of every message in.
The server keeps nothing for a client that subscribes later, so the last
message of each latched topic (layout, map, markers) is sent again on subscribe.
"""

from __future__ import annotations

from functools import lru_cache
import threading
from typing import Any

import foxglove
from foxglove.websocket import ChannelView, Client

from darkstore_bag.bag import typestore

SUBPROTOCOL = 'foxglove.sdk.v1'


@lru_cache(maxsize=None)
def message_definition(msgtype: str) -> str:
    """Return the full ``ros2msg`` definition of ``pkg/msg/Type`` (with its dependencies)."""
    text, _ = typestore().generate_msgdef(msgtype, ros_version=2)
    return text


class FoxgloveBridge:
    """The Foxglove server of one console, in its own foxglove context."""

    def __init__(self, host: str, port: int, name: str = 'darkstore') -> None:
        self.context = foxglove.Context()
        self.channels: dict[str, foxglove.Channel] = {}
        self.latched: dict[str, tuple[bytes, int]] = {}
        self._lock = threading.Lock()
        self.server = foxglove.start_server(name=name, host=host, port=port,
                                            server_listener=self, context=self.context)

    @property
    def port(self) -> int:
        """The port the server listens on (useful with ``port=0``)."""
        return self.server.port

    def add_topic(self, topic: str, msgtype: str, latched: bool) -> None:
        """Advertise ``topic`` (type ``pkg/msg/Type``); ``ValueError`` for an unknown type."""
        with self._lock:
            if topic in self.channels:
                return
            try:
                data = message_definition(msgtype).encode()
            except KeyError:
                raise ValueError(f'no message definition for {msgtype}') from None
            schema = foxglove.Schema(name=msgtype, encoding='ros2msg', data=data)
            self.channels[topic] = foxglove.Channel(topic, schema=schema, message_encoding='cdr',
                                                    context=self.context)
            if latched:
                self.latched.setdefault(topic, (b'', 0))

    def log(self, topic: str, data: bytes, stamp_ns: int) -> None:
        """Send one raw CDR message on ``topic`` (keep it if the topic is latched)."""
        channel = self.channels.get(topic)
        if channel is None:
            return
        if topic in self.latched:
            self.latched[topic] = (data, stamp_ns)
        if channel.has_sinks():
            channel.log(data, log_time=stamp_ns)

    def on_subscribe(self, client: Client, channel: ChannelView) -> None:
        """Send a new subscriber the last latched message at once (and once more soon)."""
        data, stamp = self.latched.get(channel.topic, (b'', 0))
        if not data:
            return

        def resend(topic: str = channel.topic) -> None:
            ch = self.channels.get(topic)
            if ch is not None:
                ch.log(data, log_time=stamp)

        resend()
        # The subscription may be registered just after this callback returns.
        threading.Timer(0.2, resend).start()

    def on_unsubscribe(self, client: Client, channel: ChannelView) -> None:
        """Nothing to clean up per client."""

    def stop(self) -> None:
        """Stop the server and close the channels."""
        self.server.stop()
        for channel in self.channels.values():
            channel.close()

    def info(self) -> dict[str, Any]:
        """Return the port and the advertised topics."""
        return {'port': self.port, 'topics': sorted(self.channels)}
