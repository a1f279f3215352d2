"""The live view fed from a run's records: every log topic (the log's CDR payloads) and the 3D scene.

Each range of finished frames goes out as it is made: per record the same CDR payloads the log
writes (:func:`pilsim.record.cdr.encode_messages`), at the same log times, and the scene of the
platform rows (:func:`pilsim.edges.scene_rows.scene_payloads`). A topic nobody subscribed to is
skipped before anything is encoded, and the server never waits on a viewer
(:class:`~pilsim.edges.live.LiveServer`), so a slow or absent viewer costs a frame nothing but
the hand-over.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from pilsim.edges.live import ChannelSpec, LiveServer
from pilsim.edges.scene import SCENE_TOPIC, TRANSFORMS_TOPIC, SceneGeometry, scene_channels
from pilsim.edges.scene_rows import scene_payloads
from pilsim.platform import PlatformState
from pilsim.record.cdr import encode_messages, ros2msg_schema, schema_name
from pilsim.scenario.outputs import LiveViewConfig

__all__ = ["LiveFeed", "live_channels"]


def live_channels(records: Sequence[type]) -> dict[str, ChannelSpec]:
    """The live view's channels: one CDR channel per logged record, then the scene's JSON channels."""
    channels = {r.TOPIC: ChannelSpec.cdr(schema_name(r), ros2msg_schema(r)) for r in records}
    channels.update({topic: ChannelSpec.json(*value) for topic, value in scene_channels().items()})
    return channels


class LiveFeed:
    """The ``[output.live]`` server fed with whole ranges of a run's rows.

    Parameters
    ----------
    config : LiveViewConfig
    records : sequence of type
        The run's logged record types (each becomes a topic).
    geometry : SceneGeometry
    start_time_ns : int
        Log time of simulation time 0 (the log's).

    Raises
    ------
    SetupError
        If the server cannot start (``output.live.port`` in use, foxglove-sdk missing).
    """

    def __init__(self, config: LiveViewConfig, records: Sequence[type], geometry: SceneGeometry, *,
                 start_time_ns: int) -> None:
        self.server = LiveServer(live_channels(records), host=config.host, port=config.port)
        self.config = config
        self._geometry = geometry
        self._start_ns = int(start_time_ns)
        self.frames_seen = 0

    @property
    def url(self) -> str:
        """Where Foxglove connects (``ws://HOST:PORT``, the port the server really bound)."""
        return f"ws://{self.config.host}:{self.server.port}"

    def frames(self, blocks: Sequence[tuple[type, np.ndarray, np.ndarray]]) -> None:
        """Publish one range of frames: per record its simulation times (ns) and rows."""
        server = self.server
        publish = server.publish
        for record, times_ns, rows in blocks:
            if record is PlatformState:
                self.frames_seen += len(rows)
                self._scene(times_ns, rows)
            if not len(rows) or not server.has_subscribers(record.TOPIC):
                continue
            topic = record.TOPIC
            for t, payload in zip((times_ns + self._start_ns).tolist(), encode_messages(record, rows), strict=True):
                publish(topic, t, payload)

    def _scene(self, times_ns: np.ndarray, rows: np.ndarray) -> None:
        server = self.server
        if not len(rows) or not (server.has_subscribers(TRANSFORMS_TOPIC) or server.has_subscribers(SCENE_TOPIC)):
            return
        log_times = times_ns + self._start_ns
        for topic, payloads in scene_payloads(self._geometry, rows, log_times).items():
            for t, payload in zip(log_times.tolist(), payloads, strict=True):
                server.publish(topic, t, payload)

    def metrics(self) -> dict[str, object]:
        """The live view's figures for ``metrics.json``."""
        return {"url": self.url, "frames": self.frames_seen, "published": self.server.published,
                "failed": self.server.failed}

    def close(self) -> None:
        """Stop the server."""
        self.server.close()
