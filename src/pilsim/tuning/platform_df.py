r"""Platform describing functions for tuning: identified on the model, measured, or analytic.

Three sources (``[platform_df.CHANNEL] kind``):

``model``
    The platform model identified by simulation as the paper identifies the real platform
    (§3.1.1, FIG 9b, FIG 11): AGARD sinusoids of a fraction of the DOF's limit go into the direct
    cabin position path of :class:`pilsim.cueing.MotionCueing` (bypassing its filters) and
    through :class:`pilsim.platform.HexapodPlatform`; the DF is the actual over the commanded
    pose of the DOF at each frequency (:func:`pilsim.ident.identify`), optionally corrected for
    the command delay τ1 (Eq. 9; the paper's DFs are, §3.1.3).
``file``
    A describing function measured elsewhere (``pil identify`` JSON).
``second_order``
    :math:`K (k_a s^2 + k_v 2\zeta\omega_n s + \omega_n^2)/(s^2 + 2\zeta\omega_n s + \omega_n^2)
    e^{-s\tau}`.

Between the frequencies of a DF (identified or measured) the response is interpolated linearly
in log-frequency: log-magnitude and unwrapped phase. Outside its range it is not extrapolated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pilsim.cueing import Channel, MotionCueing
from pilsim.ident import (
    AgardPlan,
    AmplitudeMode,
    DescribingFunction,
    MotionLimits,
    SecondOrderDelayModel,
    excitation_amplitudes,
    generate_excitation,
    identify,
)
from pilsim.platform import HexapodPlatform, delay_frames
from pilsim.scenario.cueing import CueingConfig
from pilsim.scenario.platform import PlatformConfig
from pilsim.scenario.tuning import FileDFConfig, ModelDFConfig, SecondOrderDFConfig
from pilsim.units import G0_MPS2

__all__ = ["PlatformResponse", "identify_platform_channel", "platform_response", "second_order_response"]


@dataclass(frozen=True, eq=False)
class PlatformResponse:
    """Frequency response of one platform DOF, from commanded to actual motion.

    Attributes
    ----------
    channel : str
    kind : str
        ``"model"``, ``"file"`` or ``"second_order"``.
    describing_function : DescribingFunction or None
        The identified or measured points (None for the analytic source).
    analytic : SecondOrderDFConfig or None
    label : str
        One line saying what the response is, for tables and plots.
    """

    channel: str
    kind: str
    describing_function: DescribingFunction | None
    analytic: SecondOrderDFConfig | None
    label: str

    @property
    def measured_frequencies_hz(self) -> np.ndarray | None:
        """Frequencies of the DF points, ascending (None for the analytic source)."""
        if self.describing_function is None:
            return None
        return np.sort(self.describing_function.frequency_hz)

    @property
    def frequency_range_hz(self) -> tuple[float, float]:
        """Range where :meth:`at` is defined."""
        f = self.measured_frequencies_hz
        return (0.0, math.inf) if f is None else (float(f[0]), float(f[-1]))

    def covers(self, f_min_hz: float, f_max_hz: float) -> bool:
        """True if ``[f_min_hz, f_max_hz]`` lies inside :attr:`frequency_range_hz`."""
        lo, hi = self.frequency_range_hz
        return lo * (1 - 1e-9) <= f_min_hz and f_max_hz <= hi * (1 + 1e-9)

    def at(self, frequency_hz: np.ndarray) -> np.ndarray:
        """Complex response at ``frequency_hz`` (interpolated between DF points).

        Raises
        ------
        ValueError
            For a frequency outside :attr:`frequency_range_hz`.
        """
        f = np.asarray(frequency_hz, dtype=float)
        if self.analytic is not None:
            return second_order_response(self.analytic, f)
        df = self.describing_function
        order = np.argsort(df.frequency_hz)
        fd = df.frequency_hz[order]
        lo, hi = self.frequency_range_hz
        if np.any(f < lo * (1 - 1e-9)) or np.any(f > hi * (1 + 1e-9)):
            raise ValueError(
                f"{self.channel}: the platform DF covers {lo:.4g}-{hi:.4g} Hz, asked for "
                f"{f.min():.4g}-{f.max():.4g} Hz"
            )
        log_mag = np.log(np.abs(df.response[order]))
        phase = np.unwrap(np.angle(df.response[order]))
        x = np.log(np.clip(f, lo, hi))
        return np.exp(np.interp(x, np.log(fd), log_mag) + 1j * np.interp(x, np.log(fd), phase))


def second_order_response(source: SecondOrderDFConfig, frequency_hz: np.ndarray) -> np.ndarray:
    """Analytic DF of a :class:`SecondOrderDFConfig` at ``frequency_hz``."""
    f = np.asarray(frequency_hz, dtype=float)
    if source.velocity_feedforward == 0.0 and source.acceleration_feedforward == 0.0:
        model = SecondOrderDelayModel(
            natural_frequency_hz=source.natural_frequency_hz, damping=source.damping,
            gain=source.gain, delay_s=source.delay_ms * 1e-3,
        )
        return model.frequency_response(f)
    s = 2j * np.pi * f
    wn = 2.0 * math.pi * source.natural_frequency_hz
    c = 2.0 * source.damping * wn
    num = source.acceleration_feedforward * s * s + source.velocity_feedforward * c * s + wn * wn
    return source.gain * num / (s * s + c * s + wn * wn) * np.exp(-s * source.delay_ms * 1e-3)


def _dof_limits(platform: PlatformConfig, dof: int) -> MotionLimits:
    lim = platform.limits
    return MotionLimits(
        excursion_limit=lim.excursion[dof], velocity_limit=lim.velocity[dof],
        acceleration_limit=lim.acceleration[dof],
    )


def identify_platform_channel(
    platform: PlatformConfig, channel: str, source: ModelDFConfig
) -> DescribingFunction:
    """Identify one DOF of the platform model through the direct cabin position path.

    Parameters
    ----------
    platform : PlatformConfig
    channel : {"surge", ..., "yaw"}
        The DOF (pose index of :class:`pilsim.cueing.Channel`).
    source : ModelDFConfig
        Harmonics, hold, amplitude fraction, rate, delay correction.

    Returns
    -------
    DescribingFunction
        Actual over commanded pose, τ1 removed if ``source.remove_command_delay``.
    """
    dof = Channel(channel).index
    dt_s = 1.0 / source.sample_rate_hz
    plan = AgardPlan(harmonics=tuple(source.harmonics), hold_s=source.hold_s)
    amplitudes = excitation_amplitudes(
        plan.frequencies_hz, mode=AmplitudeMode.FRACTION_OF_LIMIT, value=source.amplitude_fraction,
        limits=_dof_limits(platform, dof),
    )
    excitation = generate_excitation(plan, amplitudes, sample_rate_hz=source.sample_rate_hz)
    cueing = MotionCueing(CueingConfig(), dt_s=dt_s)
    plant = HexapodPlatform(platform, dt_s, seed=0)

    def system(u: np.ndarray) -> np.ndarray:
        n = u.size
        f_rest = np.zeros((n, 3))
        f_rest[:, 2] = -G0_MPS2
        direct = np.zeros((n, 6))
        direct[:, dof] = u
        cueing.reset()
        command = cueing.run(f_rest, np.zeros((n, 3)), direct_position=direct)
        trace = plant.run(command.pose, command.velocity, command.acceleration)
        return trace.pose[:, dof]

    delay_s = 0.0
    if source.remove_command_delay:
        delay_s = delay_frames(platform.dynamics.command_delay_s, dt_s) * dt_s
    return identify(system, excitation, command_delay_s=delay_s)


def platform_response(
    channel: str,
    source: ModelDFConfig | FileDFConfig | SecondOrderDFConfig,
    *,
    platform: PlatformConfig,
    measured: DescribingFunction | None = None,
) -> PlatformResponse:
    """Build the :class:`PlatformResponse` of a channel from its source.

    ``measured`` is the file's DF for ``kind = "file"`` (read by the config loader).
    """
    if source.kind == "second_order":
        ff = ""
        if source.velocity_feedforward or source.acceleration_feedforward:
            ff = f", feed-forward k_v={source.velocity_feedforward:g}, k_a={source.acceleration_feedforward:g}"
        label = (f"second order f_n={source.natural_frequency_hz:g} Hz, ζ={source.damping:g}, "
                 f"τ={source.delay_ms:g} ms{ff}")
        return PlatformResponse(channel, "second_order", None, source, label)
    if source.kind == "file":
        if measured is None:
            raise ValueError(f"{channel}: kind file needs the measured describing function")
        df = measured
        if source.remove_delay_ms:
            df = DescribingFunction.from_response(
                df.frequency_hz, df.response * np.exp(2j * np.pi * df.frequency_hz * source.remove_delay_ms * 1e-3),
                noise_ratio=df.noise_ratio, input_noise_ratio=df.input_noise_ratio,
            )
        return PlatformResponse(channel, "file", df, None, f"measured DF ({source.path})")
    df = identify_platform_channel(platform, channel, source)
    dyn = platform.dynamics
    dof = Channel(channel).index
    label = (f"platform model identified at {100 * source.amplitude_fraction:g} % of limits "
             f"(servo {dyn.natural_frequency_hz[dof]:g} Hz, ζ={dyn.damping_ratio[dof]:g}, "
             f"τ1={dyn.command_delay_ms:g} ms{' removed' if source.remove_command_delay else ''})")
    return PlatformResponse(channel, "model", df, None, label)
