"""Schedules over episodes for the exploration parameter (epsilon or tau).

Episode numbers start at 0. Each schedule is a pure function of the episode,

    constant:     x_e = x0
    linear:       x_e = max(floor, x0 - (x0 - floor) e / (n - 1))   reaching floor at e = n - 1
    exponential:  x_e = max(floor, x0 * rate^e)                     0 < rate < 1

and a small frozen class holding the parameters (what a strategy carries).
``values(episodes)`` gives the whole (episodes,) array the learner uses.

One convention for "a decay over n episodes": ``LinearDecay(start, floor, episodes=n)``
and ``ExponentialDecay.reaching(start, floor, n)`` both start at ``start`` in episode 0
and sit exactly at ``floor`` from episode n - 1 on, the last episode of an n-episode run.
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
    """``max(floor, start - (start - floor) e / (episodes - 1))`` for episode(s) e.

    Exactly ``floor`` from ``e = episodes - 1`` on (``episodes >= 2``).
    """
    episodes = check_positive_int("episodes", episodes, minimum=2)
    e = np.asarray(episode, dtype=float)
    frac = e / (episodes - 1)
    # start - (start - floor) * 1 may round off floor: pin the end of the line to it.
    return np.where(frac >= 1.0, floor, np.maximum(floor, start - (start - floor) * frac))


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
    """From ``start`` (episode 0) down to ``floor`` in a straight line, reaching it at
    episode ``episodes - 1`` (so within an ``episodes``-episode run), then ``floor``."""

    start: float
    floor: float
    episodes: int

    def __post_init__(self):
        object.__setattr__(self, "start", _check_value("start", self.start))
        object.__setattr__(self, "floor", _check_value("floor", self.floor))
        object.__setattr__(
            self, "episodes", check_positive_int("episodes", self.episodes, minimum=2)
        )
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
        """The decay from ``start`` that first sits at ``floor`` (> 0) at episode
        ``episodes - 1``: within an ``episodes``-episode run, as :class:`LinearDecay`.

        ``rate = (floor / start) ** (1 / (episodes - 1))``, rounded down by an ulp or two
        if needed so that ``start * rate ** (episodes - 1)`` is not above ``floor``.
        """
        episodes = check_positive_int("episodes", episodes, minimum=2)
        start, floor = _check_value("start", start), _check_value("floor", floor)
        if not 0 < floor < start:
            raise ValueError(f"floor must be in (0, start) = (0, {start}), got {floor!r}")
        rate = (floor / start) ** (1.0 / (episodes - 1))
        while start * rate ** (episodes - 1) > floor:
            rate = float(np.nextafter(rate, 0.0))
        return cls(start, floor, rate)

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
