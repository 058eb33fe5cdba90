"""Schedules over episodes for the exploration parameter (epsilon or tau).

Episode numbers start at 0. Each schedule is a pure function of the episode,

    constant:     x_e = x0
    linear:       x_e = max(floor, x0 - (x0 - floor) e / (n - 1))   reaching floor at e = n - 1
    exponential:  x_e = max(floor, x0 * rate^e)                     0 < rate < 1

and a small frozen class holding the parameters (what a strategy carries).
``values(episodes)`` gives the whole (episodes,) array the learner uses.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from ._checks import _show, check_positive_int


def _check_value(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number >= 0, got {_show(value)}")
    value = float(value)
    if not (math.isfinite(value) and value >= 0):
        raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
    return value


def linear_decay(episode, start: float, floor: float, episodes: int):
    """``max(floor, start - (start - floor) e / (episodes - 1))`` for episode(s) e."""
    e = np.asarray(episode, dtype=float)
    frac = e / max(episodes - 1, 1)
    return np.maximum(floor, start - (start - floor) * frac)


def exponential_decay(episode, start: float, floor: float, rate: float):
    """``max(floor, start * rate ** e)`` for episode(s) e."""
    e = np.asarray(episode, dtype=float)
    return np.maximum(floor, start * rate**e)


@dataclass(frozen=True)
class Constant:
    """The same value every episode (standard MQ-Learning's fixed epsilon)."""

    value: float

    def __post_init__(self):
        object.__setattr__(self, "value", _check_value("value", self.value))

    def values(self, episodes: int) -> np.ndarray:
        return np.full(check_positive_int("episodes", episodes), self.value)

    @property
    def floor(self) -> float:
        return self.value


@dataclass(frozen=True)
class LinearDecay:
    """From ``start`` down to ``floor`` in a straight line over ``episodes`` episodes,
    then ``floor``."""

    start: float
    floor: float
    episodes: int

    def __post_init__(self):
        object.__setattr__(self, "start", _check_value("start", self.start))
        object.__setattr__(self, "floor", _check_value("floor", self.floor))
        object.__setattr__(self, "episodes", check_positive_int("episodes", self.episodes))
        if self.floor > self.start:
            raise ValueError(f"floor must be <= start, got floor {self.floor} > start {self.start}")

    def values(self, episodes: int) -> np.ndarray:
        n = check_positive_int("episodes", episodes)
        return linear_decay(np.arange(n), self.start, self.floor, self.episodes)


@dataclass(frozen=True)
class ExponentialDecay:
    """``start * rate**e``, never below ``floor``."""

    start: float
    floor: float
    rate: float

    def __post_init__(self):
        object.__setattr__(self, "start", _check_value("start", self.start))
        object.__setattr__(self, "floor", _check_value("floor", self.floor))
        rate = _check_value("rate", self.rate)
        if not 0.0 < rate < 1.0:
            raise ValueError(f"rate must be in (0, 1) for a decay, got {rate!r}")
        object.__setattr__(self, "rate", rate)
        if self.floor > self.start:
            raise ValueError(f"floor must be <= start, got floor {self.floor} > start {self.start}")

    @classmethod
    def reaching(cls, start: float, floor: float, episodes: int) -> ExponentialDecay:
        """The decay that reaches ``floor`` (floor > 0) exactly at episode ``episodes``."""
        episodes = check_positive_int("episodes", episodes)
        if not 0 < floor < start:
            raise ValueError(f"floor must be in (0, start) = (0, {start}), got {floor!r}")
        return cls(start, floor, (floor / start) ** (1.0 / episodes))

    def values(self, episodes: int) -> np.ndarray:
        n = check_positive_int("episodes", episodes)
        return exponential_decay(np.arange(n), self.start, self.floor, self.rate)


Schedule = Constant | LinearDecay | ExponentialDecay


def as_schedule(value) -> Schedule:
    """A number becomes a :class:`Constant`; a schedule passes through."""
    if isinstance(value, (Constant, LinearDecay, ExponentialDecay)):
        return value
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return Constant(value)
    raise TypeError(
        "a schedule must be a number, Constant, LinearDecay or ExponentialDecay, "
        f"got {_show(value)}"
    )
