"""The 3D scene of a range of platform records, as the JSON payloads of its two topics.

One function for the live view and the log (run.mcap), so a recorded run replays in Foxglove's
3D panel with the very messages the live view showed. Each frame gives one
``foxglove.FrameTransforms`` (:data:`~pilsim.edges.scene.TRANSFORMS_TOPIC`) and one
``foxglove.SceneUpdate`` (:data:`~pilsim.edges.scene.SCENE_TOPIC`) from the platform's actual
pose and its legs' stroke usage, stamped with the frame's log time.
"""

from __future__ import annotations

import numpy as np
import orjson

from pilsim.edges.scene import SCENE_TOPIC, TRANSFORMS_TOPIC, SceneGeometry, frame_transforms, scene_update
from pilsim.fields import layout
from pilsim.platform import PlatformState

__all__ = ["scene_payloads"]

_P = layout(PlatformState)
_POSE, _USAGE = _P.columns("pose"), _P.columns("actuator_usage")


def scene_payloads(geometry: SceneGeometry, platform: np.ndarray, log_times_ns: np.ndarray) -> dict[str, list[bytes]]:
    """JSON payloads of the scene topics for platform rows ``platform`` at ``log_times_ns``.

    Parameters
    ----------
    geometry : SceneGeometry
    platform : ndarray, shape (N, width)
        :class:`~pilsim.platform.PlatformState` rows.
    log_times_ns : ndarray of int, shape (N,)
        Log time of each row (the stamp of its messages).

    Returns
    -------
    dict
        ``{TRANSFORMS_TOPIC: [N payloads], SCENE_TOPIC: [N payloads]}``.
    """
    poses, usages = platform[:, _POSE].tolist(), platform[:, _USAGE].tolist()
    times = np.asarray(log_times_ns, dtype=np.int64).tolist()
    transforms = [orjson.dumps(frame_transforms(geometry, p, t)) for p, t in zip(poses, times, strict=True)]
    scenes = [orjson.dumps(scene_update(geometry, p, u, t)) for p, u, t in zip(poses, usages, times, strict=True)]
    return {TRANSFORMS_TOPIC: transforms, SCENE_TOPIC: scenes}
