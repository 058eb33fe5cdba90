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
  action of the learned Q (ties included) is in ``value_iteration(...).optimal_actions``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ._checks import check_positive_int
from .dp import DEFAULT_GAMMA, Solution, policy_matrix, value_iteration
from .gridworld import GridWorld
from .learner import DEFAULT_ALPHA, DEFAULT_EPISODES, DEFAULT_WEIGHTS, TrainResult, train
from .momdp import MOMDP
from .paths import most_likely_path
from .strategies import PAPER_STRATEGIES, make_strategy

DEFAULT_RUNS = 10
LAST = 200  # the paper's Figure 3(b) zooms on the last 200 episodes
SETTLE_TOL = 0.05  # "settles on the optimal length": last-200 mean within 5 %
NEARLY_EVERY_CELL = 0.95  # "right in (nearly) every cell": at least 95 % of them


def expected_steps(mdp: MOMDP, policy, start: int | None = None) -> float:
    """The exact expected number of steps from ``start`` to a terminal state under a
    policy ((S,) actions or (S, A) probabilities): inf if it may never arrive.

    Solves (I - P_pi) x = 1 on the states the policy reaches from the start, the
    policy evaluation of a reward of 1 per step with gamma = 1.
    """
    pi = policy_matrix(policy, mdp.n_states, mdp.n_actions)
    P = np.einsum("sa,sat->st", pi, mdp.P)
    P[mdp.terminal] = 0.0
    s0 = int(np.argmax(mdp.start_distribution)) if start is None else int(start)
    starts = mdp.start_distribution if start is None else np.eye(mdp.n_states)[s0]
    # States reachable under the policy from the start (support of the start).
    seen = starts > 0
    while True:
        new = seen | (P[seen] > 0).any(axis=0)
        if (new == seen).all():
            break
        seen = new
    # Each of them must be able to reach a terminal state, or the mean is infinite.
    reach = mdp.terminal.copy()
    while True:
        new = reach | ((P > 0) & reach[None, :]).any(axis=1)
        if (new == reach).all():
            break
        reach = new
    if not reach[seen].all():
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


def policy_agreement(mdp: MOMDP, greedy_actions: np.ndarray, optimal_actions: np.ndarray, cells):
    """Share of ``cells`` (S,) bool where every greedy action is an optimal one."""
    ok = ~(greedy_actions & ~optimal_actions).any(axis=1)
    return float(ok[cells].mean())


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
    _cache: dict = field(default_factory=dict, repr=False)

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
        """(S,) the cells the policy share is counted over: reachable, not terminal."""
        reach = self.grid.reachable if self.grid is not None else _reachable(self.mdp)
        return reach & ~self.mdp.terminal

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
                    policy_agreement(
                        self.mdp, r.greedy_actions(), self.optimal.optimal_actions, self.cells
                    )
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
    seeds = tuple(
        int(ss.generate_state(1, np.uint64)[0]) for ss in np.random.SeedSequence(seed).spawn(runs)
    )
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


def _reachable(mdp: MOMDP) -> np.ndarray:
    seen = mdp.start_distribution > 0
    support = (mdp.P > 0).any(axis=1)
    while True:
        new = seen | support[seen].any(axis=0)
        if (new == seen).all():
            return seen
        seen = new
