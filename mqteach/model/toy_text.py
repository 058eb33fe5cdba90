"""The MOMDP (m = 1) of a Gymnasium toy-text environment that exposes ``env.P``.

Toy-text models list ``P[s][a] = [(prob, next_state, reward, done), ...]``.
A next state is marked terminal when every transition into it ends the episode
(FrozenLake's holes and goal). Where a ``done`` transition enters a state that is
also entered without ending (Taxi's drop-off), it is routed to one extra absorbing
state, the last index, so dynamic programming gives ``done`` its exact meaning.

The model is ``P`` and nothing else, so an env whose ``step`` does more than sample
``P`` is refused rather than turned into a silently wrong model:

* Taxi's ``fickle_passenger=True`` changes the destination inside ``step`` (not in
  ``P``); the other variants of Gymnasium 1.x toy text live in ``P`` and are
  accepted: FrozenLake's ``is_slippery``, ``success_rate`` and ``reward_schedule``,
  CliffWalking's ``is_slippery`` (``CliffWalkingSlippery-v1``), Taxi's ``is_rainy``;
* wrappers that change what ``step`` returns (rewards, observations, actions) are
  refused, naming them; wrappers that do not (the ``TimeLimit``, order and checker
  wrappers of ``gym.make``, episode statistics, rendering) are looked through. The
  model has no step limit: a ``TimeLimit`` is the learner's business, not the MDP's.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from .momdp import MOMDP
from .outcomes import Outcomes

# Wrappers that leave transitions, rewards and spaces as they are.
TRANSPARENT_WRAPPERS = frozenset(
    {
        "TimeLimit",
        "OrderEnforcing",
        "PassiveEnvChecker",
        "RecordEpisodeStatistics",
        "RenderCollection",
        "HumanRendering",
        "RecordVideo",
    }
)
# Attributes that switch on behaviour of step() that P does not describe.
STEP_ONLY_FEATURES = {
    "fickle_passenger": "Taxi's fickle passenger changes destination inside step(), not in P",
}
PROB_TOL = 1e-9


def from_toy_text(env) -> MOMDP:
    """The MOMDP of FrozenLake, CliffWalking, Taxi or any env with ``P`` and Discrete spaces.

    Raises TypeError for an env without ``P`` or with non-Discrete spaces, and
    ValueError for an env whose ``step`` does not follow ``P`` (module docstring) or
    whose ``P`` is not a model (a probability outside [0, 1] or not summing to 1, a
    next state out of range, a non-finite reward), naming the entry.
    """
    base = _check_env(env)
    table = base.P
    S, A = int(base.observation_space.n), int(base.action_space.n)
    rows = _check_table(table, S, A)
    entered_done = np.zeros(S, dtype=bool)
    entered_live = np.zeros(S, dtype=bool)
    for row in rows.values():
        for p, t, _r, done in row:
            if p > 0:
                (entered_done if done else entered_live)[t] = True
    terminal = entered_done & ~entered_live
    mixed = entered_done & entered_live
    n = S + 1 if mixed.any() else S
    sink = S
    K = max(len(row) for row in rows.values())
    ns = np.zeros((n, A, K), dtype=np.int64)
    prob = np.zeros((n, A, K))
    reward = np.zeros((n, A, K, 1))
    ns[:] = np.arange(n)[:, None, None]
    prob[..., 0] = 1.0
    for (s, a), row in rows.items():
        if terminal[s]:
            continue  # absorbing, zero reward
        prob[s, a, 0] = 0.0
        for k, (p, t, r, done) in enumerate(row):
            ns[s, a, k] = sink if done and mixed[t] else t
            prob[s, a, k] = p
            reward[s, a, k, 0] = r
    out = Outcomes(ns, prob, reward, np.zeros((n, A, K), dtype=bool))
    term = np.zeros(n, dtype=bool)
    term[:S] = terminal
    if mixed.any():
        term[sink] = True
    start = np.zeros(n)
    dist = getattr(base, "initial_state_distrib", None)
    if dist is None:
        raise ValueError(
            f"env {type(base).__name__} has no initial_state_distrib to take the start from"
        )
    dist = np.asarray(dist, dtype=float)
    if dist.shape != (S,) or np.any(dist < 0) or not math.isclose(dist.sum(), 1.0, abs_tol=1e-6):
        raise ValueError(
            f"env.initial_state_distrib must be {S} probabilities summing to 1, got shape "
            f"{dist.shape} summing to {dist.sum():.6g}"
        )
    start[:S] = dist
    nonzero = np.flatnonzero(start)
    start_arg = int(nonzero[0]) if len(nonzero) == 1 else start
    return MOMDP.from_outcomes(out, term, start_arg, ("reward",), name=type(base).__name__)


def _check_env(env):
    """The unwrapped env, after refusing what P cannot describe (module docstring)."""
    from gymnasium import spaces

    base = getattr(env, "unwrapped", env)
    if not isinstance(getattr(base, "P", None), dict):
        raise TypeError(
            f"env must expose its model as env.P (Gymnasium toy-text), got {type(base).__name__}"
        )
    changing, layer = [], env
    while layer is not base and hasattr(layer, "env"):
        if type(layer).__name__ not in TRANSPARENT_WRAPPERS:
            changing.append(type(layer).__name__)
        layer = layer.env
    if changing:
        raise ValueError(
            f"env is wrapped in {', '.join(changing)}: a wrapper that changes what step() "
            "returns is not in env.unwrapped.P, which from_toy_text reads. Pass the env "
            f"without it (allowed wrappers: {', '.join(sorted(TRANSPARENT_WRAPPERS))})"
        )
    for attr, why in STEP_ONLY_FEATURES.items():
        if getattr(base, attr, False):
            raise ValueError(
                f"env has {attr}={getattr(base, attr)!r}: {why}, so its model would be wrong; "
                f"make it with {attr}=False"
            )
    for name in ("observation_space", "action_space"):
        space = getattr(base, name, None)
        if not isinstance(space, spaces.Discrete) or int(space.start) != 0:
            raise TypeError(
                f"env.{name} must be a Discrete space starting at 0 (states and actions are "
                f"indices), got {space!r}"
            )
    return base


def _check_table(table, S: int, A: int) -> dict[tuple[int, int], list[tuple]]:
    """``{(s, a): [(p, t, r, done), ...]}`` with plain types, every entry checked."""
    rows = {}
    for s in range(S):
        for a in range(A):
            try:
                entries = table[s][a]
            except (KeyError, IndexError, TypeError):
                raise ValueError(
                    f"env.P must hold outcomes for every state in [0, {S}) and action in "
                    f"[0, {A}); env.P[{s}][{a}] is missing"
                ) from None
            if not entries:
                raise ValueError(f"env.P[{s}][{a}] must be a non-empty list of outcomes")
            row = []
            for k, entry in enumerate(entries):
                where = f"env.P[{s}][{a}][{k}]"
                try:
                    p, t, r, done = entry
                except (TypeError, ValueError):
                    raise ValueError(
                        f"{where} must be (prob, next_state, reward, done), got {entry!r}"
                    ) from None
                if not (isinstance(t, numbers.Integral) and 0 <= t < S):
                    raise ValueError(f"{where}: next_state must be a state in [0, {S}), got {t!r}")
                if not (isinstance(p, numbers.Real) and 0.0 <= p <= 1.0):
                    raise ValueError(f"{where}: prob must be in [0, 1], got {p!r}")
                if not (isinstance(r, numbers.Real) and math.isfinite(r)):
                    raise ValueError(f"{where}: reward must be a finite number, got {r!r}")
                row.append((float(p), int(t), float(r), bool(done)))
            total = sum(p for p, *_ in row)
            if abs(total - 1.0) > PROB_TOL * len(row) + 1e-12:
                raise ValueError(f"env.P[{s}][{a}]: the probabilities sum to {total!r}, not 1")
            rows[s, a] = row
    return rows


__all__ = ["STEP_ONLY_FEATURES", "TRANSPARENT_WRAPPERS", "from_toy_text"]
