"""Serve the live view over Foxglove's WebSocket protocol (foxglove-sdk), on this host only.

`LiveViewServer` owns one foxglove-sdk context, its three channels (the arena and the robots
as `foxglove.SceneUpdate` in protobuf, the score in JSON) and the WebSocket server, bound to
127.0.0.1: the live view is for a browser or the Foxglove app on the same machine (reach it
from another one through an SSH tunnel). A client gets only what is logged after it
subscribed, so the arena, which is drawn once, is logged again (`refresh`, and before every
step) after any client subscribes to it.
"""

from __future__ import annotations

import threading

import foxglove
from foxglove.channels import SceneUpdateChannel
from foxglove.websocket import ChannelView, Client, ServerListener, WebSocketServer
import numpy as np
from numpy.typing import NDArray

from maple_controller.contract.markers import ArenaMarker
from maple_design.live_view import scene

HOST = '127.0.0.1'
DEFAULT_PORT = 8765
"""Foxglove's usual WebSocket port."""
SERVER_NAME = 'maple live view'


class LiveViewError(RuntimeError):
    """The live view's server could not start (the port is taken or not allowed)."""


class _ArenaSubscriptions(ServerListener):
    """A server listener that notes when a client subscribes to the arena's channel.

    The server calls it from its own thread; the flag is read and cleared by the thread that
    logs, so that no message is logged from inside the server's callback.
    """

    def __init__(self, arena_topic: str) -> None:  # noqa: D107 - the class says it
        self.arena_topic = arena_topic
        self.wanted = threading.Event()

    def on_subscribe(self, client: Client, channel: ChannelView) -> None:
        if channel.topic == self.arena_topic:
            self.wanted.set()


class LiveViewServer:
    """The live view's WebSocket server and channels; `stop()` closes it."""

    def __init__(self, port: int = DEFAULT_PORT) -> None:
        """Start serving on 127.0.0.1:`port` (0: a free port, then read `port`).

        Raises:
            LiveViewError: when the server cannot bind the port.
        """
        self._context = foxglove.Context()
        self._arena = SceneUpdateChannel(scene.ARENA_TOPIC, context=self._context)
        self._robots = SceneUpdateChannel(scene.ROBOTS_TOPIC, context=self._context)
        self._score = foxglove.Channel(scene.SCORE_TOPIC, schema=scene.score_schema(),
                                       context=self._context)
        self._subscriptions = _ArenaSubscriptions(scene.ARENA_TOPIC)
        try:
            self._server: WebSocketServer = foxglove.start_server(
                name=SERVER_NAME, host=HOST, port=port, context=self._context,
                server_listener=self._subscriptions)
        except RuntimeError as error:
            raise LiveViewError(f'the live view cannot serve on {HOST}:{port}: {error}') from error
        self._arena_scene: foxglove.messages.SceneUpdate | None = None
        self._score_value: float | None = None
        self._step = -1

    @property
    def port(self) -> int:
        """The port the server listens on."""
        return self._server.port

    def show_arena(self, markers: tuple[ArenaMarker, ...] | list[ArenaMarker]) -> None:
        """Draw the arena (walls, floor, lights) and keep it for clients that come later."""
        self._arena_scene = scene.arena_scene(markers)
        self._subscriptions.wanted.clear()
        self._arena.log(self._arena_scene)

    def show_step(self, position_m: NDArray[np.float64], yaw_rad: NDArray[np.float64],
                  step: int) -> None:
        """Draw the robots at step `step`, with the latest score in the label above them."""
        self.refresh()
        self._step = step
        self._robots.log(scene.robots_scene(position_m, yaw_rad, step, self._score_value))

    def refresh(self) -> None:
        """Log the arena again if a client subscribed to it since it was last logged."""
        if self._arena_scene is not None and self._subscriptions.wanted.is_set():
            self._subscriptions.wanted.clear()
            self._arena.log(self._arena_scene)

    def show_score(self, score: float) -> None:
        """Send the score, stamped with the last step drawn."""
        self._score_value = score
        self._score.log(scene.score_message(score, max(self._step, 0)))

    def stop(self) -> None:
        """Stop serving and close the channels."""
        self._server.stop()
        for channel in (self._arena, self._robots, self._score):
            channel.close()
