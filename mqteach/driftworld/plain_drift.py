"""The drift world's training model with the plain calls of a NumPy training loop."""

from __future__ import annotations

import numpy as np

from .kinematic import KinematicDrift


class PlainDrift:
    """:class:`KinematicDrift` with the plain calls of a training loop written in NumPy.

    ``reset() -> x`` (a start, drawn as :meth:`KinematicDrift.reset` draws it),
    ``step(x, a) -> (reward (m,), x_next, terminal)``, ``features(x) -> (d,)`` the dense
    features of the position of ``x`` (``feature_map`` a sparse map of
    :mod:`mqteach.learn.features`, or any callable of (x, y) returning a (d,) array with
    ``n_features``); ``n_actions``, ``n_objectives``, ``n_features``. The random draws
    come from one key drawn from ``seed`` (an int or a Generator), so the same seed gives
    the same starts and currents. Counts ``collisions`` and ``episodes`` as it goes.
    """

    def __init__(self, env: KinematicDrift, feature_map, seed=0):
        from ..learn.splitmix import key_from

        if not isinstance(env, KinematicDrift):
            raise TypeError(f"env must be a KinematicDrift, got {type(env).__name__}")
        d = getattr(feature_map, "n_features", None)
        if not callable(feature_map) or not isinstance(d, int):
            raise TypeError("feature_map must be a callable of (x, y) with an int n_features")
        self.env, self.feature_map = env, feature_map
        self.n_actions, self.n_objectives, self.n_features = env.n_actions, env.n_objectives, d
        rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
        self._key = key_from(rng)
        self.collisions = 0
        self.episodes = 0

    def reset(self):
        from ..learn.splitmix import wrapping

        with wrapping():
            state, self._key = self.env.reset(self._key)
        self.episodes += 1
        return state

    def step(self, x, a):
        if (
            isinstance(a, bool)
            or not isinstance(a, int | np.integer)
            or not 0 <= a < self.n_actions
        ):
            raise ValueError(f"a must be an action in [0, {self.n_actions}), got {a!r}")
        state, reward, terminal, collided, _ = self.env.step(x, int(a), self._key)
        self.collisions += collided
        return reward, state, terminal

    def features(self, x):
        out = self.feature_map(x[0], x[1])
        if isinstance(out, tuple):
            index, value = out
            phi = np.zeros(self.n_features)
            phi[np.asarray(index, dtype=np.int64)] = value
            return phi
        return np.asarray(out, dtype=float)


__all__ = ["PlainDrift"]
