"""``mqteach reproduce``: the paper's experiment, its Figures 2 to 4 and the claims table.

Writes into ``--out`` (default ``figures/``):

* ``fig2_paths.png``: (a) the environment, (b)-(d) the final greedy path of every run
  of standard, adaptive and softmax MQ-Learning, with the DP-optimal path;
* ``fig3_learning_curves.png``: steps per episode, mean and band over runs,
  (a) all episodes and (b) the last 200, against the DP-optimal expected steps;
* ``fig4_policies.png``: the final greedy policy of run 0 of each strategy as arrows
  in every cell; cells where it is not optimal (value iteration) are marked;
* ``claims.md`` (the measured numbers and the paper's claims, with whether each
  holds) and ``claims.json`` (the same numbers, machine-readable).
"""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

from .experiment import DEFAULT_RUNS, LAST, run_experiment
from .learner import DEFAULT_EPISODES
from .paths import most_likely_path

LABELS = {
    "epsilon-greedy": "standard MQ-Learning (epsilon-greedy)",
    "adaptive-epsilon": "adaptive MQ-Learning (adaptive epsilon)",
    "softmax": "softmax MQ-Learning",
}


def add_arguments(parser) -> None:
    parser.add_argument("--out", default="figures", help="directory for figures and tables")
    parser.add_argument("--runs", type=int, default=DEFAULT_RUNS, help="runs per strategy")
    parser.add_argument("--episodes", type=int, default=DEFAULT_EPISODES, help="episodes per run")
    parser.add_argument("--seed", type=int, default=0, help="root seed of the runs")
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")


def run(args) -> int:
    from .maps import wei_ni_2019

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    grid = wei_ni_2019()
    ex = run_experiment(
        grid, runs=args.runs, episodes=args.episodes, seed=args.seed, progress=not args.no_progress
    )
    written = write_figures(ex, out)
    table = ex.claims_markdown()
    (out / "claims.md").write_text(
        "# Wei and Ni (2019), reproduced with mqteach\n\n"
        f"Map `maps.wei_ni_2019()`, {args.runs} runs x {args.episodes} episodes per strategy, "
        f"seed {args.seed}, library defaults (see `mqteach.strategies`, `mqteach.learner`).\n\n"
        + table
    )
    data = {
        "runs": args.runs,
        "episodes": args.episodes,
        "seed": args.seed,
        "optimal_expected_steps": ex.optimal_steps,
        "summary": [asdict(s) for s in ex.summary()],
        "claims": [asdict(c) for c in ex.claims()],
    }
    (out / "claims.json").write_text(json.dumps(data, indent=2) + "\n")
    written += [out / "claims.md", out / "claims.json"]
    print(table)
    for path in written:
        print(f"wrote {path}")
    return 0


def write_figures(ex, out: Path) -> list[Path]:
    """Figures 2, 3 and 4 of the paper from an :class:`~mqteach.experiment.ExperimentResult`."""
    from matplotlib.figure import Figure

    from . import plotting

    grid = ex.grid
    names = list(ex.strategies)
    paths = []
    optimal_path = most_likely_path(ex.mdp, ex.optimal.policy)

    fig = Figure(figsize=(5 * (1 + len(names)), 5.4), layout="constrained")
    axes = fig.subplots(1, 1 + len(names))
    plotting.plot_map(grid, ax=axes[0])
    axes[0].set_title("(a) the environment")
    for i, (ax, name) in enumerate(zip(axes[1:], names, strict=True)):
        runs = {f"{name} run {j}": ex.final_path(name, j) for j in range(len(ex.results[name]))}
        plotting.plot_paths(grid, {"optimal": optimal_path, **runs}, ax=ax)
        ax.set_title(f"({chr(98 + i)}) {LABELS.get(name, name)}")
        legend = ax.get_legend()
        if legend is not None:
            legend.remove()
    fig.suptitle("Figure 2: final greedy paths of every run (black: DP-optimal)")
    paths.append(out / "fig2_paths.png")
    fig.savefig(paths[-1], dpi=110)

    fig = Figure(figsize=(12, 4.5), layout="constrained")
    ax1, ax2 = fig.subplots(1, 2)
    curves = ex.curves
    plotting.plot_learning_curves(curves, ax=ax1, optimal=ex.optimal_steps)
    ax1.set_title(f"(a) all {curves[names[0]].shape[1]} episodes")
    plotting.plot_learning_curves(curves, ax=ax2, last=ex.last, optimal=ex.optimal_steps)
    ax2.set_title(f"(b) the last {ex.last} episodes")
    fig.suptitle("Figure 3: steps per episode, mean and band over runs (dashed: DP-optimal)")
    paths.append(out / "fig3_learning_curves.png")
    fig.savefig(paths[-1], dpi=110)

    fig = Figure(figsize=(5.2 * len(names), 5.6), layout="constrained")
    axes = fig.subplots(1, len(names))
    for i, (ax, name) in enumerate(zip(axes, names, strict=True)):
        plotting.plot_policy(
            grid, ex.results[name][0].policy, ax=ax, optimal=ex.optimal.optimal_actions
        )
        ax.set_title(f"({chr(97 + i)}) {LABELS.get(name, name)}\n{ax.get_title()}")
    fig.suptitle("Figure 4: final greedy policy of run 0 (red: not optimal by value iteration)")
    paths.append(out / "fig4_policies.png")
    fig.savefig(paths[-1], dpi=110)
    return paths


__all__ = ["LAST", "add_arguments", "run", "write_figures"]
