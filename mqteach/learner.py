"""MQ-Learning: train vector Q-values with one of the paper's selection strategies.

:func:`train` runs the paper's Algorithm 1: in every step choose an action with the
strategy's rule on SOF(Q(s, .)), observe the vector reward and next state, and apply
the vector TD update of :mod:`mqteach.td` to all m objectives. It accepts

* a :class:`~mqteach.gridworld.GridWorld`, a :class:`~mqteach.momdp.MOMDP` or a
  :class:`~mqteach.env.DriftGridEnv` (possibly wrapped): the fast path, a compiled
  loop (:mod:`mqteach._fastloop`) sampling ``mdp.outcomes``, the same arrays the
  environment samples from;
* any other Gymnasium environment with Discrete observations and actions and
  vector rewards (MO-Gymnasium's convention): a plain Python loop over ``env.step``
  built from the pure functions of :mod:`mqteach.selection` and :mod:`mqteach.td`.

Defaults: weights (0.5, 0.5); alpha = 0.5 (0.1 learns too slowly for 1000 episodes
on the default map: optimistic zero values take many visits to wear off); gamma =
:data:`mqteach.dp.DEFAULT_GAMMA` (0.95); Q initialised to 0 (optimistic: every real
return is negative, so untried actions look best); episodes cut after ``max_steps`` =
1000 steps (the step limit of :class:`~mqteach.env.DriftGridEnv`; a cut episode
bootstraps its last step, it does not end in a terminal state). Strategy defaults:
:mod:`mqteach.strategies`.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np

from . import dp
from ._checks import _show, check_positive_int, check_probability
from .dp import DEFAULT_GAMMA
from .gridworld import GridWorld
from .momdp import MOMDP
from .strategies import make_strategy
from .td import _check_alpha, td_update

DEFAULT_WEIGHTS = (0.5, 0.5)
DEFAULT_ALPHA = 0.5
DEFAULT_EPISODES = 1000
DEFAULT_MAX_STEPS = 1000  # = mqteach.env.DEFAULT_MAX_STEPS (kept here: no gymnasium import)


@dataclass(frozen=True, eq=False)
class TrainResult:
    """What :func:`train` returns.

    Attributes:
        Q: (S, A, m) the learned vector Q-values.
        steps: (episodes,) steps taken in each episode (``max_steps`` if cut).
        returns: (episodes, m) undiscounted sum of vector rewards per episode.
        collisions: (episodes,) collisions per episode.
        exploration: (episodes,) the epsilon or tau of each episode (NaN for rules
            without a parameter).
        strategy: the strategy's name; ``weights`` (m,) normalised; ``alpha``,
            ``gamma``, ``max_steps`` as used.
        mdp: the model trained on (fast path), or None (a generic Gymnasium env).
    """

    Q: np.ndarray
    steps: np.ndarray
    returns: np.ndarray
    collisions: np.ndarray
    exploration: np.ndarray
    strategy: str
    weights: np.ndarray
    alpha: float
    gamma: float
    max_steps: int
    mdp: MOMDP | None = None

    @property
    def episodes(self) -> int:
        return len(self.steps)

    @property
    def values(self) -> np.ndarray:
        """(S, A) the SOF of the learned Q-values."""
        return self.Q @ self.weights

    @property
    def policy(self) -> np.ndarray:
        """(S,) the greedy policy, lowest-numbered action among ties (deterministic)."""
        return self.values.argmax(axis=1)

    def greedy_actions(self) -> np.ndarray:
        """(S, A) bool: every action whose SOF is within ``dp.TIE_TOL`` of the state's best
        (the near-tie mask of :func:`mqteach.dp.greedy`, as ``Solution.optimal_actions``)."""
        return dp.greedy(self.values)[1]


def train(
    env_or_mdp,
    weights=DEFAULT_WEIGHTS,
    strategy="softmax",
    episodes: int = DEFAULT_EPISODES,
    alpha: float = DEFAULT_ALPHA,
    gamma: float = DEFAULT_GAMMA,
    seed=0,
    max_steps: int | None = None,
    q_init: float = 0.0,
) -> TrainResult:
    """Learn vector Q-values with MQ-Learning (the paper's Algorithm 1).

    Args:
        env_or_mdp: a GridWorld, MOMDP or DriftGridEnv (fast path), or a Gymnasium env
            with Discrete spaces and vector rewards (generic path).
        weights: (m,) SOF weights, >= 0, normalised to sum 1.
        strategy: ``"epsilon-greedy"``, ``"adaptive-epsilon"``, ``"softmax"``,
            ``"roulette"``, ``"greedy"`` or a strategy object of :mod:`mqteach.strategies`.
        episodes: how many episodes. alpha: learning rate in (0, 1]. gamma: discount.
        seed: an int >= 0 (default 0, as in :func:`mqteach.experiment.run_experiment`),
            or a ``np.random.Generator``. Any int gives a reproducible run: the same seed
            gives the same result, to the last bit, compiled or not. ``None`` asks for
            fresh OS entropy (a run that cannot be repeated).
        max_steps: the step limit per episode (default 1000, or the env's own limit).
        q_init: the initial value of every Q component (a finite number).

    Raises:
        ValueError: for a bad parameter (named in the message), and for the roulette rule as soon as a fitness SOF(Q(s, a)) is negative
            (the paper's point: fitness-proportionate selection needs fitness >= 0).
    """
    strat = make_strategy(strategy)
    episodes = check_positive_int("episodes", episodes)
    alpha = _check_alpha(alpha)
    gamma = check_probability("gamma", gamma)
    if isinstance(q_init, bool) or not isinstance(q_init, numbers.Real):
        raise TypeError(f"q_init must be a finite real number, got {_show(q_init)}")
    if not np.isfinite(q_init):
        raise ValueError(f"q_init must be finite (every Q component starts there), got {q_init!r}")
    rng = _as_rng(seed)
    mdp, env_limit = _model_of(env_or_mdp)
    if max_steps is None:
        max_steps = env_limit if env_limit is not None else DEFAULT_MAX_STEPS
    max_steps = check_positive_int("max_steps", max_steps)
    explore = np.ascontiguousarray(strat.schedule_values(episodes), dtype=float)
    if mdp is None:
        return _train_generic(
            env_or_mdp, weights, strat, explore, alpha, gamma, rng, max_steps, float(q_init)
        )
    from . import _fastloop
    from .sof import normalise_weights

    w = np.ascontiguousarray(normalise_weights(weights, mdp.n_objectives))
    out = mdp.outcomes
    S, A, m = mdp.n_states, mdp.n_actions, mdp.n_objectives
    Q = np.full((S, A, m), float(q_init))
    steps = np.zeros(episodes, dtype=np.int64)
    returns = np.zeros((episodes, m))
    collisions = np.zeros(episodes, dtype=np.int64)
    start_state = mdp.start if isinstance(mdp.start, int) else -1
    start_cdf = np.cumsum(mdp.start_distribution)
    start_cdf[-1] = 1.0
    # The one draw from rng: the key of the loop's SplitMix64 stream.
    key = np.array([rng.integers(0, 2**64, dtype=np.uint64)], dtype=np.uint64)
    status = _fastloop.run(
        out.next_state,
        out.cumulative,
        out.reward,
        out.collision,
        mdp.terminal,
        start_state,
        start_cdf,
        w,
        Q,
        strat.kind,
        explore,
        max_steps,
        alpha,
        gamma,
        key,
        steps,
        returns,
        collisions,
    )
    if status >= 0:
        from .selection import roulette_probs

        roulette_probs(Q[status], w)  # raises the explanatory ValueError
        raise AssertionError("the loop stopped on negative fitness that is not negative")
    for arr in (Q, steps, returns, collisions, explore):
        arr.setflags(write=False)
    return TrainResult(
        Q, steps, returns, collisions, explore, strat.name, w, alpha, gamma, max_steps, mdp
    )


def _as_rng(seed) -> np.random.Generator:
    if isinstance(seed, np.random.Generator):
        return seed
    if seed is None or (isinstance(seed, numbers.Integral) and not isinstance(seed, bool)):
        if seed is not None and seed < 0:
            raise ValueError(f"seed must be an integer >= 0, a Generator or None, got {seed!r}")
        return np.random.default_rng(seed)
    raise TypeError(f"seed must be an integer >= 0, a numpy Generator or None, got {_show(seed)}")


def _model_of(obj) -> tuple[MOMDP | None, int | None]:
    """The MOMDP behind obj (and the env's step limit), or (None, limit) for generic envs."""
    if isinstance(obj, GridWorld):
        return obj.to_mdp(), None
    if isinstance(obj, MOMDP):
        return obj, None
    base = getattr(obj, "unwrapped", None)
    if base is None or not hasattr(obj, "step") or not hasattr(obj, "reset"):
        raise TypeError(
            "env_or_mdp must be a GridWorld, an MOMDP or a Gymnasium environment, "
            f"got {type(obj).__name__}"
        )
    from .env import DriftGridEnv

    if isinstance(base, DriftGridEnv):
        return base.mdp, base.max_episode_steps
    return None, getattr(getattr(obj, "spec", None), "max_episode_steps", None)


def _train_generic(env, weights, strat, explore, alpha, gamma, rng, max_steps, q_init):
    """The slow path: Algorithm 1 over env.step, from the pure functions."""
    from gymnasium import spaces

    from .sof import normalise_weights

    obs_space, act_space = env.observation_space, env.action_space
    if not isinstance(obs_space, spaces.Discrete) or not isinstance(act_space, spaces.Discrete):
        raise TypeError(
            "env must have Discrete observation and action spaces for tabular learning, got "
            f"{type(obs_space).__name__} and {type(act_space).__name__}"
        )
    m = _reward_dim(env)
    w = normalise_weights(weights, m)
    S, A = int(obs_space.n), int(act_space.n)
    s0, a0 = int(obs_space.start), int(act_space.start)
    episodes = len(explore)
    Q = np.full((S, A, m), q_init)
    steps = np.zeros(episodes, dtype=np.int64)
    returns = np.zeros((episodes, m))
    collisions = np.zeros(episodes, dtype=np.int64)
    for ep in range(episodes):
        # The env is seeded once from rng; its own generator then runs on.
        obs, _ = env.reset(seed=int(rng.integers(2**31)) if ep == 0 else None)
        s = int(obs) - s0
        t = 0
        while t < max_steps:
            t += 1
            a = strat.select(Q[s], w, ep, rng)
            obs, r, terminated, truncated, info = env.step(a + a0)
            r = np.asarray(r, dtype=float).reshape(-1)
            if r.shape != (m,):
                raise ValueError(f"env reward must be a vector of length {m}, got {r.shape}")
            s2 = int(obs) - s0
            Q[s, a], _, _ = td_update(Q[s, a], r, Q[s2], w, alpha, gamma, bool(terminated), rng)
            returns[ep] += r
            collisions[ep] += bool(info.get("collision", False))
            s = s2
            if terminated or truncated:
                break
        steps[ep] = t
    for arr in (Q, steps, returns, collisions, explore):
        arr.setflags(write=False)
    return TrainResult(
        Q, steps, returns, collisions, explore, strat.name, w, alpha, gamma, max_steps
    )


def _reward_dim(env) -> int:
    base = env.unwrapped
    dim = getattr(base, "reward_dim", None) or getattr(env, "reward_dim", None)
    if dim is None:
        space = getattr(base, "reward_space", None)
        if space is not None and getattr(space, "shape", None):
            dim = space.shape[0]
    if dim is None:
        raise ValueError(
            "env must declare its vector reward (reward_dim or reward_space, as MO-Gymnasium "
            "environments do); a scalar-reward env has no objectives to weigh"
        )
    return int(dim)
