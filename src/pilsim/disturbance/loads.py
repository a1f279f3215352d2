"""Combining the outputs of disturbance blocks into the one :class:`ExternalLoads` JSBSim takes."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

import numpy as np

from pilsim.signals import AircraftMotion, ExternalLoads


class DisturbanceBlock(Protocol):
    """What every disturbance block offers: one step per frame."""

    def step(self, motion: AircraftMotion, time_s: float) -> ExternalLoads:
        """Return the loads for the frame at ``time_s``."""
        ...


def zero_vector() -> np.ndarray:
    """Return a fresh (3,) zero vector."""
    return np.zeros(3)


def zero_loads() -> ExternalLoads:
    """Return loads with zero force, moment and wind."""
    return ExternalLoads(force_body_n=zero_vector(), moment_body_nm=zero_vector(), wind_ned_mps=zero_vector())


def sum_loads(loads: Sequence[ExternalLoads]) -> ExternalLoads:
    """Add forces, moments and winds (all are linear superpositions at the CG)."""
    force, moment, wind = zero_vector(), zero_vector(), zero_vector()
    for item in loads:
        force += item.force_body_n
        moment += item.moment_body_nm
        wind += item.wind_ned_mps
    return ExternalLoads(force_body_n=force, moment_body_nm=moment, wind_ned_mps=wind)


class SummedDisturbance:
    """Steps several disturbance blocks (wake, gusts, ...) and adds their loads.

    Parameters
    ----------
    blocks : sequence of DisturbanceBlock
        Stepped in this order every frame.
    """

    def __init__(self, blocks: Sequence[DisturbanceBlock]) -> None:
        self.blocks = tuple(blocks)

    def step(self, motion: AircraftMotion, time_s: float) -> ExternalLoads:
        """Return the sum of every block's loads at ``time_s``."""
        return sum_loads([block.step(motion, time_s) for block in self.blocks])
