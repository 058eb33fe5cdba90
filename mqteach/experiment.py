"""The paper's experiment and the measured claims table.

Protocol (Wei and Ni 2019, "Empirical study"): three strategies (standard,
adaptive and softmax MQ-Learning), 10 runs each, 1000 episodes per run, the same
learning parameters for all. Run i of every strategy uses the same seed (spawned
from ``seed`` by ``np.random.SeedSequence``), so differences between strategies
are not differences of luck in the draw of seeds.

The claims are measured against exact dynamic programming on the same model:

* collision-free final path: the most likely path of the final greedy policy
  (:func:`mqteach.paths.most_likely_path`) reaches the goal and none of its moves
  collides;
* settling on the optimal episode length: mean steps over the last 200 episodes
  against the expected steps of the DP-optimal policy from the start (exact:
  :func:`expected_steps`); "settles" means within ``SETTLE_TOL`` (5 %);
* right in every cell: the share of reachable non-goal cells where every greedy
  action of the learned Q (ties included) is in ``value_iteration(...).optimal_actions``
  (:func:`policy_agreement`); and where it is right, by distance from the optimal path
  (:func:`agreement_by_distance`).
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ._checks import _show, check_positive_int
from .dp import DEFAULT_GAMMA, Solution, _reaches_terminal, policy_matrix, value_iteration
from .gridworld import GridWorld
from .learner import DEFAULT_ALPHA, DEFAULT_EPISODES, DEFAULT_WEIGHTS, TrainResult, train
from .momdp import MOMDP
from .paths import most_likely_path
from .strategies import PAPER_STRATEGIES, make_strategy

DEFAULT_RUNS = 10
LAST = 200  # the paper's Figure 3(b) zooms on the last 200 episodes
SETTLE_TOL = 0.05  # "settles on the optimal length": last-200 mean within 5 %
NEARLY_EVERY_CELL = 0.95  # "right in (nearly) every cell": at least 95 % of them
NEAR_FAR_BINS = ((0, 1), (4, np.inf))  # "near the path": within 1 cell; "far": 4 or more


def run_seeds(seed: int, runs: int) -> tuple[int, ...]:
    """The per-run seeds of an experiment: run i gets the i-th child of
    ``np.random.SeedSequence(seed)``, as one 64-bit int (a seed for :func:`train`).

    Independent streams for every run, and the same ones for every strategy and every
    caller that starts from the same root ``seed`` (the experiment, the widgets' lab).
    """
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral):
        raise TypeError(f"seed must be an integer >= 0 (the root seed), got {_show(seed)}")
    if seed < 0:
        raise ValueError(f"seed must be an integer >= 0 (the root seed), got {seed!r}")
    runs = check_positive_int("runs", runs)
    children = np.random.SeedSequence(int(seed)).spawn(runs)
    return tuple(int(ss.generate_state(1, np.uint64)[0]) for ss in children)


def expected_steps(mdp: MOMDP, policy, start: int | None = None) -> float:
    """The exact expected number of steps from ``start`` to a terminal state under a
    policy ((S,) actions or (S, A) probabilities): inf if it may never arrive.

    Solves (I - P_pi) x = 1 on the states the policy reaches from the start, the
    policy evaluation of a reward of 1 per step with gamma = 1.
    """
    pi = policy_matrix(policy, mdp.n_states, mdp.n_actions)
    P = np.einsum("sa,sat->st", pi, mdp.P)
    P[mdp.terminal] = 0.0
    starts = mdp.start_distribution if start is None else np.eye(mdp.n_states)[int(start)]
    # States reachable under the policy from the start (support of the start); each of
    # them must be able to reach a terminal state, or the mean is infinite.
    seen = _closure(P > 0, starts > 0)
    if not _reaches_terminal(P, mdp.terminal)[seen].all():
        return float("inf")
    live = seen & ~mdp.terminal
    x = np.zeros(mdp.n_states)
    x[live] = np.linalg.solve(np.eye(live.sum()) - P[np.ix_(live, live)], np.ones(live.sum()))
    return float(starts @ x)


def path_collisions(mdp: MOMDP, policy, path) -> int:
    """Collisions along a path of states: each step uses the outcome of (s, policy[s])
    that leads to the next state (the most likely such outcome if several do)."""
    out = mdp.outcomes
    policy = np.asarray(policy)
    n = 0
    for s, t in zip(path[:-1], path[1:], strict=True):
        a = policy[s]
        match = (out.next_state[s, a] == t) & (out.prob[s, a] > 0)
        if match.any():
            k = int(np.argmax(np.where(match, out.prob[s, a], -1.0)))
            n += bool(out.collision[s, a, k])
    return n


def policy_agreement(greedy_actions, optimal_actions, cells) -> float:
    """Share of ``cells`` (S,) bool where every greedy action is an optimal one.

    ``greedy_actions`` (S, A) bool (e.g. ``TrainResult.greedy_actions()``, ties
    included) or an (S,) integer policy; ``optimal_actions`` (S, A) bool (e.g.
    ``Solution.optimal_actions``).
    """
    optimal_actions = np.asarray(optimal_actions, dtype=bool)
    ok = _agrees(_action_mask(greedy_actions, optimal_actions.shape), optimal_actions)
    cells = np.asarray(cells, dtype=bool)
    if cells.shape != ok.shape:
        raise ValueError(f"cells must be an (S,) = {ok.shape} bool mask, got shape {cells.shape}")
    return float(ok[cells].mean())


def distance_to_path(grid: GridWorld, path, metric: str = "chebyshev") -> np.ndarray:
    """(S,) the distance in cells from every state's cell to the nearest cell of ``path``.

    ``path``: (n,) states (as :func:`mqteach.paths.most_likely_path` returns) or (n, 2)
    (row, col) cells. ``metric``: ``"chebyshev"`` (king's moves, the 8-move grid's
    distance ignoring obstacles: max(|drow|, |dcol|)) or ``"euclidean"``.
    """
    if not isinstance(grid, GridWorld):
        raise TypeError(
            "grid must be a GridWorld (distances need cell coordinates; an MOMDP has none), "
            f"got {type(grid).__name__}"
        )
    path = np.asarray(path)
    if path.ndim == 1 and np.issubdtype(path.dtype, np.integer):
        if path.size and (path.min() < 0 or path.max() >= grid.n_states):
            raise ValueError(f"path states must be in [0, {grid.n_states}), got {_show(path)}")
        on_path = grid.cells[path]
    elif path.ndim == 2 and path.shape[1] == 2:
        on_path = path.astype(float)
    else:
        raise ValueError(f"path must be (n,) states or (n, 2) cells, got shape {path.shape}")
    if len(on_path) == 0:
        raise ValueError("path must hold at least one cell, got an empty path")
    diff = np.abs(grid.cells[:, None, :] - on_path[None, :, :])  # (S, n, 2)
    if metric == "chebyshev":
        d = diff.max(axis=2)
    elif metric == "euclidean":
        d = np.hypot(diff[..., 0], diff[..., 1])
    else:
        raise ValueError(f"metric must be 'chebyshev' or 'euclidean', got {_show(metric)}")
    return d.min(axis=1).astype(float)


def agreement_by_distance(
    grid: GridWorld,
    greedy_actions,
    optimal_actions,
    path,
    bins=NEAR_FAR_BINS,
    cells=None,
    metric: str = "chebyshev",
) -> np.ndarray:
    """The share of cells where the policy is right, by distance from a path.

    For each bin ``(lo, hi)`` (distances in cells, both ends included), the share of
    the ``cells`` at distance ``lo <= d <= hi`` from ``path`` (:func:`distance_to_path`)
    where every greedy action is an optimal one (:func:`policy_agreement`).

    Args:
        grid: the GridWorld (its cell coordinates give the distances).
        greedy_actions: (S, A) bool action masks, or (S,) integer actions; any leading
            axes (e.g. runs: (runs, S, A)) are kept in the result.
        optimal_actions: (S, A) bool, e.g. ``value_iteration(...).optimal_actions``.
        path: (n,) states or (n, 2) cells, e.g. the most likely path of the optimal policy.
        bins: a sequence of (lo, hi) distance intervals; the default
            :data:`NEAR_FAR_BINS` is "within 1 cell" and "4 cells or more".
        cells: (S,) bool, the cells counted (default: reachable from the start and not
            terminal, as ``ExperimentResult.cells``).
        metric: ``"chebyshev"`` (default) or ``"euclidean"``.

    Returns:
        (..., len(bins)) shares in [0, 1]; NaN for a bin that holds no counted cell.
    """
    dist = distance_to_path(grid, path, metric)
    optimal_actions = np.asarray(optimal_actions, dtype=bool)
    if optimal_actions.shape != (grid.n_states, grid.n_actions):
        raise ValueError(
            f"optimal_actions must be an (S, A) = {(grid.n_states, grid.n_actions)} bool mask, "
            f"got shape {optimal_actions.shape}"
        )
    ok = _agrees(_action_mask(greedy_actions, optimal_actions.shape), optimal_actions)
    if cells is None:
        cells = grid.reachable.copy()
        cells[grid.state_of[grid.goal]] = False  # the terminal state
    cells = np.asarray(cells, dtype=bool)
    if cells.shape != (grid.n_states,):
        raise ValueError(f"cells must be an (S,) = ({grid.n_states},) bool mask, got {cells.shape}")
    try:
        edges = [(float(lo), float(hi)) for lo, hi in bins]
    except (TypeError, ValueError):
        raise ValueError(
            f"bins must be a sequence of (lo, hi) distances, got {_show(bins)}"
        ) from None
    if not edges or any(not lo <= hi for lo, hi in edges):
        raise ValueError(
            f"bins must be a non-empty sequence of (lo, hi) with lo <= hi, got {edges}"
        )
    out = np.full(ok.shape[:-1] + (len(edges),), np.nan)
    for i, (lo, hi) in enumerate(edges):
        zone = cells & (dist >= lo) & (dist <= hi)
        if zone.any():
            out[..., i] = ok[..., zone].mean(axis=-1)
    return out


def _action_mask(actions, shape) -> np.ndarray:
    """(..., S, A) bool from (..., S, A) bool masks or (..., S) integer actions."""
    S, A = shape
    actions = np.asarray(actions)
    if actions.dtype == bool:
        if actions.shape[-2:] != (S, A):
            raise ValueError(
                f"greedy_actions must be (..., S, A) = (..., {S}, {A}) bool masks, "
                f"got shape {actions.shape}"
            )
        return actions
    if np.issubdtype(actions.dtype, np.integer) and actions.shape[-1:] == (S,):
        if actions.size and (actions.min() < 0 or actions.max() >= A):
            raise ValueError(f"greedy_actions as actions must be in [0, {A}), got {_show(actions)}")
        return np.eye(A, dtype=bool)[actions]
    raise ValueError(
        f"greedy_actions must be (..., {S}, {A}) bool masks or (..., {S}) integer actions, "
        f"got {actions.dtype} of shape {actions.shape}"
    )


def _agrees(greedy: np.ndarray, optimal: np.ndarray) -> np.ndarray:
    """(..., S) bool: no greedy action outside the optimal set."""
    return ~(greedy & ~optimal).any(axis=-1)


@dataclass(frozen=True)
class StrategySummary:
    """The measured numbers of one strategy over its runs."""

    strategy: str
    runs: int
    collision_free_runs: int
    reaches_goal_runs: int
    mean_steps_last: float
    std_steps_last: float
    mean_steps_first: float
    optimal_steps: float
    greedy_expected_steps: float
    optimal_share: float
    optimal_share_min: float
    settles: bool


@dataclass(frozen=True)
class Claim:
    """One of the paper's claims, what was measured, and whether it holds."""

    claim: str
    measured: str
    holds: bool


@dataclass(frozen=True, eq=False)
class ExperimentResult:
    """What :func:`run_experiment` returns: every run, plus the exact reference.

    Attributes:
        results: strategy name -> list of :class:`~mqteach.learner.TrainResult`, one per run.
        mdp: the model; ``grid`` the GridWorld if one was given.
        optimal: the DP :class:`~mqteach.dp.Solution` for the same weights and gamma.
        seeds: the per-run seeds (ints), shared by all strategies.
    """

    results: dict[str, list[TrainResult]]
    mdp: MOMDP
    optimal: Solution
    seeds: tuple[int, ...]
    grid: GridWorld | None = None
    last: int = LAST

    @property
    def strategies(self) -> tuple[str, ...]:
        return tuple(self.results)

    @cached_property
    def curves(self) -> dict[str, np.ndarray]:
        """strategy -> (runs, episodes) steps per episode: the learning curves."""
        return {k: np.stack([r.steps for r in runs]) for k, runs in self.results.items()}

    @cached_property
    def optimal_steps(self) -> float:
        """Expected steps of the DP-optimal policy from the start (exact)."""
        return expected_steps(self.mdp, self.optimal.policy)

    @property
    def cells(self) -> np.ndarray:
        """(S,) the cells the policy share is counted over: reachable from the start
        (under some sequence of actions and currents), not terminal."""
        return _reachable(self.mdp) & ~self.mdp.terminal

    def final_path(self, strategy: str, run: int = 0) -> np.ndarray:
        """The most likely path (states) of the final greedy policy of one run."""
        return most_likely_path(self.mdp, self.results[strategy][run].policy)

    def summary(self) -> list[StrategySummary]:
        """One :class:`StrategySummary` per strategy."""
        rows = []
        opt = self.optimal_steps
        for name, runs in self.results.items():
            free = reach = 0
            shares, greedy_steps = [], []
            for r in runs:
                path = most_likely_path(self.mdp, r.policy)
                arrived = bool(self.mdp.terminal[path[-1]])
                reach += arrived
                free += arrived and path_collisions(self.mdp, r.policy, path) == 0
                shares.append(
                    policy_agreement(r.greedy_actions(), self.optimal.optimal_actions, self.cells)
                )
                greedy_steps.append(expected_steps(self.mdp, r.policy))
            last = self.curves[name][:, -self.last :].mean(axis=1)
            first = self.curves[name][:, : self.last].mean(axis=1)
            rows.append(
                StrategySummary(
                    strategy=name,
                    runs=len(runs),
                    collision_free_runs=int(free),
                    reaches_goal_runs=int(reach),
                    mean_steps_last=float(last.mean()),
                    std_steps_last=float(last.std()),
                    mean_steps_first=float(first.mean()),
                    optimal_steps=opt,
                    greedy_expected_steps=float(np.mean(greedy_steps)),
                    optimal_share=float(np.mean(shares)),
                    optimal_share_min=float(np.min(shares)),
                    settles=bool(abs(last.mean() - opt) <= SETTLE_TOL * opt),
                )
            )
        return rows

    def claims(self) -> list[Claim]:
        """The paper's claims, each with the measurement that decides it."""
        rows = {s.strategy: s for s in self.summary()}
        out = []
        n = sum(s.runs for s in rows.values())
        free = sum(s.collision_free_runs for s in rows.values())
        out.append(
            Claim(
                "all strategies find a collision-free path",
                ", ".join(f"{k}: {s.collision_free_runs}/{s.runs}" for k, s in rows.items()),
                free == n,
            )
        )
        opt = self.optimal_steps
        for name, settles in (("epsilon-greedy", False), ("adaptive-epsilon", True)):
            if name in rows:
                s = rows[name]
                verb = "settles" if settles else "does not settle"
                out.append(
                    Claim(
                        f"{name} {verb} on the optimal episode length",
                        f"last {self.last} episodes: {s.mean_steps_last:.2f} steps vs "
                        f"optimal {opt:.2f} (tolerance {SETTLE_TOL:.0%})",
                        s.settles == settles,
                    )
                )
        if "softmax" in rows:
            s = rows["softmax"]
            out.append(
                Claim(
                    "softmax settles on the optimal episode length",
                    f"last {self.last} episodes: {s.mean_steps_last:.2f} steps vs "
                    f"optimal {opt:.2f} (tolerance {SETTLE_TOL:.0%})",
                    s.settles,
                )
            )
            others = [r for k, r in rows.items() if k != "softmax"]
            if others:
                out.append(
                    Claim(
                        "softmax explores more early",
                        f"first {self.last} episodes: softmax {s.mean_steps_first:.1f} steps, "
                        + ", ".join(f"{r.strategy} {r.mean_steps_first:.1f}" for r in others),
                        all(s.mean_steps_first > r.mean_steps_first for r in others),
                    )
                )
            out.append(
                Claim(
                    "the softmax policy is right in (nearly) every cell",
                    f"optimal action in {s.optimal_share:.1%} of reachable cells (mean over "
                    f"runs; worst run {s.optimal_share_min:.1%}; 'nearly every' = "
                    f"{NEARLY_EVERY_CELL:.0%})",
                    s.optimal_share >= NEARLY_EVERY_CELL,
                )
            )
            if others:
                out.append(
                    Claim(
                        "softmax is right in more cells than the epsilon variants",
                        f"softmax {s.optimal_share:.1%}, "
                        + ", ".join(f"{r.strategy} {r.optimal_share:.1%}" for r in others),
                        all(s.optimal_share > r.optimal_share for r in others),
                    )
                )
        return out

    def claims_markdown(self) -> str:
        """The summary and the claims as two Markdown tables."""
        lines = [
            "| strategy | collision-free runs | mean steps, last "
            f"{self.last} | DP-optimal expected steps | greedy policy expected steps | "
            "cells with optimal action |",
            "|---|---|---|---|---|---|",
        ]
        for s in self.summary():
            lines.append(
                f"| {s.strategy} | {s.collision_free_runs}/{s.runs} | "
                f"{s.mean_steps_last:.2f} ± {s.std_steps_last:.2f} | {s.optimal_steps:.2f} | "
                f"{s.greedy_expected_steps:.2f} | {s.optimal_share:.1%} |"
            )
        lines += ["", "| claim (Wei and Ni 2019) | measured | holds |", "|---|---|---|"]
        for c in self.claims():
            lines.append(f"| {c.claim} | {c.measured} | {'yes' if c.holds else 'NO'} |")
        return "\n".join(lines) + "\n"

    def records(self) -> list[dict]:
        """Tidy rows, one per (strategy, run, episode): steps, returns, collisions, exploration."""
        rows = []
        objectives = self.mdp.objectives
        for name, runs in self.results.items():
            for i, r in enumerate(runs):
                for e in range(r.episodes):
                    row = {
                        "strategy": name,
                        "run": i,
                        "seed": self.seeds[i],
                        "episode": e,
                        "steps": int(r.steps[e]),
                        "collisions": int(r.collisions[e]),
                        "exploration": float(r.exploration[e]),
                    }
                    for o, obj in enumerate(objectives):
                        row[f"return_{obj}"] = float(r.returns[e, o])
                    rows.append(row)
        return rows


def run_experiment(
    model=None,
    strategies=PAPER_STRATEGIES,
    runs: int = DEFAULT_RUNS,
    episodes: int = DEFAULT_EPISODES,
    weights=DEFAULT_WEIGHTS,
    alpha: float = DEFAULT_ALPHA,
    gamma: float = DEFAULT_GAMMA,
    seed: int = 0,
    max_steps: int | None = None,
    progress: bool = True,
) -> ExperimentResult:
    """The paper's protocol: every strategy, ``runs`` runs of ``episodes`` episodes.

    Args:
        model: a GridWorld or MOMDP (default: ``maps.wei_ni_2019()``).
        strategies: names or strategy objects (default: the paper's three).
        seed: the root of the per-run seeds; the same seed gives the same result.
        progress: show a tqdm progress bar over the runs.
        Other arguments as in :func:`mqteach.learner.train`, the same for all runs.
    """
    if model is None:
        from .maps import wei_ni_2019

        model = wei_ni_2019()
    if isinstance(model, GridWorld):
        grid, mdp = model, model.to_mdp()
    elif isinstance(model, MOMDP):
        grid, mdp = None, model
    else:
        raise TypeError(f"model must be a GridWorld or an MOMDP, got {type(model).__name__}")
    runs = check_positive_int("runs", runs)
    episodes = check_positive_int("episodes", episodes)
    strats = [make_strategy(s) for s in strategies]
    names = [s.name for s in strats]
    if len(set(names)) != len(names) or not names:
        raise ValueError(f"strategies must have distinct names, got {names}")
    seeds = run_seeds(seed, runs)
    from tqdm.auto import tqdm

    results: dict[str, list[TrainResult]] = {n: [] for n in names}
    with tqdm(total=len(strats) * runs, desc="MQ-Learning runs", disable=not progress) as bar:
        for strat in strats:
            for s in seeds:
                r = train(mdp, weights, strat, episodes, alpha, gamma, seed=s, max_steps=max_steps)
                results[strat.name].append(r)
                bar.update()
    optimal = value_iteration(mdp, weights, gamma)
    return ExperimentResult(results, mdp, optimal, seeds, grid)


def _closure(support: np.ndarray, seen: np.ndarray) -> np.ndarray:
    """(S,) bool: the states reached from ``seen`` along the edges ``support`` (S, S)."""
    while True:
        new = seen | support[seen].any(axis=0)
        if (new == seen).all():
            return seen
        seen = new


def _reachable(mdp: MOMDP) -> np.ndarray:
    """(S,) bool: the states some sequence of actions reaches from the start
    (for a GridWorld's MDP, ``GridWorld.reachable``)."""
    return _closure((mdp.P > 0).any(axis=1), mdp.start_distribution > 0)
