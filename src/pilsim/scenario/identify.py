"""Configuration of ``pil identify``: which paths of the motion system to excite, and how."""

from __future__ import annotations

from enum import StrEnum

from pydantic import Field, ValidationInfo, field_validator, model_validator

from pilsim.scenario.base import ConfigModel, FolderName
from pilsim.scenario.cueing import CueingConfig
from pilsim.scenario.platform import PlatformConfig

CHANNELS = ("surge", "sway", "heave", "roll", "pitch", "yaw")


class IdentPath(StrEnum):
    """Which part of the motion system a test measures (paper §3.1.1, §3.2.1)."""

    TOTAL = "total"
    """H_ca+p: input into the aircraft acceleration / angular-rate inputs of the cueing."""
    CUEING = "cueing"
    """H_ca: the cueing algorithm alone (its commanded cabin motion)."""
    PLATFORM = "platform"
    """H_p: the platform alone, through the direct cabin position path."""


class SignalKindName(StrEnum):
    """Kind of a recorded signal."""

    POSITION = "position"
    VELOCITY = "velocity"
    ACCELERATION = "acceleration"


class ExcitationConfig(ConfigModel):
    """``[excitation]``: the AGARD AR-144 frequencies and timing (paper Eq. 6)."""

    window_samples: int = Field(1024, ge=16, description="N, samples of the analysis window at window_rate_hz.")
    window_rate_hz: float = Field(60.0, gt=0.0, description="f_s, the host rate the window is defined at, Hz.")
    harmonics: tuple[int, ...] = Field(
        (1, 2, 5, 8, 10, 15, 20, 50, 80, 100), min_length=1, description="k_i: periods per window."
    )
    hold_s: float = Field(19.0, gt=0.0, description="Time each frequency is held (settling + window), s.")
    fade_s: float = Field(0.0, ge=0.0, description="Raised-cosine fade in/out of each segment, s.")

    @model_validator(mode="after")
    def _window_fits(self) -> "ExcitationConfig":
        if any(k <= 0 for k in self.harmonics):
            raise ValueError("harmonics must all be positive whole numbers of periods")
        if self.hold_s < self.window_samples / self.window_rate_hz + 2.0 * self.fade_s:
            raise ValueError(
                f"hold_s {self.hold_s:g} s is shorter than the analysis window "
                f"{self.window_samples / self.window_rate_hz:.3f} s (plus fades)"
            )
        return self


class TestConfig(ConfigModel):
    """``[[tests]]``: one path, its channels and amplitudes (paper FIG 9)."""

    path: IdentPath = Field(description="total, cueing or platform.")
    channels: tuple[str, ...] = Field(CHANNELS, min_length=1, description="Channels to excite.")
    linear_amplitude_mps2: float = Field(
        1.177, gt=0.0, description="total/cueing: constant acceleration amplitude, m/s^2 (0.12 g, paper FIG 12)."
    )
    angular_amplitude_degps: float = Field(
        1.9, gt=0.0, description="total/cueing: constant angular-rate amplitude, deg/s (paper FIG 13)."
    )
    limit_fraction: float = Field(
        0.1, gt=0.0, le=1.0,
        description="platform: amplitude as a fraction of the largest sinusoid the DOF can do at each "
        "frequency (excursion, velocity, acceleration limits; paper FIG 9b, FIG 11 at 10 %).",
    )

    @model_validator(mode="after")
    def _known_channels(self) -> "TestConfig":
        unknown = [c for c in self.channels if c not in CHANNELS]
        if unknown:
            raise ValueError(f"unknown channel {unknown[0]!r} (expected {', '.join(CHANNELS)})")
        return self


class ColumnsConfig(ConfigModel):
    """Where one channel's input and output are in measured data."""

    input: str = Field(min_length=1, description="CSV column, or MCAP 'topic:field[index]', of the excitation.")
    output: str = Field(min_length=1, description="CSV column, or MCAP 'topic:field[index]', of the response.")
    input_kind: SignalKindName = Field(SignalKindName.ACCELERATION, description="What the input column holds.")
    output_kind: SignalKindName = Field(SignalKindName.ACCELERATION, description="What the output column holds.")


class SourceKind(StrEnum):
    """Where the test data come from."""

    MODEL = "model"
    CSV = "csv"
    MCAP = "mcap"


class SourceConfig(ConfigModel):
    """``[source]``: simulate with pilsim's models, or read measured data (CSV or MCAP)."""

    kind: SourceKind = Field(SourceKind.MODEL, description="model, csv or mcap.")
    file: str | None = Field(None, description="csv/mcap: the data file, relative to this file.")
    time_column: str = Field("time_s", min_length=1, description="csv: the time column, s.")
    columns: dict[str, dict[str, ColumnsConfig]] = Field(
        default_factory=dict,
        description="csv/mcap: per path (total, cueing, platform) and channel, its columns "
        "([source.columns.platform.sway] input = ..., output = ...).",
    )

    @model_validator(mode="after")
    def _file_for_data(self) -> "SourceConfig":
        if self.kind is not SourceKind.MODEL and not self.file:
            raise ValueError(f"a {self.kind.value} source needs 'file'")
        for path in self.columns:
            if path not in {p.value for p in IdentPath}:
                raise ValueError(f"columns: unknown path {path!r} (expected total, cueing or platform)")
        return self


class FitConfig(ConfigModel):
    """``[fit]``: the platform's drive-logic model per DOF fitted to the platform describing functions.

    The model is the one ``pil run`` steps (:mod:`pilsim.ident.drive_fit`); its delay is held at
    the command delay τ1 that Eq. 9 removes (measured by the step test for the model source).
    """

    enabled: bool = Field(True, description="Fit the drive-logic model to the platform path.")


class DelaysConfig(ConfigModel):
    """``[delays]``: measure the command-path and measurement-path delays (paper §3.1.2-3.1.3)."""

    enabled: bool = Field(True, description="Measure the delays (model source only).")
    sawtooth_period_s: float = Field(1.1, gt=0.0, description="Period of the saw-tooth time reference, s.")
    step_size_m: float = Field(0.01, gt=0.0, le=0.2, description="Heave step in the direct position path, m.")


class IdentifyConfig(ConfigModel):
    """A ``pil identify`` file: the motion system model and the tests to run on it."""

    name: FolderName = Field("identify", description="Name (of the output folder); defaults to the file's stem.")
    rate_hz: float = Field(120.0, ge=10.0, le=2000.0, description="Rate of the simulated or recorded data, Hz.")
    seed: int = Field(0, ge=0, description="Seed of the sensor noise.")
    correct_command_delay: bool = Field(
        True, description="Remove the command-path delay tau1 from the phase (paper Eq. 9)."
    )
    cueing: CueingConfig = Field(default_factory=CueingConfig, description="The cueing algorithm ([cueing]).")
    platform: PlatformConfig = Field(default_factory=PlatformConfig, description="The platform model ([platform]).")
    excitation: ExcitationConfig = Field(default_factory=ExcitationConfig)
    tests: tuple[TestConfig, ...] = Field(
        (TestConfig(path=IdentPath.TOTAL), TestConfig(path=IdentPath.CUEING), TestConfig(path=IdentPath.PLATFORM)),
        min_length=1, description="The tests ([[tests]]).",
    )
    source: SourceConfig = Field(default_factory=SourceConfig)
    fit: FitConfig = Field(default_factory=FitConfig)
    delays: DelaysConfig = Field(default_factory=DelaysConfig)

    @field_validator("excitation")
    @classmethod
    def _below_nyquist(cls, excitation: ExcitationConfig, info: ValidationInfo) -> ExcitationConfig:
        # Data at rate_hz cannot hold a harmonic at or above half of it: it would alias.
        rate_hz = info.data.get("rate_hz")
        if rate_hz is None:
            return excitation  # rate_hz failed; its own error names it
        for i, k in enumerate(excitation.harmonics):
            f_hz = k * excitation.window_rate_hz / excitation.window_samples
            if f_hz >= 0.5 * rate_hz:
                raise ValueError(
                    f"harmonics[{i}] = {k} is {f_hz:.4g} Hz, not below the Nyquist frequency "
                    f"{0.5 * rate_hz:g} Hz of rate_hz = {rate_hz:g} Hz"
                )
        return excitation
