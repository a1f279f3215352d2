"""Configuration of the pilot: who or what moves the controls.

Control inputs are normalised deflections added to the trimmed control positions: aileron, elevator
and rudder in -1..1 (JSBSim ``fcs/*-cmd-norm``), throttle in -1..1 added to the trimmed throttle and
then clipped to 0..1.
"""

from __future__ import annotations

from enum import Enum
from typing import Annotated, Literal, Union

from pydantic import Discriminator, Field, Tag, model_validator

from pilsim.scenario.base import ConfigModel


class Control(str, Enum):
    """A pilot control (its JSBSim command property is in :mod:`pilsim.flight.properties`)."""

    AILERON = "aileron"
    ELEVATOR = "elevator"
    RUDDER = "rudder"
    THROTTLE = "throttle"


class _Signal(ConfigModel):
    control: Control = Field(description="Control the signal drives: aileron, elevator, rudder or throttle.")
    start_s: float = Field(0.0, ge=0.0, description="Time the signal starts, s.")


class StepSignal(_Signal):
    """A step of ``amplitude`` at ``start_s``, held for ``hold_s`` (for ever when omitted)."""

    signal: Literal["step"]
    amplitude: float = Field(ge=-1.0, le=1.0, description="Step height, normalised deflection.")
    hold_s: float | None = Field(None, gt=0.0, description="How long the step is held, s (None: to the end).")


class DoubletSignal(_Signal):
    """+amplitude for ``pulse_s``, then -amplitude for ``pulse_s``."""

    signal: Literal["doublet"]
    amplitude: float = Field(ge=-1.0, le=1.0, description="Pulse height, normalised deflection.")
    pulse_s: float = Field(1.0, gt=0.0, description="Width of each of the two pulses, s.")


class Signal3211(_Signal):
    """The 3-2-1-1 multistep: +A for 3 units, -A for 2, +A for 1, -A for 1 (unit ``pulse_s``)."""

    signal: Literal["3211"]
    amplitude: float = Field(ge=-1.0, le=1.0, description="Pulse height, normalised deflection.")
    pulse_s: float = Field(1.0, gt=0.0, description="Time unit of the multistep, s.")


class SineSweepSignal(_Signal):
    """A linear-chirp sine of constant amplitude from ``f_start_hz`` to ``f_end_hz``."""

    signal: Literal["sine_sweep"]
    amplitude: float = Field(ge=-1.0, le=1.0, description="Sine amplitude, normalised deflection.")
    f_start_hz: float = Field(0.1, gt=0.0, description="Start frequency, Hz.")
    f_end_hz: float = Field(2.0, gt=0.0, description="End frequency, Hz.")
    sweep_s: float = Field(20.0, gt=0.0, description="Length of the sweep, s.")


class SumOfSinesSignal(_Signal):
    """A sum of sines, each with its own frequency, amplitude and phase, lasting ``length_s``."""

    signal: Literal["sum_of_sines"]
    frequencies_hz: tuple[float, ...] = Field(min_length=1, description="Frequencies of the sines, Hz.")
    amplitudes: tuple[float, ...] = Field(min_length=1, description="Amplitude of each sine, normalised deflection.")
    phases_deg: tuple[float, ...] | None = Field(None, description="Phase of each sine, deg (None: all zero).")
    length_s: float | None = Field(None, gt=0.0, description="How long the signal lasts, s (None: to the end).")

    @model_validator(mode="after")
    def _same_lengths(self) -> "SumOfSinesSignal":
        n = len(self.frequencies_hz)
        if len(self.amplitudes) != n:
            raise ValueError(f"amplitudes has {len(self.amplitudes)} entries, frequencies_hz has {n}")
        if self.phases_deg is not None and len(self.phases_deg) != n:
            raise ValueError(f"phases_deg has {len(self.phases_deg)} entries, frequencies_hz has {n}")
        if any(f <= 0.0 for f in self.frequencies_hz):
            raise ValueError("frequencies_hz must all be > 0")
        return self


ScriptedSignal = Annotated[
    Union[StepSignal, DoubletSignal, Signal3211, SineSweepSignal, SumOfSinesSignal],
    Field(discriminator="signal"),
]


class ScriptedPilotConfig(ConfigModel):
    """``[pilot]`` with ``kind = "scripted"``: control inputs as functions of time."""

    kind: Literal["scripted"] = "scripted"
    inputs: tuple[ScriptedSignal, ...] = Field((), description="Signals, summed per control ([[pilot.inputs]]).")


def _pilot_kind(value: object) -> str:
    # ``kind`` may be omitted: a pilot table without it is scripted.
    if isinstance(value, dict):
        return value.get("kind", "scripted")
    return getattr(value, "kind", "scripted")


PilotConfig = Annotated[
    Union[Annotated[ScriptedPilotConfig, Tag("scripted")]],
    Discriminator(_pilot_kind),
]
