import numpy as np
import pytest

from mqteach import MOMDP, maps
from mqteach.experiment import (
    SETTLE_TOL,
    expected_steps,
    path_collisions,
    policy_agreement,
    run_experiment,
)


def chain(p: float, n: int = 4) -> MOMDP:
    """States 0..n, action 0 moves right with probability p (else stays), action 1 stays."""
    S = n + 1
    P = np.zeros((S, 2, S))
    for s in range(S):
        P[s, 0, min(s + 1, n)] += p
        P[s, 0, s] += 1 - p
        P[s, 1, s] = 1.0
    terminal = np.zeros(S, dtype=bool)
    terminal[n] = True
    return MOMDP(P, -np.ones((S, 2, 1)), terminal, 0)


def test_expected_steps_exact_on_a_chain():
    mdp = chain(0.25)
    assert expected_steps(mdp, np.zeros(5, dtype=int)) == pytest.approx(4 / 0.25)
    assert expected_steps(mdp, np.ones(5, dtype=int)) == float("inf")
    # A policy that loops only in states it never reaches still has finite steps.
    pol = np.zeros(5, dtype=int)
    mdp2 = chain(1.0)
    assert expected_steps(mdp2, pol) == 4
    assert expected_steps(mdp2, pol, start=2) == 2


def test_path_collisions_and_agreement():
    grid = maps.wei_ni_2019()
    mdp = grid.to_mdp()
    s = grid.state_of[3, 1]  # moving right from (3, 1) hits the obstacle at (3, 2)
    policy = np.full(mdp.n_states, 1)
    assert path_collisions(mdp, policy, [s, s]) == 1
    assert path_collisions(mdp, policy, [grid.state_of[0, 0], grid.state_of[0, 1]]) == 0
    greedy = np.zeros((3, 2), dtype=bool)
    greedy[[0, 1, 2], [0, 1, 0]] = True
    optimal = np.array([[True, False], [True, False], [True, True]])
    assert policy_agreement(None, greedy, optimal, np.array([True, True, True])) == pytest.approx(
        2 / 3
    )


@pytest.fixture(scope="module")
def small():
    return run_experiment(runs=3, episodes=400, seed=1, progress=False)


def test_run_experiment_is_seeded(small):
    again = run_experiment(runs=3, episodes=400, seed=1, progress=False)
    other = run_experiment(runs=3, episodes=400, seed=2, progress=False)
    for name in small.strategies:
        np.testing.assert_array_equal(small.curves[name], again.curves[name])
        assert not np.array_equal(small.curves[name], other.curves[name])
    assert small.strategies == ("epsilon-greedy", "adaptive-epsilon", "softmax")
    assert small.curves["softmax"].shape == (3, 400)
    # the same per-run seeds for every strategy
    assert len(set(small.seeds)) == 3


def test_summary_and_claims_are_measured(small):
    opt = small.optimal_steps
    assert opt == pytest.approx(expected_steps(small.mdp, small.optimal.policy))
    for s in small.summary():
        assert 0 <= s.collision_free_runs <= s.reaches_goal_runs <= s.runs == 3
        last = small.curves[s.strategy][:, -200:].mean()
        assert s.mean_steps_last == pytest.approx(last)
        assert s.settles == (abs(last - opt) <= SETTLE_TOL * opt)
        assert 0 < s.optimal_share <= 1
    claims = small.claims()
    assert len(claims) == 7 and all(isinstance(c.holds, bool) for c in claims)
    md = small.claims_markdown()
    assert md.count("\n|") >= 12 and ("| yes |" in md or "| NO |" in md)


def test_records_are_tidy(small):
    rows = small.records()
    assert len(rows) == 3 * 3 * 400
    r = rows[0]
    assert set(r) == {
        "strategy",
        "run",
        "seed",
        "episode",
        "steps",
        "collisions",
        "exploration",
        "return_path",
        "return_safety",
    }
    assert r["steps"] == small.curves["epsilon-greedy"][0, 0]


def test_bad_arguments():
    with pytest.raises(TypeError, match="model"):
        run_experiment(model="map", progress=False)
    with pytest.raises(ValueError, match="runs"):
        run_experiment(runs=0, progress=False)
    with pytest.raises(ValueError, match="distinct"):
        run_experiment(strategies=("softmax", "softmax"), runs=1, episodes=1, progress=False)
