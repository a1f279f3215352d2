"""The viewer's topics in run.mcap (3D scene, cue errors): made from each logged block's rows.

The log writer calls :meth:`SceneTopics.messages` as it writes a block, in the log's own process
(a forked log makes them in its child, beside the loop), with the very object the live view
uses (:class:`pilsim.edges.view_topics.ViewTopics`): a recorded run replays in Foxglove's 3D
panel and plots as it was shown live. Written when the live view is on or ``[output.scene]``
asks for it.
"""

from __future__ import annotations

from collections.abc import Mapping

from pilsim.edges.view_topics import ViewTopics
from pilsim.perception import PerceivedCues
from pilsim.platform import PlatformState
from pilsim.runner.columns import Columns

__all__ = ["SceneTopics"]


class SceneTopics:
    """The viewer's topics of a run's log (a :class:`~pilsim.runner.run_log.DerivedTopics`).

    Parameters
    ----------
    view : ViewTopics
    start_time_ns : int
        Log time of simulation time 0 (the messages' stamps are log times).
    """

    def __init__(self, view: ViewTopics, *, start_time_ns: int) -> None:
        self._view = view
        self._start_ns = int(start_time_ns)

    def channels(self) -> Mapping[str, tuple[str, dict]]:
        """The topics with their schema names and JSON schemas."""
        return self._view.channels()

    def messages(self, columns: Columns, first: int, n: int) -> list[tuple[str, object, list[bytes]]]:
        """``(topic, simulation times ns, payloads)`` of frames ``first .. first + n``."""
        times_ns = columns.times_ns(PlatformState, first, first + n)
        arrays = columns.arrays
        payloads = self._view.payloads(arrays[PlatformState][first:first + n], arrays[PerceivedCues][first:first + n],
                                       times_ns + self._start_ns)
        return [(topic, times_ns, messages) for topic, messages in payloads.items()]
