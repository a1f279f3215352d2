r"""The vestibular block: canals and otoliths of one observer, stepped at a fixed frame time.

Two instances of the same block judge one frame: one on the aircraft motion at the pilot, one on
the simulator cabin motion at the pilot (:class:`CuePerception` holds the pair). Inputs are body
axes, SI: specific force f = a - g (about (0, 0, -9.81) m/s² in level flight) and angular rate
(p, q, r). Outputs are perceived specific force and perceived angular rate in the same units (see
:mod:`pilsim.perception.parameters` for the gain normalisation).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pilsim.perception.discretise import N_CHANNELS, VestibularKernel, build_kernel
from pilsim.perception.parameters import VestibularParameters, vestibular_parameters
from pilsim.scenario.perception import PerceptionConfig
from pilsim.units import G0_MPS2


def _vector3(name: str, value: object) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (3,):
        raise ValueError(f"{name} must have shape (3,), got {arr.shape}")
    return arr


def _series3(name: str, value: object) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"{name} must have shape (N, 3), got {arr.shape}")
    return arr


class VestibularModel:
    r"""Semicircular canals (p, q, r) and otoliths (f_x, f_y, f_z) as one discrete linear block.

    Parameters
    ----------
    config : PerceptionConfig
        Selects the parameter set and the otolith gain normalisation.
    dt_s : float
        Frame time of :meth:`step`.

    Notes
    -----
    The state starts at the steady state of level, unaccelerated flight
    (f = (0, 0, -g0), omega = 0); call :meth:`reset` with the first input of a run so that a
    trimmed start has no transient. :meth:`run` applies :meth:`step` to every row of an array,
    continuing from the current state, so offline and in-the-loop results are identical.

    Examples
    --------
    >>> vm = VestibularModel(PerceptionConfig(), dt_s=1 / 120)
    >>> vm.reset(np.array([0.0, 0.0, -9.81]), np.zeros(3))
    >>> f_hat, omega_hat = vm.step(np.array([0.1, 0.0, -9.81]), np.zeros(3))
    """

    __slots__ = ("parameters", "kernel", "_m", "_z", "_nm", "_nf", "_y_ref")

    def __init__(self, config: PerceptionConfig, dt_s: float) -> None:
        self.parameters: VestibularParameters = vestibular_parameters(config)
        self.kernel: VestibularKernel = build_kernel(self.parameters.transfer_functions(), dt_s)
        self._m = self.kernel.transition
        self._nm = self.kernel.n_memory
        self._nf = self._nm + 3
        self._z = np.zeros(self._nm + N_CHANNELS)
        self._y_ref = np.zeros(N_CHANNELS)
        self.reset(np.array([0.0, 0.0, -G0_MPS2]), np.zeros(3))

    @property
    def dt_s(self) -> float:
        """Frame time the block was discretised for."""
        return self.kernel.dt_s

    def reset(self, f0_mps2: np.ndarray, omega0_radps: np.ndarray) -> None:
        """Put the block in the steady state of a constant input.

        Parameters
        ----------
        f0_mps2 : array_like, shape (3,)
            Specific force held since the infinite past (e.g. the trimmed state).
        omega0_radps : array_like, shape (3,)
            Angular rate held since the infinite past.
        """
        u0 = np.concatenate([_vector3("f0_mps2", f0_mps2), _vector3("omega0_radps", omega0_radps)])
        self._z[: self._nm] = self.kernel.steady_map @ u0
        self._z[self._nm:] = u0
        # The output of the steady state, from the kernel itself (not the analytic DC gain), so a
        # reference subtracted later matches the first step bit for bit.
        self._y_ref = (self._m @ self._z)[self._nm:]

    @property
    def reference_output(self) -> tuple[np.ndarray, np.ndarray]:
        """Perceived ``(f_hat_mps2, omega_hat_radps)`` of the steady state set by :meth:`reset`."""
        return self._y_ref[:3].copy(), self._y_ref[3:].copy()

    @property
    def memory(self) -> np.ndarray:
        """Copy of the explicit state: channel states followed by the last inputs."""
        return self._z[: self._nm].copy()

    def set_memory(self, memory: np.ndarray) -> None:
        """Restore a state previously read from :attr:`memory`."""
        memory = np.asarray(memory, dtype=float)
        if memory.shape != (self._nm,):
            raise ValueError(f"memory must have shape ({self._nm},), got {memory.shape}")
        self._z[: self._nm] = memory

    def step(self, f_mps2: np.ndarray, omega_radps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Advance one frame.

        Parameters
        ----------
        f_mps2 : ndarray, shape (3,)
            Specific force at the pilot, body axes.
        omega_radps : ndarray, shape (3,)
            Angular rate (p, q, r).

        Returns
        -------
        f_hat_mps2, omega_hat_radps : ndarray, shape (3,)
            Perceived specific force and angular rate (fresh arrays, safe to keep).
        """
        # Deliberately unchecked: two slice assignments and one product are the whole per-frame
        # cost; a wrong length still raises in the assignment.
        z = self._z
        nm = self._nm
        nf = self._nf
        z[nm:nf] = f_mps2
        z[nf:] = omega_radps
        w = self._m @ z
        z[:nm] = w[:nm]
        return w[nm:nf], w[nf:]

    def run(self, f_mps2: np.ndarray, omega_radps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Apply :meth:`step` to every row, continuing from the current state.

        Parameters
        ----------
        f_mps2, omega_radps : array_like, shape (N, 3)
            Input series at the frame time of the block.

        Returns
        -------
        f_hat_mps2, omega_hat_radps : ndarray, shape (N, 3)
        """
        f = _series3("f_mps2", f_mps2)
        w = _series3("omega_radps", omega_radps)
        if f.shape != w.shape:
            raise ValueError(f"f_mps2 {f.shape} and omega_radps {w.shape} must have equal shapes")
        f_hat = np.empty_like(f)
        w_hat = np.empty_like(w)
        step = self.step
        for k in range(f.shape[0]):
            f_hat[k], w_hat[k] = step(f[k], w[k])
        return f_hat, w_hat


def perceive(
    f_mps2: np.ndarray, omega_radps: np.ndarray, *, config: PerceptionConfig, dt_s: float
) -> tuple[np.ndarray, np.ndarray]:
    """Perceived motion of a whole series that starts in steady state at its first sample.

    Parameters
    ----------
    f_mps2, omega_radps : array_like, shape (N, 3)
        Specific force and angular rate series.
    config : PerceptionConfig
        Model selection.
    dt_s : float
        Sample interval of the series.

    Returns
    -------
    f_hat_mps2, omega_hat_radps : ndarray, shape (N, 3)
    """
    f = _series3("f_mps2", f_mps2)
    w = _series3("omega_radps", omega_radps)
    model = VestibularModel(config, dt_s)
    model.reset(f[0], w[0])
    return model.run(f, w)


@dataclass(frozen=True, slots=True)
class PerceivedCues:
    """Perceived motion of one frame for the aircraft and the simulator (body axes, SI)."""

    f_aircraft_mps2: np.ndarray
    omega_aircraft_radps: np.ndarray
    f_simulator_mps2: np.ndarray
    omega_simulator_radps: np.ndarray


class CuePerception:
    """The same vestibular block applied to the aircraft and to the simulator motion at the pilot.

    Parameters
    ----------
    config : PerceptionConfig
        Model selection (shared by both observers).
    dt_s : float
        Frame time.
    """

    __slots__ = ("aircraft", "simulator")

    def __init__(self, config: PerceptionConfig, dt_s: float) -> None:
        self.aircraft = VestibularModel(config, dt_s)
        self.simulator = VestibularModel(config, dt_s)

    def reset(
        self,
        *,
        f0_aircraft_mps2: np.ndarray,
        omega0_aircraft_radps: np.ndarray,
        f0_simulator_mps2: np.ndarray,
        omega0_simulator_radps: np.ndarray,
    ) -> None:
        """Put both observers in the steady state of their own initial motion."""
        self.aircraft.reset(f0_aircraft_mps2, omega0_aircraft_radps)
        self.simulator.reset(f0_simulator_mps2, omega0_simulator_radps)

    def step(
        self,
        *,
        f_aircraft_mps2: np.ndarray,
        omega_aircraft_radps: np.ndarray,
        f_simulator_mps2: np.ndarray,
        omega_simulator_radps: np.ndarray,
    ) -> PerceivedCues:
        """Advance both observers one frame."""
        fa, wa = self.aircraft.step(f_aircraft_mps2, omega_aircraft_radps)
        fs, ws = self.simulator.step(f_simulator_mps2, omega_simulator_radps)
        return PerceivedCues(f_aircraft_mps2=fa, omega_aircraft_radps=wa,
                             f_simulator_mps2=fs, omega_simulator_radps=ws)
