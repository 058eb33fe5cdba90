"""Exact dynamic programming on a known MOMDP: the answers learners are graded against.

For weights w (normalised, w >= 0) the synthetic objective scalarises rewards,
r_w = w . r, and the Bellman optimality equation (Sutton and Barto, eq. 4.2) reads

    V*(s) = max_a  sum_s' P(s'|s, a) [ r_w(s, a) + gamma V*(s') ],   V*(terminal) = 0.

:func:`value_iteration` sweeps that equation to near convergence, then polishes the
greedy policy with exact policy evaluation and improvement (policy iteration), so
the values it returns are those of one policy, computed by a linear solve:

    V^pi = (I - gamma P_pi)^-1 R_pi      (vector-valued: one column per objective).

gamma = 1 is allowed only where it is well defined: every policy must end (for
value iteration), or the policy evaluated must end (for policy evaluation).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._checks import _show, check_gamma, check_positive_int, check_weights
from .momdp import MOMDP
from .sof import sof

DEFAULT_GAMMA = 0.95
TIE_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class Solution:
    """What :func:`value_iteration` returns.

    Attributes:
        weights: (m,) the normalised weights used.
        gamma: the discount.
        V: (S,) optimal scalarised values, ``V = V_vector @ weights``.
        V_vector: (S, m) vector value of the optimal policy.
        Q: (S, A, m) vector Q-values of the optimal policy.
        policy: (S,) the greedy optimal action, the lowest-numbered one among ties.
        optimal_actions: (S, A) bool, every action whose scalarised Q is within
            ``TIE_TOL`` (relative) of the best: the set a learned action is judged by.
        sweeps: value-iteration sweeps; ``improvements`` policy-iteration steps after.
    """

    weights: np.ndarray
    gamma: float
    V: np.ndarray
    V_vector: np.ndarray
    Q: np.ndarray
    policy: np.ndarray
    optimal_actions: np.ndarray
    sweeps: int
    improvements: int

    def start_value(self, mdp: MOMDP) -> np.ndarray:
        """(m,) the expected vector return from ``mdp``'s start."""
        return mdp.start_distribution @ self.V_vector


def greedy(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Greedy actions of scalar q (S, A): lowest index among near-ties, and the tie mask."""
    best = q.max(axis=1, keepdims=True)
    ties = q >= best - TIE_TOL * np.maximum(1.0, np.abs(best))
    return ties.argmax(axis=1), ties


def q_from_values(mdp: MOMDP, V: np.ndarray, gamma: float) -> np.ndarray:
    """One vector Bellman backup: ``Q[s, a] = R[s, a] + gamma sum_s' P[s, a, s'] V[s']``.

    ``V`` is (S, m); returns (S, A, m), zero on terminal states.
    """
    out = mdp.outcomes
    Q = mdp.R + gamma * (out.prob[..., None] * V[out.next_state]).sum(axis=2)
    Q[mdp.terminal] = 0.0
    return Q


def value_iteration(
    mdp: MOMDP,
    weights,
    gamma: float = DEFAULT_GAMMA,
    tol: float = 1e-12,
    max_sweeps: int = 100_000,
) -> Solution:
    """The optimal policy for the scalarised objective ``weights . r``, with exact values."""
    _check_mdp(mdp)
    w = check_weights(weights, mdp.n_objectives)
    gamma = check_gamma(gamma)
    max_sweeps = check_positive_int("max_sweeps", max_sweeps)
    if gamma == 1.0:
        trapped = improper_states(mdp)
        if trapped.any():
            raise ValueError(
                "gamma = 1 needs every policy to end, but from state "
                f"{int(np.flatnonzero(trapped)[0])} (and {int(trapped.sum()) - 1} others) some "
                "policy can avoid every terminal state forever; use gamma < 1"
            )
    out = mdp.outcomes
    rw = sof(mdp.R, w)  # the synthetic objective of each expected reward
    rw[mdp.terminal] = 0.0
    gp, nxt = gamma * out.prob, out.next_state
    V = np.zeros(mdp.n_states)
    sweeps = 0
    while sweeps < max_sweeps:
        sweeps += 1
        # Q(s, a) = r_w(s, a) + gamma sum_s' P(s'|s, a) V(s');  V(s) <- max_a Q(s, a)
        q = rw + np.einsum("sak,sak->sa", gp, V[nxt])
        V_new = q.max(axis=1)
        V_new[mdp.terminal] = 0.0
        delta = np.abs(V_new - V).max()
        V = V_new
        if delta <= tol * max(1.0, np.abs(V).max()):
            break
    policy, _ = greedy(rw + np.einsum("sak,sak->sa", gp, V[nxt]))
    improvements = 0
    while True:
        V_vec = policy_evaluation(mdp, policy, gamma)
        Q = q_from_values(mdp, V_vec, gamma)
        q = sof(Q, w)
        best, ties = greedy(q)
        # Keep the current action wherever it is still optimal (no cycling on ties).
        stuck = ties[np.arange(mdp.n_states), policy]
        if stuck.all():
            break
        policy = np.where(stuck, policy, best)
        improvements += 1
    policy = best  # the lowest-numbered optimal action: the documented tie-break
    return Solution(w, gamma, sof(V_vec, w), V_vec, Q, policy, ties, sweeps, improvements)


def policy_evaluation(mdp: MOMDP, policy, gamma: float = DEFAULT_GAMMA) -> np.ndarray:
    """The exact (S, m) vector value of a policy: an (S,) action array or an (S, A)
    matrix of action probabilities. Terminal states have value 0."""
    _check_mdp(mdp)
    gamma = check_gamma(gamma)
    pi = policy_matrix(policy, mdp.n_states, mdp.n_actions)
    if np.ndim(policy) == 1:  # deterministic: pick rows instead of mixing them
        rows = np.arange(mdp.n_states), np.asarray(policy)
        P_pi, R_pi = mdp.P[rows], mdp.R[rows]
    else:
        P_pi = np.einsum("sa,sat->st", pi, mdp.P)
        R_pi = np.einsum("sa,sam->sm", pi, mdp.R)
    live = ~mdp.terminal
    if gamma == 1.0:
        stuck = ~_reaches_terminal(P_pi, mdp.terminal) & live
        if stuck.any():
            raise ValueError(
                "gamma = 1 needs the policy to end from every state, but from state "
                f"{int(np.flatnonzero(stuck)[0])} it never reaches a terminal state; use gamma < 1"
            )
    A = np.eye(live.sum()) - gamma * P_pi[np.ix_(live, live)]
    V = np.zeros((mdp.n_states, mdp.n_objectives))
    V[live] = np.linalg.solve(A, R_pi[live])
    return V


def policy_matrix(policy, n_states: int, n_actions: int) -> np.ndarray:
    """A policy as an (S, A) matrix of action probabilities, validated."""
    arr = np.asarray(policy)
    if arr.shape == (n_states,):
        if not np.issubdtype(arr.dtype, np.integer) or arr.min() < 0 or arr.max() >= n_actions:
            raise ValueError(
                f"policy as an action array must hold integers in [0, {n_actions}), got {_show(policy)}"
            )
        pi = np.zeros((n_states, n_actions))
        pi[np.arange(n_states), arr] = 1.0
        return pi
    if arr.shape == (n_states, n_actions):
        pi = arr.astype(float)
        if not np.all(np.isfinite(pi)) or np.any(pi < 0) or not np.allclose(pi.sum(1), 1.0):
            raise ValueError(
                "policy as an (S, A) matrix must hold probabilities summing to 1 per row"
            )
        return pi
    raise ValueError(
        f"policy must have shape ({n_states},) or ({n_states}, {n_actions}), got {arr.shape}"
    )


def improper_states(mdp: MOMDP) -> np.ndarray:
    """(S,) bool: states from which some policy never reaches a terminal state.

    The largest set X of live states such that every state in X has an action
    whose successors all lie in X (a policy can stay inside X forever).
    """
    support = mdp.P > 0
    X = ~mdp.terminal
    while True:
        # An action keeps the robot in X if it has no successor outside X.
        stays = ~(support & ~X[None, None, :]).any(axis=2)
        X_new = X & stays.any(axis=1)
        if (X_new == X).all():
            return X
        X = X_new


def _reaches_terminal(P_pi: np.ndarray, terminal: np.ndarray) -> np.ndarray:
    reach = terminal.copy()
    support = P_pi > 0
    while True:
        new = reach | (support & reach[None, :]).any(axis=1)
        if (new == reach).all():
            return reach
        reach = new


def _check_mdp(mdp) -> None:
    if not isinstance(mdp, MOMDP):
        raise TypeError(
            f"mdp must be an MOMDP (use grid.to_mdp() for a GridWorld), got {type(mdp).__name__}"
        )
