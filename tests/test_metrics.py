"""Exact measures (mqteach.measures) and policy metrics (mqteach.metrics)."""

import numpy as np
import pytest

import mqteach
from mqteach import maps
from mqteach.measures import expected_steps
from mqteach.metrics import visit_coverage


def test_expected_steps_equal_a_dense_solve_on_the_default_map():
    grid = maps.wei_ni_2019()
    mdp = grid.to_mdp()
    pi = mqteach.value_iteration(mdp, (0.5, 0.5)).policy
    P = mdp.P[np.arange(mdp.n_states), pi].copy()
    live = ~mdp.terminal
    x = np.zeros(mdp.n_states)
    x[live] = np.linalg.solve(np.eye(live.sum()) - P[np.ix_(live, live)], np.ones(live.sum()))
    assert expected_steps(mdp, pi) == pytest.approx(x[mdp.start])
    assert expected_steps(mdp, pi, start=grid.state_of[5, 5]) == pytest.approx(
        x[grid.state_of[5, 5]]
    )
    assert expected_steps(mdp, pi) == pytest.approx(37.0)  # the README's number


def test_visit_coverage():
    cells = np.array([True, True, True, False])
    visits = np.array([0, 3, 10, 99])
    assert visit_coverage(visits, cells) == pytest.approx(2 / 3)
    assert visit_coverage(visits, cells, at_least=5) == pytest.approx(1 / 3)
    runs = np.stack([visits, np.ones(4, dtype=int)])
    np.testing.assert_allclose(visit_coverage(runs, cells), [2 / 3, 1.0])
    with pytest.raises(ValueError, match="at_least"):
        visit_coverage(visits, cells, at_least=0)
    with pytest.raises(ValueError, match="cells"):
        visit_coverage(visits, cells[:3])
    with pytest.raises(ValueError, match="visits"):
        visit_coverage(-visits, cells)
    with pytest.raises(ValueError, match="at least one cell"):
        visit_coverage(visits, np.zeros(4, bool))


def test_old_import_paths_still_work():
    from mqteach import experiment, measures, metrics

    for name in ("expected_steps", "path_collisions"):
        assert getattr(experiment, name) is getattr(measures, name)
    for name in ("policy_agreement", "agreement_by_distance", "distance_to_path", "NEAR_FAR_BINS"):
        assert getattr(experiment, name) is getattr(metrics, name)
    from mqteach.claims import SETTLE_TOL, Claim

    assert experiment.SETTLE_TOL is SETTLE_TOL and experiment.Claim is Claim
