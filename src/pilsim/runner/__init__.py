"""The closed loop: stages, fixed-step loop, real-time pacing, run set-up."""

from pilsim.runner.loop import RunResult, RunStatus, run_loop
from pilsim.runner.setup import PreparedRun, execute, find_aircraft, prepare_run

__all__ = ["PreparedRun", "RunResult", "RunStatus", "execute", "find_aircraft", "prepare_run", "run_loop"]
