"""Exceptions that end a run after it started (exit code 1, log closed).

Bad input before a run starts is :class:`pilsim.scenario.base.ConfigError` (exit code 2).
"""


class SimulationDiverged(RuntimeError):
    """The simulation left its valid state: NaN or infinite values, ground impact, envelope exit.

    Parameters
    ----------
    reason : str
        Short machine-readable cause, e.g. ``"non_finite_state"`` or ``"ground_impact"``.
    detail : str
        One human-readable line.
    """

    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(f"{reason}: {detail}")
        self.reason = reason
        self.detail = detail
