"""The 3D scene's topics in run.mcap: made from each logged block's platform rows.

The log writer calls :meth:`SceneTopics.messages` as it writes a block, in the log's own process
(a forked log makes them in its child, beside the loop), with the very function the live view
uses (:func:`pilsim.edges.scene_rows.scene_payloads`): a recorded run replays in Foxglove's 3D
panel as it was shown live. Written when the live view is on or ``[output.scene]`` asks for it.
"""

from __future__ import annotations

from collections.abc import Mapping

from pilsim.edges.scene import SceneGeometry, scene_channels
from pilsim.edges.scene_rows import scene_payloads
from pilsim.platform import PlatformState
from pilsim.runner.columns import Columns

__all__ = ["SceneTopics"]


class SceneTopics:
    """The scene topics of a run's log (a :class:`~pilsim.runner.run_log.DerivedTopics`).

    Parameters
    ----------
    geometry : SceneGeometry
    start_time_ns : int
        Log time of simulation time 0 (the messages' stamps are log times).
    """

    def __init__(self, geometry: SceneGeometry, *, start_time_ns: int) -> None:
        self._geometry = geometry
        self._start_ns = int(start_time_ns)

    def channels(self) -> Mapping[str, tuple[str, dict]]:
        """The scene's topics with their well-known schema names and JSON schemas."""
        return scene_channels()

    def messages(self, columns: Columns, first: int, n: int) -> list[tuple[str, object, list[bytes]]]:
        """``(topic, simulation times ns, payloads)`` of the scene of frames ``first .. first + n``."""
        times_ns = columns.times_ns(PlatformState, first, first + n)
        rows = columns.arrays[PlatformState][first:first + n]
        payloads = scene_payloads(self._geometry, rows, times_ns + self._start_ns)
        return [(topic, times_ns, messages) for topic, messages in payloads.items()]
