"""Text products of an identification: the fitted platform table and a describing-function table."""

from __future__ import annotations

import numpy as np

from pilsim.ident.session import IdentificationResult
from pilsim.scenario.identify import CHANNELS, IdentifyConfig


def platform_dynamics_toml(config: IdentifyConfig, result: IdentificationResult) -> str:
    """A ``[platform.dynamics]`` table with the fitted servo parameters, ready for a scenario.

    Channels without a fit keep the configured values; the command delay is the mean fitted
    delay over the fitted channels.
    """
    dynamics = config.platform.dynamics
    frequency = list(dynamics.natural_frequency_hz)
    damping = list(dynamics.damping_ratio)
    delays, lines = [], []
    for i, channel in enumerate(CHANNELS):
        fit = result.fits.get(f"platform/{channel}")
        if fit is None:
            continue
        frequency[i] = fit.model.natural_frequency_hz
        damping[i] = fit.model.damping
        delays.append(fit.model.delay_s)
        lines.append(
            f"# {channel:5s}: f_n {fit.model.natural_frequency_hz:.4f} Hz, zeta {fit.model.damping:.4f}, "
            f"gain {fit.model.gain:.4f}, delay {fit.model.delay_s * 1e3:.1f} ms, VAF {fit.variance_accounted_for:.5f}"
        )
    delay_ms = 1e3 * float(np.mean(delays)) if delays else dynamics.command_delay_ms
    numbers = lambda values: "[" + ", ".join(f"{v:.6g}" for v in values) + "]"  # noqa: E731
    return "\n".join(
        [f"# Platform model fitted by pil identify ({config.name}): delay + second order per DOF.", *lines,
         "[platform.dynamics]",
         f"command_delay_ms = {delay_ms:.6g}",
         f"natural_frequency_hz = {numbers(frequency)}",
         f"damping_ratio = {numbers(damping)}", ""]
    )


def markdown_table(result: IdentificationResult) -> str:
    """Every describing function as a markdown table: frequency, magnitude, phase, noise ratio."""
    out = []
    for key, df in result.describing.items():
        out.append(f"\n### {key}\n\n| f (Hz) | magnitude | phase (deg) | noise ratio |\n|---:|---:|---:|---:|")
        for f, m, p, n in zip(df.frequency_hz, df.magnitude, df.phase_deg, df.noise_ratio):
            out.append(f"| {f:.3f} | {m:.4f} | {p:.1f} | {n:.4f} |")
    return "\n".join(out) + "\n"
