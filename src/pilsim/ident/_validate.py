"""Argument checks shared by the delay estimators (one message style for all)."""

from __future__ import annotations

import math

import numpy as np

from pilsim.ident.errors import IdentificationError

# Guards the floor of t*rate against rounding when the rates are integer multiples.
RATE_EPS = 1e-9


def check_positive(name: str, value: float) -> None:
    """Raise unless ``value`` is a positive finite number."""
    if not (math.isfinite(value) and value > 0.0):
        raise IdentificationError(f"{name} must be positive and finite, got {value!r}")


def finite_series(name: str, values: np.ndarray) -> np.ndarray:
    """``values`` as a finite 1-D float array, or raise naming ``name``."""
    x = np.asarray(values, dtype=float)
    if x.ndim != 1:
        raise IdentificationError(f"{name} must be one-dimensional, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise IdentificationError(f"{name} has non-finite samples")
    return x
