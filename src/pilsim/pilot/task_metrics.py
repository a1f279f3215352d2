"""Task metrics of a bank-hold task (wake encounter): how far it rolled, how fast it recovered."""

from __future__ import annotations

import numpy as np


def bank_task_metrics(
    time_s: np.ndarray,
    bank_rad: np.ndarray,
    roll_rate_radps: np.ndarray,
    aileron: np.ndarray,
    *,
    target_bank_rad: float = 0.0,
    recovery_band_rad: float = np.radians(5.0),
) -> dict[str, float | None]:
    """Figures of a bank-angle hold over a run.

    Parameters
    ----------
    time_s, bank_rad, roll_rate_radps, aileron : ndarray, shape (N,)
        Time, bank angle, roll rate and the pilot's aileron input per frame.
    target_bank_rad : float
        Bank angle the task holds.
    recovery_band_rad : float
        Band around the target that counts as recovered.

    Returns
    -------
    dict
        ``peak_bank_deg`` (largest |bank|), ``rms_bank_error_deg``, ``peak_roll_rate_degps``,
        ``left_band`` (bank ever outside the recovery band), ``recovered`` (back in the band at
        the end, to stay), ``time_to_recover_s`` (from the first exit of the band to the last
        re-entry; None if it never left or never recovered), ``aileron_rms`` and
        ``aileron_rate_rms_per_s`` (control activity).
    """
    if len(time_s) == 0:
        return {}
    error = bank_rad - target_bank_rad
    outside = np.abs(error) > recovery_band_rad
    recover: float | None = None
    if outside.any() and not outside[-1]:
        first_out = int(np.argmax(outside))
        last_out = len(outside) - 1 - int(np.argmax(outside[::-1]))
        recover = float(time_s[last_out + 1] - time_s[first_out])
    dt = float(time_s[1] - time_s[0]) if len(time_s) > 1 else 1.0
    rate = np.diff(aileron) / dt if len(aileron) > 1 else np.zeros(1)
    return {
        "peak_bank_deg": float(np.degrees(np.max(np.abs(bank_rad)))),
        "rms_bank_error_deg": float(np.degrees(np.sqrt(np.mean(error**2)))),
        "peak_roll_rate_degps": float(np.degrees(np.max(np.abs(roll_rate_radps)))),
        "left_band": bool(outside.any()),
        "recovered": bool(not outside[-1]),
        "time_to_recover_s": recover,
        "aileron_rms": float(np.sqrt(np.mean(aileron**2))),
        "aileron_rate_rms_per_s": float(np.sqrt(np.mean(rate**2))),
    }
