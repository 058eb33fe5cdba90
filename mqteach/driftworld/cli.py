"""``mqteach drift``: evaluate controllers in the pymunk drift world and print the table.

Example::

    mqteach drift --current double-gyre --strength 0.5 1.0 1.5 --seeds 20

For each strength, every controller (static plan followers, replanning A*, learned
policies trained for that current) runs the same seeded episodes; the table has one
line per (strength, controller): success rate and means over episodes.
"""

from __future__ import annotations

import argparse
import csv
import importlib.util
import sys

from .currents import CURRENTS
from .evaluate import SUMMARY
from .lineup import DEFAULT_LINEUP, LEARNED, STATIC
from .robot import Robot
from .simulate import TIME_LIMIT

TOP_SPEED = Robot().top_speed  # m/s, of the default robot every controller drives

COLUMNS = ("strength", "controller", *SUMMARY)


def _strength(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--strength must be a number (m/s), got {text!r}"
        ) from None
    if not value >= 0:
        raise argparse.ArgumentTypeError(
            f"--strength must be >= 0 (the current's peak speed in m/s), got {text}"
        )
    return value


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text}")
    return value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--current", choices=CURRENTS, default="double-gyre", help="current field")
    parser.add_argument(
        "--strength",
        type=_strength,
        nargs="+",
        default=[0.5],
        metavar="S",
        help=f"peak current speed(s) in m/s (the robot's top speed is {TOP_SPEED:g} m/s); "
        "several make a sweep",
    )
    parser.add_argument(
        "--seeds", type=_positive_int, default=20, metavar="N", help="episodes per controller"
    )
    parser.add_argument(
        "--controllers",
        nargs="+",
        choices=(*STATIC, *LEARNED, "optimal"),
        default=list(DEFAULT_LINEUP),
        metavar="NAME",
        help=f"controllers among {', '.join((*STATIC, *LEARNED, 'optimal'))} "
        f"(default: {' '.join(DEFAULT_LINEUP)})",
    )
    parser.add_argument(
        "--weights", type=float, nargs=2, default=(0.5, 0.5), metavar=("W_PATH", "W_SAFETY")
    )
    parser.add_argument(
        "--episodes", type=_positive_int, default=1000, help="training episodes of learned policies"
    )
    parser.add_argument("--time-limit", type=float, default=TIME_LIMIT, help="seconds per episode")
    parser.add_argument("--csv", metavar="PATH", help="also write one row per episode to PATH")
    parser.add_argument(
        "--figure", metavar="PATH", help="also save the sweep figure (metrics against strength)"
    )
    parser.add_argument(
        "--gif",
        metavar="PATH",
        help="also save a side-by-side GIF of the first and last controllers at the "
        "largest strength, seed 0",
    )
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")


def run(args) -> int:
    import mqteach

    from ..continuous import ContinuousWorld
    from .evaluate import format_table, summarise, sweep
    from .lineup import Lineup

    if not args.time_limit > 0:
        print(
            f"mqteach drift: --time-limit must be > 0 seconds, got {args.time_limit}",
            file=sys.stderr,
        )
        return 2
    world = ContinuousWorld.from_grid(mqteach.maps.wei_ni_2019())
    include = tuple(dict.fromkeys(args.controllers))
    if "OMPL" in include and importlib.util.find_spec("ompl") is None:
        if args.controllers != list(DEFAULT_LINEUP):
            print("mqteach drift: OMPL was asked for but is not installed here", file=sys.stderr)
            return 2
        # OMPL has wheels only for some platforms: the default lineup goes on without it.
        print("note: OMPL is not installed here; running without the OMPL plan", file=sys.stderr)
        include = tuple(c for c in include if c != "OMPL")
    lineup = Lineup(
        world,
        args.current,
        include=include,
        weights=args.weights,
        episodes=args.episodes,
    )
    rows = sweep(
        world,
        lineup,
        args.current,
        strengths=args.strength,
        seeds=args.seeds,
        progress=not args.no_progress,
        time_limit=args.time_limit,
    )
    print(
        f"drift world: {args.current} current, map wei_ni_2019, {args.seeds} seeds, "
        f"weights {tuple(args.weights)}, robot top speed {TOP_SPEED:g} m/s, time limit {args.time_limit:g} s"
    )
    print(format_table(summarise(rows), columns=COLUMNS))
    if args.figure:
        from .figures import plot_sweep

        fig = plot_sweep(
            summarise(rows),
            metrics=("success_rate", "collisions", "danger_exposure"),
            title=f"{args.current} current, {args.seeds} seeds per point (robot top speed {TOP_SPEED:g} m/s)",
        )
        fig.savefig(args.figure, dpi=110)
    if args.gif:
        from .animate import save_gif, side_by_side
        from .currents import make_current

        strength = max(args.strength)
        ctrls = lineup(strength)
        pair = [ctrls[include[0]], ctrls[include[-1]]]
        water = make_current(args.current, world, strength, seed=0)
        anim = side_by_side(
            world, water, pair, seed=0, max_frames=90, time_limit=args.time_limit, dpi=60
        )
        save_gif(anim, args.gif, fps=12)
    if args.csv:
        with open(args.csv, "w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
    return 0
