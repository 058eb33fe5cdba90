"""Linear vector Q-learning against the grid, measured in the pymunk drift world (notebook 07).

    python -m benchmarks.approximate [--seeds 100] [--training-seeds 5]
        [--strength 0 1 2 3] [--jobs 1] [--figure docs/img/approx_sweep.png] [--csv rows.csv]
    python -m benchmarks.approximate --notebook
    python -m benchmarks.approximate --diagnose [--strength 0 1 2 3]
    python -m benchmarks.approximate --failures [--seeds 100] [--training-seeds 5] [--strength 3]
    python -m benchmarks.approximate --steer heading|aim ...

Every run first times the training notebook 07 does (``--notebook``: that alone), with
the constants of its parameters cell, the way it does it: one run at 1 m/s with the
solution's training loop (its section 4), then the lineup's runs at every strength on 2
cores (section 5). Target (issue 28): <= 15 s of the notebook's <= 20 s (``python -m benchmarks.notebooks --only 07``
times the whole); the exit status is 1 when it is missed.

For each strength of the double gyre: the linear policy (``linear-q``: tile-coded
positions, trained in the kinematic model of the current, :mod:`mqteach.driftworld.approximate`),
the softmax policy learned on the matching grid MDP (``mqteach.train``, 1000 episodes)
and the DP-optimal policy of that MDP, each learned policy once per training seed
0..T-1, every controller on the same episode seeds 0..N-1. Printed: success rate,
collisions and energy per episode pooled over training seeds, and the spread of the
success rate over training seeds (min-max). Also the cost of one simulated second in
the kinematic training model against the pymunk world, and the training time.

``--diagnose`` measures why the linear learner falls behind the DP policy in strong
currents, in the kinematic training model itself (no pymunk), per strength: (1) how often
the grid's DP-optimal policy, flown cell by cell as the model's moves, arrives from the
start (can the training model's moves reach the goal at all?); (2) the same for the
greedy policy of linear Q-learning over one feature per cell (1 m tiles, one tiling: the
DP table written as weights) started *at the DP weights* and trained as the library
trains (:data:`DIAGNOSE_EPISODES` episodes), once with the one-sample update alone and
once with its replay sweeps (:mod:`mqteach.learn.replay`): if the representation were
what fails, the DP weights would be a fixed point and the policy would stay; (3) the median gap between
the best and second-best scalarised DP Q-value over the cells, against the mean absolute
scalarised TD error of the greedy policy at the learned weights (without and with
replay): the noise of one-sample targets against the margin a greedy choice needs.

``--failures`` classifies the failing episodes of the same policies on the same water seeds
(:mod:`benchmarks.approximate_failures`: shuttle, swept back by the current, or short, the
distance to the goal, collisions). ``--steer`` flies every linear policy one way
(:data:`mqteach.driftworld.approximate_policy.STEERS`) instead of
:func:`~mqteach.driftworld.approximate_policy.steering`'s choice by the strength: the
measurement behind that choice.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from mqteach.driftworld import ConstantThrust, make_current, simulate
from mqteach.driftworld.evaluate import format_table, summarise, sweep
from mqteach.driftworld.kinematic import KinematicDrift
from mqteach.driftworld.lineup import Lineup, pooled, strategy_of
from mqteach.learn.splitmix import wrapping
from mqteach.model import maps
from mqteach.model.continuous import ContinuousWorld

CONTROLLERS = ("linear-q", "softmax", "optimal")
NOTEBOOK = Path(__file__).resolve().parents[1] / "notebooks" / "07_function_approximation.ipynb"
SOURCE = Path(__file__).resolve().parents[1] / "instructor" / "07_function_approximation.ipynb"
NOTEBOOK_TRAINING_S = 15.0


def notebook_training(world) -> float:
    """Seconds of notebook 07's training, run as the notebook runs it (module docstring):
    section 4 with the solution's own training loop (``train_episodes`` of the instructor
    source, plain NumPy, the one-sample learner), section 5's runs with the library's
    learner (``linear-q``: replay, cells and tiles)."""
    import nbformat

    from mqteach.driftworld.approximate import ALPHA, MAX_MOVES
    from mqteach.driftworld.plain_drift import PlainDrift
    from mqteach.learn.features import TileCoder
    from mqteach.learn.strategies import make_strategy

    nb = nbformat.read(NOTEBOOK, as_version=4)
    params: dict = {}
    exec(next(c.source for c in nb.cells if "parameters" in c.metadata.get("tags", [])), params)
    solution: dict = {"np": np}
    for c in nbformat.read(SOURCE, as_version=4).cells:
        if c.cell_type == "code" and "# BEGIN SOLUTION" in c.source:
            exec(c.source, solution)
    seeds = [params["TRAINING_SEEDS"] * params["SEED"] + j for j in range(params["TRAINING_SEEDS"])]
    episodes = params["APPROX_EPISODES"]
    tiles = TileCoder.of_world(world, tile=4.0, tilings=8)
    t0 = time.perf_counter()
    env = PlainDrift(KinematicDrift(world, "double-gyre", 1.0, seed=seeds[0]), tiles, seeds[0])
    schedule = make_strategy("adaptive-epsilon").schedule_values(episodes)
    W = solution["train_episodes"](
        env, (0.5, 0.5), schedule, ALPHA, 0.95, np.random.default_rng(seeds[0]), MAX_MOVES
    )
    lineup = Lineup(
        world, "double-gyre", include=CONTROLLERS, seed=params["SEED"], training_seeds=seeds,
        approx_episodes=episodes, jobs=2,
    )  # fmt: skip
    assert W.shape == (8, 2, tiles.n_features)  # section 4's policy, beside the lineup's
    for s in params["STRENGTHS"]:
        lineup(s)
    return time.perf_counter() - t0


def seconds_per_simulated_second(world) -> dict:
    """The cost of one simulated second: pymunk (20 steps of 0.05 s with a controller
    and the current) against the kinematic model (moves of 1 s in steps of 0.25 s),
    both in the double gyre's formulas (at strength 1 and 0: the same arithmetic)."""
    water = make_current("double-gyre", world, 1.0, seed=0)
    t0 = time.perf_counter()
    ep = simulate(world, water, ConstantThrust((0.0, 0.0)), seed=0, time_limit=60.0)
    pymunk_s = (time.perf_counter() - t0) / ep.times[-1]
    env = KinematicDrift(world, "double-gyre", 0.0, seed=0, pool=1, anywhere=0.0)
    key = np.uint64(1)
    t0 = time.perf_counter()
    simulated = 0.0
    with wrapping():
        state, key = env.reset(key)
        for i in range(2000):
            # two moves east, two west, from the start: no wall met, every move in full
            state, _, _, collided, key = env.step(state, 1 if i // 2 % 2 == 0 else 3, key)
            assert not collided
            simulated += 1.0
    kinematic_s = (time.perf_counter() - t0) / simulated
    return {"pymunk": pymunk_s, "kinematic": kinematic_s}


DIAGNOSE_EPISODES = 250
DIAGNOSE_STARTS = 20


def _greedy_arrivals(env, W, features, weights, n: int, max_moves: int) -> float:
    """Share of ``n`` episodes from the start (no exploring starts) in which the greedy
    policy of ``W`` reaches the goal of the kinematic model within ``max_moves`` moves."""
    from mqteach.learn.approx import q_values

    arrived = 0
    key = np.uint64(12345)
    with wrapping():
        for _ in range(n):
            state, key = env.reset(key)
            for _ in range(max_moves):
                index, value = features(*env.observation(state))
                a = int(np.argmax(q_values(W, index, value) @ weights))
                state, _, terminal, _, key = env.step(state, a, key)
                if terminal:
                    arrived += 1
                    break
    return arrived / n


def diagnose(world, strengths) -> list[dict]:
    """The measurements of ``--diagnose`` (module docstring), one dict per strength."""
    from mqteach.driftworld.approximate import (
        ALPHA,
        MAX_MOVES,
        REPLAY_ALPHA,
        REPLAY_EVERY,
        REPLAY_SWEEPS,
    )
    from mqteach.learn.approx import train_linear
    from mqteach.learn.features import TileCoder
    from mqteach.learn.replay import Replay

    REPLAY = Replay(REPLAY_EVERY, REPLAY_SWEEPS, REPLAY_ALPHA)
    grid = world.grid
    weights = np.array([0.5, 0.5])
    lineup = Lineup(world, "double-gyre", include=("optimal",))
    cells = TileCoder.of_world(world, tile=world.cell_size, tilings=1)
    out = []
    for s in strengths:
        lineup(s)
        Q = lineup.trained[("optimal", float(s))].Q  # (S, A, m)
        W0 = np.zeros((Q.shape[1], Q.shape[2], cells.n_features))
        for state, (r, c) in enumerate(grid.cells):
            W0[:, :, r * cells.tiles + c] = Q[state]
        env = KinematicDrift(world, "double-gyre", s, seed=0)
        result = train_linear(
            env, cells, weights=weights, episodes=DIAGNOSE_EPISODES, alpha=ALPHA, seed=0,
            max_steps=MAX_MOVES, initial_weights=W0,
        )  # fmt: skip
        replayed = train_linear(
            env, cells, weights=weights, episodes=DIAGNOSE_EPISODES, alpha=ALPHA, seed=0,
            max_steps=MAX_MOVES, initial_weights=W0, replay=REPLAY,
        )  # fmt: skip
        greedy = KinematicDrift(world, "double-gyre", s, seed=0, anywhere=0.0)
        q = np.sort(Q @ weights, axis=1)
        free = ~grid.to_mdp().terminal
        deltas = _td_errors(env, cells, result.W, weights, result.gamma)
        out.append(
            {
                "strength": float(s),
                "dp_arrives": _greedy_arrivals(
                    greedy, W0, cells, weights, DIAGNOSE_STARTS, MAX_MOVES
                ),
                "trained_from_dp_arrives": _greedy_arrivals(
                    greedy, result.W, cells, weights, DIAGNOSE_STARTS, MAX_MOVES
                ),
                "with_replay_arrives": _greedy_arrivals(
                    greedy, replayed.W, cells, weights, DIAGNOSE_STARTS, MAX_MOVES
                ),
                "action_gap": float(np.median((q[:, -1] - q[:, -2])[free])),
                "td_noise": float(np.mean(np.abs(deltas))),
                "td_noise_replay": float(
                    np.mean(np.abs(_td_errors(env, cells, replayed.W, weights, result.gamma)))
                ),
            }
        )
    return out


def _td_errors(env, features, W, weights, gamma, episodes: int = 20) -> np.ndarray:
    """Scalarised TD errors w . delta of the greedy policy of ``W`` (not updated) over
    ``episodes`` episodes of ``env``: the noise of one-sample targets at the learned values."""
    from mqteach.learn.approx import q_values

    out = []
    key = np.uint64(777)
    with wrapping():
        for _ in range(episodes):
            state, key = env.reset(key)
            for _ in range(60):
                index, value = features(*env.observation(state))
                q = q_values(W, index, value) @ weights
                a = int(np.argmax(q))
                state, reward, terminal, _, key = env.step(state, a, key)
                i2, v2 = features(*env.observation(state))
                nxt = 0.0 if terminal else float(np.max(q_values(W, i2, v2) @ weights))
                out.append(float(weights @ reward) + gamma * nxt - q[a])
                if terminal:
                    break
    return np.array(out)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.approximate")
    parser.add_argument("--seeds", type=int, default=100, help="episode seeds per point")
    parser.add_argument("--training-seeds", type=int, default=5)
    parser.add_argument("--strength", type=float, nargs="+", default=[0.0, 1.0, 2.0, 3.0])
    parser.add_argument("--jobs", type=int, default=1, help="worker processes (-1: every core)")
    parser.add_argument("--notebook", action="store_true", help="time notebook 07's training only")
    parser.add_argument(
        "--diagnose", action="store_true", help="measure why strong currents fail (docstring)"
    )
    parser.add_argument(
        "--failures", action="store_true", help="classify the failing episodes (docstring)"
    )
    parser.add_argument(
        "--steer", choices=("heading", "aim"), help="fly every linear policy this way (docstring)"
    )
    parser.add_argument("--figure", help="save the sweep figure here")
    parser.add_argument("--csv", help="write one row per episode here")
    args = parser.parse_args(argv)

    world = ContinuousWorld.from_grid(maps.wei_ni_2019())
    from benchmarks._timing import row

    if args.diagnose:
        print(format_table(diagnose(world, args.strength)))
        return 0

    if args.failures:
        from benchmarks.approximate_failures import failures

        lineup = Lineup(
            world, "double-gyre", include=CONTROLLERS, training_seeds=range(args.training_seeds),
            jobs=args.jobs, steer=args.steer,
        )  # fmt: skip
        print(format_table(failures(world, lineup, args.strength, args.seeds, args.jobs)))
        return 0

    seconds = notebook_training(world)  # first, and on its own with --notebook
    print(row("notebook 07: its training", seconds, "s", NOTEBOOK_TRAINING_S))
    if args.notebook:
        return int(seconds > NOTEBOOK_TRAINING_S)
    cost = seconds_per_simulated_second(world)
    print(
        f"one simulated second: pymunk {1e3 * cost['pymunk']:.2f} ms, kinematic model "
        f"{1e3 * cost['kinematic']:.2f} ms ({cost['pymunk'] / cost['kinematic']:.1f}x cheaper)"
    )
    lineup = Lineup(
        world,
        "double-gyre",
        include=CONTROLLERS,
        training_seeds=range(args.training_seeds),
        jobs=args.jobs,
        steer=args.steer,
    )
    t0 = time.perf_counter()
    for s in args.strength:
        lineup.policies(s)
    train_s = time.perf_counter() - t0
    runs = len(args.strength) * args.training_seeds
    print(f"training (all strengths, {runs} runs per learner): {train_s:.1f} s")
    rows = sweep(
        world, lineup, "double-gyre", strengths=args.strength, seeds=args.seeds, jobs=args.jobs
    )
    table = summarise(pooled(rows), by=("strength", "controller"))
    per_seed = summarise(rows, by=("strength", "controller"))
    spread: dict = {}
    for r in per_seed:
        spread.setdefault((r["strength"], strategy_of(r["controller"])), []).append(
            r["success_rate"]
        )
    for r in table:
        rates = spread[(r["strength"], r["controller"])]
        r["seed_min"], r["seed_max"] = min(rates), max(rates)
    print(
        format_table(
            table,
            columns=[
                "strength",
                "controller",
                "n",
                "success_rate",
                "seed_min",
                "seed_max",
                "collisions",
                "energy",
                "time_to_goal",
            ],
        )
    )
    if args.figure:
        from mqteach.driftworld.figures import plot_sweep

        fig = plot_sweep(
            table,
            metrics=("success_rate", "collisions", "energy"),
            title=f"double gyre, {args.seeds} water seeds x {args.training_seeds} training seeds "
            "(pooled)",
        )
        fig.savefig(args.figure, dpi=110)
    if args.csv:
        import csv

        with open(args.csv, "w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
    return int(seconds > NOTEBOOK_TRAINING_S)


if __name__ == "__main__":
    raise SystemExit(main())
