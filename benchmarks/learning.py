"""Speed of MQ-Learning against the naive reference, measured in the same run.

    .venv/bin/python -m benchmarks.learning

Targets (issue 3): library >= 50x the naive reference in agent-steps/s; the paper's
experiment (3 strategies x 10 runs x 1000 episodes) under 1 s warm and under 5 s
cold (a fresh process, compilation included); one 1000-episode run under 50 ms warm.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from benchmarks._naive_mq import naive_mq_learning
from mqteach import maps
from mqteach.experiment import run_experiment
from mqteach.learner import train
from mqteach.strategies import make_strategy

COLD = """
import time
t = time.perf_counter()
from mqteach.experiment import run_experiment
ex = run_experiment(progress=False)
print(time.perf_counter() - t)
"""


def _best(fn, repeat):
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def _cold(cache_dir):
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    t = time.perf_counter()
    res = subprocess.run(
        [sys.executable, "-c", COLD], env=env, capture_output=True, text=True, check=True
    )
    return float(res.stdout.strip().splitlines()[-1]), time.perf_counter() - t


def main() -> int:
    """Print the measurements; return 0 if every target is met, else 1."""
    # Floating-point trouble in the measured code is an error here, and only here.
    with np.errstate(all="raise"):
        return _measure()


def _measure() -> int:
    mdp = maps.wei_ni_2019().to_mdp()
    w, alpha, gamma = (0.5, 0.5), 0.5, 0.95
    train(mdp, strategy="softmax", episodes=2, seed=0)  # compile (or load) once
    print("agent-steps per second (wei_ni_2019, 1000 episodes; naive: 100 episodes)")
    ok = True
    for name in ("epsilon-greedy", "softmax"):
        strat = make_strategy(name)
        t_lib, r = _best(lambda s=strat: train(mdp, w, s, 1000, alpha, gamma, seed=1), 5)
        lib_rate = r.steps.sum() / t_lib
        params = strat.schedule_values(100).tolist()
        kind = "softmax" if name == "softmax" else "epsilon"
        t_naive, (_, steps) = _best(
            lambda p=params, k=kind: naive_mq_learning(mdp, w, k, p, alpha, gamma, 1000, 1), 1
        )
        naive_rate = sum(steps) / t_naive
        ratio = lib_rate / naive_rate
        ok &= ratio >= 50 and t_lib < 0.05
        print(
            f"  {name:15s} library {lib_rate / 1e6:6.2f} M/s, naive {naive_rate / 1e3:6.1f} k/s, "
            f"ratio {ratio:6.1f}x (target >= 50x); one 1000-episode run {t_lib * 1e3:5.1f} ms "
            f"(target < 50 ms)"
        )
    t_exp, ex = _best(lambda: run_experiment(progress=False), 3)
    total = sum(c.sum() for c in ex.curves.values())
    ok &= t_exp < 1.0
    print(
        f"paper experiment 3 x 10 x 1000, warm: {t_exp:.3f} s ({total / 1e6:.2f} M agent-steps, "
        "DP reference included; target < 1 s)"
    )
    with tempfile.TemporaryDirectory() as cache:
        inner, wall = _cold(cache)
        ok &= inner < 5.0
        print(
            f"paper experiment, cold (fresh process, empty numba cache, compilation included): "
            f"{inner:.2f} s in-process, {wall:.2f} s wall with interpreter start (target < 5 s)"
        )
        inner, wall = _cold(cache)
        print(
            f"paper experiment, fresh process with numba's on-disk cache: {inner:.2f} s "
            f"in-process, {wall:.2f} s wall"
        )
    print("all targets met" if ok else "SOME TARGETS MISSED")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
