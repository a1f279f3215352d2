"""Text products of an identification: the fitted platform table and a describing-function table."""

from __future__ import annotations


from pilsim.ident.session import IdentificationResult
from pilsim.scenario.identify import CHANNELS, IdentifyConfig


def platform_dynamics_toml(config: IdentifyConfig, result: IdentificationResult) -> str:
    """A ``[platform.dynamics]`` table with the fitted drive logic, ready for a scenario.

    Channels without a fit keep the configured values. The command delay is the τ1 the fits
    held and Eq. 9 removed (the step-test measurement for the model source), so a scenario with
    this table reproduces the identified describing functions.
    """
    dynamics = config.platform.dynamics
    columns = {
        "natural_frequency_hz": list(dynamics.natural_frequency_hz),
        "damping_ratio": list(dynamics.damping_ratio),
        "velocity_feedforward": list(dynamics.velocity_feedforward),
        "acceleration_feedforward": list(dynamics.acceleration_feedforward),
    }
    delay_ms, lines = dynamics.command_delay_ms, []
    for i, channel in enumerate(CHANNELS):
        fit = result.fits.get(f"platform/{channel}")
        if fit is None:
            continue
        values = fit.model.as_platform_config()
        for key, column in columns.items():
            column[i] = values[key]
        delay_ms = values["command_delay_ms"]
        lines.append(
            f"# {channel:5s}: f_n {values['natural_frequency_hz']:.4f} Hz, zeta {values['damping_ratio']:.4f}, "
            f"v_ff {values['velocity_feedforward']:.4f}, a_ff {values['acceleration_feedforward']:.4f}; "
            f"largest difference to the DF {100 * fit.max_magnitude_error:.3f} %, {fit.max_phase_error_deg:.3f} deg"
        )
    if "command_delay_s" in result.delays:
        delay_ms = 1e3 * result.delays["command_delay_s"]
    numbers = lambda values: "[" + ", ".join(f"{v:.6g}" for v in values) + "]"  # noqa: E731
    return "\n".join(
        [f"# Platform drive logic fitted by pil identify ({config.name}), delay tau1 held at "
         f"{delay_ms:.4g} ms.", *lines,
         "[platform.dynamics]",
         f'servo_mode = "{dynamics.servo_mode.value}"',
         f"command_delay_ms = {delay_ms:.10g}",
         *(f"{key} = {numbers(column)}" for key, column in columns.items()), ""]
    )


def markdown_table(result: IdentificationResult) -> str:
    """Every describing function as a markdown table: frequency, magnitude, phase, noise ratio."""
    out = []
    for key, df in result.describing.items():
        out.append(f"\n### {key}\n\n| f (Hz) | magnitude | phase (deg) | noise ratio |\n|---:|---:|---:|---:|")
        for f, m, p, n in zip(df.frequency_hz, df.magnitude, df.phase_deg, df.noise_ratio):
            out.append(f"| {f:.3f} | {m:.4f} | {p:.1f} | {n:.4f} |")
    return "\n".join(out) + "\n"
