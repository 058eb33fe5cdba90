import numpy as np
import pytest

from mqteach import MOMDP, maps, pareto_front, value_iteration
from mqteach.pareto import corner_weights


def bandit(points: np.ndarray) -> MOMDP:
    """One decision: action k ends the episode with vector reward points[k]."""
    K, m = points.shape
    P = np.zeros((2, K, 2))
    P[:, :, 1] = 1.0
    R = np.zeros((2, K, m))
    R[0] = points
    return MOMDP(P, R, np.array([False, True]), 0)


def weights_grid(m, n, rng):
    return rng.dirichlet(np.ones(m), size=n)


@pytest.mark.parametrize("m, seed", [(2, 0), (2, 1), (2, 2), (3, 0), (3, 1)])
def test_ccs_of_a_bandit_is_exactly_the_set_of_maximisers(m, seed):
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(12, m))
    front = pareto_front(bandit(points), gamma=0.9)
    # Every returned value is one of the points, and optimal at its own weight.
    for v, w in zip(front.values, front.weights):
        assert np.min(np.abs(points - v).sum(axis=1)) < 1e-9
        assert w @ v >= (points @ w).max() - 1e-9
    # Coverage: for many random weights, the front is as good as the best point.
    W = np.vstack([weights_grid(m, 4000, rng), np.eye(m)])
    np.testing.assert_allclose((front.values @ W.T).max(axis=0), (points @ W.T).max(axis=0))
    # Minimality: every returned point is the best for some sampled weight.
    best = set(np.argmax(front.values @ W.T, axis=0))
    assert best == set(range(len(front)))


def test_front_on_a_hand_mdp_is_one_point():
    from test_dp import hand_mdp

    front = pareto_front(hand_mdp(), gamma=0.9)
    np.testing.assert_allclose(front.values, [[-20 / 11, 0.0]], atol=1e-12)


def test_front_on_the_default_map():
    mdp = maps.wei_ni_2019().to_mdp()
    front = pareto_front(mdp)
    assert len(front) >= 3
    # Sorted by path objective and a strict trade-off: better path, worse safety.
    assert np.all(np.diff(front.values[:, 0]) > 0)
    assert np.all(np.diff(front.values[:, 1]) < 0)
    for v, w, pi in zip(front.values, front.weights, front.policies):
        sol = value_iteration(mdp, w)
        np.testing.assert_allclose(w @ sol.start_value(mdp), w @ v, atol=1e-9)
        assert sol.optimal_actions[np.arange(mdp.n_states), pi].all()
    # No weight on a fine sweep beats the front.
    for t in np.linspace(0, 1, 41):
        w = np.array([1 - t, t])
        assert w @ value_iteration(mdp, w).start_value(mdp) <= (front.values @ w).max() + 1e-9


def test_corner_weights_of_two_points():
    values = np.array([[0.0, 1.0], [1.0, 0.0]])
    corners = corner_weights(values, 2)
    assert any(np.allclose(c, [0.5, 0.5]) for c in corners)
    assert len(corners) == 3


def test_weight_intervals_partition_the_weights_and_match_best_for():
    front = pareto_front(maps.wei_ni_2019().to_mdp())
    iv = front.weight_intervals()
    assert iv[0, 1] == 1.0 and iv[-1, 0] == 0.0
    np.testing.assert_allclose(iv[1:, 1], iv[:-1, 0])  # contiguous, no gaps
    assert np.all(iv[:, 0] < iv[:, 1])
    for i, (lo, hi) in enumerate(iv):
        mid = 0.5 * (lo + hi)
        assert front.best_for((1 - mid, mid)) == i
        # at an edge both neighbours are worth the same
        if i + 1 < len(iv):
            w = np.array([1 - lo, lo])
            assert w @ front.values[i] == pytest.approx(w @ front.values[i + 1])
