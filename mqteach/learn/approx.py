"""Vector Q-learning with linear function approximation: MQ-Learning over features.

Notebook 02's table Q(s, a) in R^m becomes a linear map of features phi(x) in R^d
(:mod:`mqteach.learn.features`), one weight vector per action and objective,

    Q_o(x, a) = W[a, o] . phi(x),        W of shape (A, m, d).

The semi-gradient vector TD update of one transition (x, a, r, x') is notebook 02's
update with the table's entry replaced by its gradient, d Q_o(x, a) / d W[a, o] = phi(x):

    a*    = argmax_a' SOF(Q(x', a'))                (greedy, ties broken at random)
    y     = r + gamma Q(x', a*)                     (y = r when x' is terminal)
    delta = y - Q(x, a)                             (one TD error per objective)
    W[a, o] <- W[a, o] + beta delta_o phi(x)        (all m objectives at once)

with the step size beta = alpha / (phi(x) . phi(x)) (:func:`step_size`): for binary
features such as tile coding, alpha divided by the number of active features, so that
the update moves Q(x, a) itself by exactly alpha delta, as the tabular update does.
"Semi": the target y also depends on W, but is treated as a constant (no gradient
through it). With one-hot features (:class:`mqteach.learn.features.OneHot`) all of this is the
tabular update to the last bit (tested against :func:`mqteach.train`).

:func:`update_linear` is that update, written once: :func:`train_linear` calls it for
every step and :func:`semi_gradient_update` (dense phi, for notebooks) calls it too. It
chooses a* with :func:`mqteach.learn.selection.greedy_action` on :func:`mqteach.model.sof.sof_of`, the
lines of the tabular loop, and the behaviour policy is a strategy of
:mod:`mqteach.learn.strategies` with its schedule (:mod:`mqteach.learn.schedules`).

Caveat, shown in notebook 07: off-policy bootstrapping with function approximation can
diverge (the deadly triad, Sutton and Barto 2018, section 11.3); :func:`train_linear`
stops with a ValueError naming the step size when the weights stop being finite.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.sof import normalise_weights, sof_of
from ..validation import check_memory, check_positive_int, check_probability, short_repr
from .config import DEFAULT_ALPHA, DEFAULT_GAMMA, DEFAULT_MAX_STEPS, DEFAULT_WEIGHTS
from .selection import greedy_action
from .splitmix import key_from, uniform, wrapping
from .strategies import make_strategy, select_action
from .td import target

# The linear learner's own defaults where the tabular ones do not fit: annealed epsilon
# (the features generalise, so a greedy-leaning late phase is cheap), and fewer episodes
# than the grid's 1000 (one update moves every state that shares a tile).
LINEAR_STRATEGY = "adaptive-epsilon"
LINEAR_EPISODES = 300


def q_values(W, index, value) -> np.ndarray:
    """(A, m) Q(x, .) = W phi(x) from the sparse features ``(index, value)`` of x."""
    return W[:, :, index] @ value


def step_size(alpha: float, value) -> float:
    """beta = alpha / (phi . phi): alpha over the number of active features when the
    features are 0 or 1. Then W phi moves by exactly alpha delta at x (phi . phi beta = alpha)."""
    return alpha / float(np.dot(value, value))


def update_linear(W, w, index, value, a, reward, index2, value2, terminal, alpha, gamma, key):
    """The semi-gradient vector TD update of ``W`` (A, m, d) in place (module docstring).

    ``(index, value)`` are phi(x), ``(index2, value2)`` phi(x'); ``w`` the normalised SOF
    weights; ``reward`` (m,); ``alpha`` before scaling (:func:`step_size` is applied here).
    Returns ``(a_star, delta, key)``; ``a_star`` is -1 when x' is terminal (no draw made).
    """
    q = W[a][:, index] @ value  # Q(x, a), (m,)
    a_star = -1
    if not terminal:
        q2 = q_values(W, index2, value2)  # (A, m) Q(x', .), read before W changes
        a_star, key = greedy_action(sof_of(q2.T, w), key)  # a* = argmax SOF(Q(x', .))
        q_star = q2[a_star]
    else:
        q_star = np.zeros_like(q)
    delta = target(reward, q_star, gamma, terminal) - q  # delta = y - Q(x, a)
    beta = step_size(alpha, value)
    row = W[a]
    row[:, index] += (beta * delta)[:, None] * value  # W[a, o] <- W[a, o] + beta delta_o phi
    return a_star, delta, key


def semi_gradient_update(
    W, phi, a, reward, phi_next, weights, alpha, gamma, terminal=False, rng=None
) -> tuple[np.ndarray, np.ndarray, int]:
    """One semi-gradient vector TD update on dense features, as a pure function.

    Args:
        W: (A, m, d) weights; phi, phi_next: (d,) features of x and x'.
        a: the action taken; reward: (m,) the vector reward.
        weights: (m,) SOF weights choosing a*; alpha in (0, 1], scaled by
            :func:`step_size`; gamma in [0, 1]; terminal: x' ends the episode.
        rng: a ``np.random.Generator`` breaking ties between equally good a*
            (required unless ``terminal``).

    Returns ``(new_W, delta, a_star)`` (a_star -1 when terminal); ``W`` is not modified.
    """
    W = _finite("W", W, 3)
    A, m, d = W.shape
    phi, phi_next, reward = (
        _finite("phi", phi, 1),
        _finite("phi_next", phi_next, 1),
        _finite("reward", reward, 1),
    )
    if phi.shape != (d,) or phi_next.shape != (d,) or reward.shape != (m,):
        raise ValueError(
            f"phi and phi_next must have shape ({d},) and reward ({m},) for W of shape "
            f"{W.shape}, got {phi.shape}, {phi_next.shape} and {reward.shape}"
        )
    if not np.any(phi):
        raise ValueError(
            "phi must have at least one non-zero feature (the step size divides by phi . phi)"
        )
    if isinstance(a, bool) or not isinstance(a, int | np.integer) or not 0 <= a < A:
        raise ValueError(f"a must be an action in [0, {A}), got {short_repr(a)}")
    alpha = _alpha(alpha)
    gamma = check_probability("gamma", gamma)
    w = normalise_weights(weights, m)
    if terminal:
        key = np.uint64(0)
    elif isinstance(rng, np.random.Generator):
        key = key_from(rng)
    else:
        raise TypeError(
            "rng must be a numpy Generator (np.random.default_rng(seed)) unless terminal: it "
            f"breaks ties between equally good a*, got {short_repr(rng)}"
        )
    new = W.copy()
    index = np.arange(d)
    with wrapping():
        a_star, delta, _ = update_linear(
            new, w, index, phi, int(a), reward, index, phi_next, bool(terminal), alpha, gamma, key
        )
    return new, delta, int(a_star)


# ------------------------------------------------------------------- learning
class MDPEnv:
    """A finite MOMDP (or GridWorld) as :func:`train_linear` steps it: the draws of the
    compiled tabular loop (:mod:`mqteach.learn.kernel`), one for the start when it is a
    distribution and one per move, so that one-hot features give :func:`mqteach.train`'s
    Q-values to the bit."""

    def __init__(self, model):
        from ..model.momdp import as_mdp

        mdp = as_mdp(model)
        self.mdp = mdp
        self.n_actions, self.n_objectives = mdp.n_actions, mdp.n_objectives
        out = mdp.outcomes
        self._next, self._cum = out.next_state, out.cumulative
        self._reward, self._collision = out.reward, out.collision
        self._terminal = mdp.terminal
        self.start = mdp.start if isinstance(mdp.start, int) else -1
        self.start_cdf = np.cumsum(mdp.start_distribution)
        self.start_cdf[-1] = 1.0

    def reset(self, key):
        from .kernel import start_state

        return start_state(self, key)

    def step(self, s, a, key):
        """``(s2, reward, terminal, collided, key)``."""
        from .kernel import sample_outcome

        u, key = uniform(key)
        k = sample_outcome(self._cum[s, a], u)
        s2 = int(self._next[s, a, k])
        return (
            s2,
            self._reward[s, a, k],
            bool(self._terminal[s2]),
            bool(self._collision[s, a, k]),
            key,
        )

    def observation(self, s):
        return (s,)


@dataclass(frozen=True, eq=False)
class LinearResult:
    """What :func:`train_linear` returns.

    Attributes:
        W: (A, m, d) the learned weights; ``features`` the feature map; ``weights`` (m,)
            the normalised SOF weights; ``strategy``, ``alpha``, ``gamma``, ``max_steps``
            as used.
        steps: (episodes,) decisions per episode; returns: (episodes, m) undiscounted
            sums of vector rewards; collisions: (episodes,); exploration: (episodes,)
            epsilon or tau.
    """

    W: np.ndarray
    features: object
    weights: np.ndarray
    strategy: str
    alpha: float
    gamma: float
    max_steps: int
    steps: np.ndarray
    returns: np.ndarray
    collisions: np.ndarray
    exploration: np.ndarray

    def q(self, *state) -> np.ndarray:
        """(A, m) Q(x, .) at a state (the arguments of the feature map: x, y; or s)."""
        index, value = self.features(*state)
        return q_values(self.W, index, value)

    def __repr__(self) -> str:
        n = min(100, len(self.steps))
        return (
            f"LinearResult(strategy={self.strategy!r}, episodes={len(self.steps)}, "
            f"W {self.W.shape}, last-{n} mean steps={self.steps[-n:].mean():.1f})"
        )


def train_linear(
    env,
    features,
    weights=DEFAULT_WEIGHTS,
    strategy=LINEAR_STRATEGY,
    episodes: int = LINEAR_EPISODES,
    alpha: float = DEFAULT_ALPHA,
    gamma: float = DEFAULT_GAMMA,
    seed=0,
    max_steps: int = DEFAULT_MAX_STEPS,
    initial_weights=None,
    replay=None,
    progress: bool = False,
) -> LinearResult:
    """Learn W by semi-gradient vector Q-learning (:func:`update_linear` each step).

    Args:
        env: an environment with ``reset(key) -> (state, key)``, ``step(state, a, key) ->
            (state2, reward (m,), terminal, collided, key)``, ``observation(state)`` (the
            arguments of ``features``), ``n_actions`` and ``n_objectives``; a GridWorld or
            an MOMDP is wrapped in :class:`MDPEnv`; the drift world's is
            :class:`mqteach.driftworld.kinematic.KinematicDrift`.
        features: a feature map (:mod:`mqteach.learn.features`) with ``n_features``.
        weights: the SOF weights; strategy: the behaviour policy (a name or a strategy of
            :mod:`mqteach.learn.strategies`, not the roulette wheel); episodes >= 1; alpha in
            (0, 1], before :func:`step_size`; gamma in [0, 1]; max_steps >= 1 decisions.
        seed: an int or a ``np.random.Generator``; one key is drawn from it, as in
            :func:`mqteach.train` (same seed, same weights).
        initial_weights: (A, m, d) the weights to start from (default zeros: Q = 0
            everywhere, as ``train``'s default ``q_init``).
        replay: a :class:`mqteach.learn.replay.Replay`: besides the update of every step,
            every ``replay.every`` episodes ``replay.sweeps`` sweeps of the same
            semi-gradient update over all transitions so far (:func:`replay_sweep`);
            None (default): the one-sample update alone.
        progress: a tqdm bar over episodes.
    """
    from ..model.gridworld import GridWorld
    from ..model.momdp import MOMDP

    if isinstance(env, GridWorld | MOMDP):
        env = MDPEnv(env)
    for name in ("reset", "step", "observation"):
        if not callable(getattr(env, name, None)):
            raise TypeError(
                "env must be a GridWorld, an MOMDP or an environment with reset, step and "
                f"observation (see train_linear), got {type(env).__name__}"
            )
    d = getattr(features, "n_features", None)
    if not callable(features) or not isinstance(d, int):
        raise TypeError(
            f"features must be a feature map of mqteach.learn.features (callable, with n_features), "
            f"got {short_repr(features)}"
        )
    strat = make_strategy(strategy)
    if strat.name == "roulette":
        raise ValueError(
            "strategy must not be 'roulette': linear Q-values are negative almost everywhere"
        )
    episodes = check_positive_int("episodes", episodes)
    max_steps = check_positive_int("max_steps", max_steps)
    alpha = _alpha(alpha)
    gamma = check_probability("gamma", gamma)
    A, m = env.n_actions, env.n_objectives
    per = 8 * (4 + m)  # steps, collisions, the exploration schedule (twice), returns
    check_memory("episodes", episodes, per * episodes, f"{per} bytes per episode")
    w = normalise_weights(weights, m)
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    key = key_from(rng)
    explore = np.asarray(strat.schedule_values(episodes), dtype=float)
    if initial_weights is None:
        W = np.zeros((A, m, d))
    else:
        W = _finite("initial_weights", initial_weights, 3).copy()
        if W.shape != (A, m, d):
            raise ValueError(
                f"initial_weights must have shape ({A}, {m}, {d}) (actions, objectives, "
                f"features), got {W.shape}"
            )
    if replay is not None:
        from .replay import Replay, ReplayBuffer, replay_sweep

        if not isinstance(replay, Replay):
            raise TypeError(
                f"replay must be a mqteach.learn.replay.Replay or None, got {short_repr(replay)}"
            )
        k = getattr(features, "n_active", None)
        if not isinstance(k, int):
            raise TypeError("replay needs a feature map with an int n_active (its active count)")
        buffer = ReplayBuffer(k, m)
    steps = np.zeros(episodes, dtype=np.int64)
    returns = np.zeros((episodes, m))
    collisions = np.zeros(episodes, dtype=np.int64)
    p = np.empty(A)
    from tqdm.auto import tqdm

    with (
        wrapping(),
        tqdm(
            total=episodes, disable=not progress, desc="linear MQ-Learning", unit="episode"
        ) as bar,
    ):
        for ep in range(episodes):
            x, key = env.reset(key)
            index, value = features(*env.observation(x))
            t = 0
            while t < max_steps:
                t += 1
                v = sof_of(q_values(W, index, value).T, w)
                a, key = select_action(v, strat.kind, explore[ep], p, key)
                x2, reward, terminal, collided, key = env.step(x, a, key)
                index2, value2 = features(*env.observation(x2))
                _, delta, key = update_linear(
                    W, w, index, value, a, reward, index2, value2, terminal, alpha, gamma, key
                )
                returns[ep] += reward
                collisions[ep] += collided
                if replay is not None:
                    buffer.add(index, value, a, reward, index2, value2, terminal)
                x, index, value = x2, index2, value2
                if terminal:
                    break
            steps[ep] = t
            if replay is not None and (ep + 1) % replay.every == 0:
                for _ in range(replay.sweeps):
                    delta = replay_sweep(W, w, buffer, replay.alpha, gamma)[-1]
            if not np.all(np.isfinite(delta)):
                raise ValueError(
                    f"the weights diverged in episode {ep} (TD error {short_repr(delta.tolist())})"
                    f" with alpha = {alpha:g}: semi-gradient TD with function approximation and "
                    "off-policy updates need not converge (the deadly triad); try a smaller "
                    "alpha, whole episodes or other features"
                )
            bar.update(1)
    return LinearResult(
        W, features, w, strat.name, alpha, gamma, max_steps, steps, returns, collisions, explore
    )


def _alpha(alpha) -> float:
    value = check_probability("alpha", alpha)
    if value == 0.0:
        raise ValueError("alpha must be in (0, 1] (0 would never learn), got 0.0")
    return value


def _finite(name: str, x, ndim: int) -> np.ndarray:
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be an array of numbers, got {short_repr(x)}") from None
    if arr.ndim != ndim:
        raise ValueError(f"{name} must have {ndim} dimension(s), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite (no NaN or inf)")
    return arr


__all__ = [
    "LinearResult",
    "MDPEnv",
    "q_values",
    "semi_gradient_update",
    "step_size",
    "train_linear",
    "update_linear",
]
