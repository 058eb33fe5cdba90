"""Input checks shared by the public entry points.

Every error names the parameter, shows the value it got and says what is allowed.
"""

from __future__ import annotations

import numbers

import numpy as np


def _show(value, limit: int = 80) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def check_probability(name: str, value) -> float:
    """A number in [0, 1]."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number in [0, 1], got {_show(value)}")
    value = float(value)
    if not 0.0 <= value <= 1.0:
        raise ValueError(f"{name} must be in [0, 1], got {value!r}")
    return value


def check_gamma(gamma) -> float:
    """A discount factor in [0, 1]; whether 1 is allowed depends on the MDP (see dp)."""
    return check_probability("gamma", gamma)


def check_positive_int(name: str, value, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer >= {minimum}, got {_show(value)}")
    if value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def check_nonnegative(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number >= 0, got {_show(value)}")
    value = float(value)
    if not (np.isfinite(value) and value >= 0.0):
        raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
    return value


def check_weights(weights, n_objectives: int) -> np.ndarray:
    """Objective weights: n_objectives finite numbers >= 0, not all zero.

    Returned normalised to sum to 1 (the synthetic objective's convention), so
    ``(1, 1)`` and ``(0.5, 0.5)`` mean the same trade-off.
    """
    try:
        w = np.asarray(weights, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(
            f"weights must be a sequence of {n_objectives} numbers, got {_show(weights)}"
        ) from None
    if w.shape != (n_objectives,):
        raise ValueError(
            f"weights must have length {n_objectives} (one per objective), "
            f"got shape {w.shape} from {_show(weights)}"
        )
    if not np.all(np.isfinite(w)):
        raise ValueError(f"weights must be finite, got {_show(weights)}")
    if np.any(w < 0):
        raise ValueError(f"weights must be >= 0, got {_show(weights)}")
    total = w.sum()
    if total <= 0:
        raise ValueError(
            f"weights must not all be zero (they are normalised), got {_show(weights)}"
        )
    return w / total
