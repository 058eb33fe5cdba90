"""A 200 x 200 map (about 37,000 states) builds, solves and trains within Binder's
memory: checked in a fresh subprocess by its peak resident memory (not timed; the
speed targets are benchmarks/scale.py's)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

CODE = """
import json, resource
import numpy as np
import mqteach
from benchmarks.scale import generated_map

grid = generated_map(200)
mdp = grid.to_mdp()
sol = mqteach.value_iteration(mdp, (0.5, 0.5), gamma=0.95)
# Bellman residual of the returned values, on the sparse outcomes
out = mdp.outcomes
q = sol.Q @ sol.weights
residual = float(np.abs(q.max(axis=1) - sol.V).max())
res = mqteach.train(mdp, weights=(0.5, 0.5), episodes=1000, seed=0)
env = mqteach.DriftGridEnv(grid)
env.reset(seed=0)
for a in range(100):
    env.step(a % 8)
print(json.dumps({
    "states": mdp.n_states,
    "dense_built": "P" in mdp.__dict__,
    "residual": residual,
    "episodes": len(res.steps),
    "q_shape": list(res.Q.shape),
    "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
}))
"""


@pytest.mark.slow
def test_a_200_by_200_map_solves_and_trains_under_1_gb():
    out = subprocess.run(
        [sys.executable, "-c", CODE],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
        timeout=600,
    )
    r = json.loads(out.stdout.strip().splitlines()[-1])
    assert 35_000 < r["states"] < 40_000
    assert not r["dense_built"]
    assert r["residual"] < 1e-9
    assert r["episodes"] == 1000 and r["q_shape"] == [r["states"], 8, 2]
    assert r["peak_mb"] < 1024, r
