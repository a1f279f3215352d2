"""Stages of the closed loop that wrap the motion blocks: cueing, platform, perception."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

from pilsim.cueing import MotionCueing
from pilsim.record import topics
from pilsim.runner.frame import Frame


class CueingStage:
    """Aircraft motion to platform command (paper FIG 5).

    Its metrics compare the cockpit specific force of paper Eq. 1 (or 2) with JSBSim's own
    eyepoint specific force over the run. JSBSim computes ``accelerations/a-pilot-*`` in
    FGAuxiliary, which runs before FGAccelerations in its model order, so the reference of frame
    k+1 belongs to the accelerations of frame k: the comparison pairs them that way.
    """

    name = "cueing"
    topics = (topics.CUEING,)

    def __init__(self, mca: MotionCueing) -> None:
        self.mca = mca
        self._sum_sq_error = np.zeros(3)
        self._sum_sq_ref = np.zeros(3)
        self._sum_ref = np.zeros(3)
        self._frames = 0
        self._previous: np.ndarray | None = None

    def step(self, frame: Frame) -> None:
        output = self.mca.step(frame.motion)
        frame.cueing = output
        if self._previous is not None:
            ref = frame.motion.f_pilot_ref_body_mps2
            self._sum_sq_error += (self._previous - ref) ** 2
            self._sum_sq_ref += ref * ref
            self._sum_ref += ref
            self._frames += 1
        self._previous = output.f_cockpit_body_mps2

    def messages(self, frame: Frame) -> Iterable[tuple[str, dict[str, Any]]]:
        yield topics.CUEING.name, topics.cueing_message(frame.cueing, frame.motion)

    def metrics(self) -> dict[str, Any]:
        if not self._frames:
            return {}
        n = self._frames
        rms_error = np.sqrt(self._sum_sq_error / n)
        # Relative to the RMS of the signal's variation (its mean, e.g. -1 g on z, is no signal).
        spread = np.sqrt(np.maximum(self._sum_sq_ref / n - (self._sum_ref / n) ** 2, 0.0))
        relative = [float(e / s) if s > 1e-9 else None for e, s in zip(rms_error, spread)]
        return {
            "cockpit_force_model": self.mca.config.cockpit_force_model,
            "f_cockpit_vs_jsbsim_rms_error_mps2": rms_error.tolist(),
            "f_cockpit_vs_jsbsim_relative_rms_error": relative,
        }

    def close(self) -> None:
        pass
