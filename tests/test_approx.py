"""Linear vector Q-learning (mqteach.learn.approx) and its feature maps (mqteach.learn.features)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mqteach
from mqteach.learn.approx import (
    MDPEnv,
    q_values,
    semi_gradient_update,
    step_size,
    train_linear,
    update_linear,
)
from mqteach.learn.features import RBF, OneHot, TileCoder, dense, tile_indices
from mqteach.model.sof import sof_of


# ------------------------------------------------------------- the update by hand
def _hand_case():
    W = np.zeros((2, 2, 3))
    W[0, 0] = [1.0, 0.0, 2.0]  # Q_path(x, 0) = 1 + 2 = 3 with phi = (1, 0, 1)
    W[0, 1] = [0.0, 1.0, -1.0]  # Q_safety(x, 0) = -1
    W[1, 0] = [0.0, 4.0, 0.0]  # at x' (phi' = (0, 1, 0)): Q(x', 1) = (4, -2)
    W[1, 1] = [0.0, -2.0, 0.0]  # and Q(x', 0) = (0, 1)
    return W, np.array([1.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0])


def test_update_by_hand_equal_weights():
    W, phi, phi2 = _hand_case()
    new, delta, a_star = semi_gradient_update(
        W, phi, 0, [-1.0, -0.5], phi2, (0.5, 0.5), 0.5, 0.9, rng=np.random.default_rng(0)
    )
    # SOF(Q(x', .)) = (0.5, 1.0): a* = 1; y = (-1 + 0.9 * 4, -0.5 + 0.9 * -2) = (2.6, -2.3)
    assert a_star == 1
    np.testing.assert_allclose(delta, [-0.4, -1.3], atol=1e-12)
    # beta = 0.5 / (phi . phi) = 0.25: the two active weights move by beta * delta
    np.testing.assert_allclose(new[0, 0], [0.9, 0.0, 1.9], atol=1e-12)
    np.testing.assert_allclose(new[0, 1], [-0.325, 1.0, -1.325], atol=1e-12)
    np.testing.assert_array_equal(new[1], W[1])  # only the action taken changes
    # so Q(x, 0) moves by exactly alpha delta, as the tabular update does
    np.testing.assert_allclose(new[0] @ phi, W[0] @ phi + 0.5 * delta, atol=1e-12)
    assert W[0, 0, 0] == 1.0  # the input is left alone


def test_update_by_hand_other_weights_and_terminal():
    W, phi, phi2 = _hand_case()
    rng = np.random.default_rng(0)
    # weights (0, 1): SOF(Q(x', .)) = (1, -2), a* = 0; y = (-1 + 0, -0.5 + 0.9) = (-1, 0.4)
    _, delta, a_star = semi_gradient_update(
        W, phi, 0, [-1.0, -0.5], phi2, (0, 1), 0.5, 0.9, rng=rng
    )
    assert a_star == 0
    np.testing.assert_allclose(delta, [-4.0, 1.4], atol=1e-12)
    # terminal: nothing bootstrapped, y = r, no rng needed
    new, delta, a_star = semi_gradient_update(
        W, phi, 0, [-1.0, -0.5], phi2, (0.5, 0.5), 0.5, 0.9, terminal=True
    )
    assert a_star == -1
    np.testing.assert_allclose(delta, [-4.0, 0.5], atol=1e-12)
    np.testing.assert_allclose(new[0, 0], [0.0, 0.0, 1.0], atol=1e-12)  # 0.25 * -4 = -1


def test_update_ties_are_random_and_reproducible():
    W = np.zeros((3, 2, 2))
    phi = np.array([1.0, 0.0])
    picks = [
        semi_gradient_update(
            W, phi, 0, [0, 0], phi, (1, 1), 0.5, 0.9, rng=np.random.default_rng(s)
        )[2]
        for s in range(60)
    ]
    assert set(picks) == {0, 1, 2}  # all three tied actions get picked
    again = [
        semi_gradient_update(
            W, phi, 0, [0, 0], phi, (1, 1), 0.5, 0.9, rng=np.random.default_rng(s)
        )[2]
        for s in range(60)
    ]
    assert picks == again


def test_step_size():
    assert step_size(0.5, np.ones(8)) == 0.5 / 8  # 8 active binary features
    assert step_size(0.3, np.array([0.0, 1.0, 0.0])) == 0.3
    assert step_size(1.0, np.array([0.5, 0.5])) == 2.0  # phi . phi = 0.5


def test_update_bad_input():
    W, phi, phi2 = _hand_case()
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="phi and phi_next must have shape"):
        semi_gradient_update(W, phi[:2], 0, [0, 0], phi2, (1, 1), 0.5, 0.9, rng=rng)
    with pytest.raises(ValueError, match="a must be an action"):
        semi_gradient_update(W, phi, 2, [0, 0], phi2, (1, 1), 0.5, 0.9, rng=rng)
    with pytest.raises(ValueError, match="alpha must be in"):
        semi_gradient_update(W, phi, 0, [0, 0], phi2, (1, 1), 0.0, 0.9, rng=rng)
    with pytest.raises(TypeError, match="rng must be a numpy Generator"):
        semi_gradient_update(W, phi, 0, [0, 0], phi2, (1, 1), 0.5, 0.9)
    with pytest.raises(ValueError, match="at least one non-zero feature"):
        semi_gradient_update(W, 0 * phi, 0, [0, 0], phi2, (1, 1), 0.5, 0.9, rng=rng)
    with pytest.raises(ValueError, match="finite"):
        semi_gradient_update(W, phi * np.nan, 0, [0, 0], phi2, (1, 1), 0.5, 0.9, rng=rng)


# --------------------------------------------- one-hot features: the tabular learner
@pytest.mark.parametrize("strategy", ["epsilon-greedy", "softmax", "adaptive-epsilon"])
def test_one_hot_reproduces_train_to_the_bit(strategy):
    grid = mqteach.model.maps.windy_gridworld()
    n = grid.n_states
    got = train_linear(
        grid,
        OneHot(n),
        weights=(0.7, 0.3),
        strategy=strategy,
        episodes=40,
        alpha=0.5,
        gamma=0.9,
        seed=3,
        max_steps=300,
    )
    want = mqteach.train(
        grid,
        weights=(0.7, 0.3),
        strategy=strategy,
        episodes=40,
        alpha=0.5,
        gamma=0.9,
        seed=3,
        max_steps=300,
    )
    np.testing.assert_array_equal(got.W.transpose(2, 0, 1), want.Q)  # Q[s, a, o] = W[a, o, s]
    np.testing.assert_array_equal(got.steps, want.steps)
    np.testing.assert_array_equal(got.returns, want.returns)
    np.testing.assert_array_equal(got.collisions, want.collisions)


def test_one_hot_reproduces_update_table_with_a_random_start():
    # A random MOMDP with a start distribution and a terminal state, m = 3.
    rng = np.random.default_rng(11)
    S, A, m = 6, 3, 3
    P = rng.random((S, A, S))
    P /= P.sum(axis=2, keepdims=True)
    R = rng.normal(size=(S, A, m))
    terminal = np.zeros(S, dtype=bool)
    terminal[-1] = True
    start = np.r_[rng.random(S - 1), 0.0]
    mdp = mqteach.MOMDP(P, R, terminal, start / start.sum())
    kw = dict(
        weights=(0.2, 0.3, 0.5),
        strategy="epsilon-greedy",
        episodes=25,
        alpha=0.3,
        gamma=0.8,
        seed=5,
        max_steps=50,
    )
    got = train_linear(mdp, OneHot(S), **kw)
    want = mqteach.train(mdp, **kw)
    np.testing.assert_array_equal(got.W.transpose(2, 0, 1), want.Q)
    np.testing.assert_array_equal(got.steps, want.steps)


def test_update_linear_is_update_table_step_by_step():
    from mqteach.learn.td import update_table

    rng = np.random.default_rng(2)
    S, A, m = 5, 4, 2
    Q = rng.normal(size=(S, A, m))
    W = Q.transpose(1, 2, 0).copy()
    w = np.array([0.25, 0.75])
    one = np.ones(1)
    key1 = key2 = np.uint64(99)
    for _ in range(200):
        s, a, s2 = int(rng.integers(S)), int(rng.integers(A)), int(rng.integers(S))
        r, terminal = rng.normal(size=m), bool(rng.random() < 0.2)
        V = np.zeros((S, A))
        for i in range(S):
            for j in range(A):
                V[i, j] = sof_of(Q[i, j], w)
        with np.errstate(over="ignore"):
            a1, key1 = update_table(Q, V, w, s, a, r, s2, terminal, 0.4, 0.9, key1)
            a2, _, key2 = update_linear(W, w, [s], one, a, r, [s2], one, terminal, 0.4, 0.9, key2)
        assert a1 == a2 and key1 == key2
        np.testing.assert_array_equal(W.transpose(2, 0, 1), Q)


# ---------------------------------------------------------------- the learner
def _drift_env(seed=0, strength=1.0):
    from mqteach.driftworld.kinematic import KinematicDrift
    from mqteach.model.continuous import ContinuousWorld

    world = ContinuousWorld.from_grid(mqteach.model.maps.wei_ni_2019())
    return world, KinematicDrift(world, "double-gyre", strength, seed=seed, pool=2)


def test_same_seed_same_weights_in_the_drift_model():
    world, env = _drift_env()
    tiles = TileCoder.of_world(world)
    one = train_linear(env, tiles, episodes=6, alpha=0.3, seed=4, max_steps=40)
    two = train_linear(env, tiles, episodes=6, alpha=0.3, seed=4, max_steps=40)
    other = train_linear(env, tiles, episodes=6, alpha=0.3, seed=5, max_steps=40)
    np.testing.assert_array_equal(one.W, two.W)
    np.testing.assert_array_equal(one.steps, two.steps)
    assert not np.array_equal(one.W, other.W)
    assert one.W.shape == (8, 2, tiles.n_features)
    assert one.steps.sum() > 6 and np.all(one.steps <= 40)


def test_train_linear_bad_input():
    grid = mqteach.model.maps.windy_gridworld()
    feats = OneHot(grid.n_states)
    with pytest.raises(ValueError, match="roulette"):
        train_linear(grid, feats, strategy="roulette")
    with pytest.raises(ValueError, match="alpha must be in"):
        train_linear(grid, feats, alpha=1.5)
    with pytest.raises(ValueError, match="episodes"):
        train_linear(grid, feats, episodes=0)
    with pytest.raises(TypeError, match="features must be a feature map"):
        train_linear(grid, lambda s: s)
    with pytest.raises(TypeError, match="env must be"):
        train_linear(object(), feats)
    with pytest.raises(ValueError, match="initial_weights must have shape"):
        train_linear(grid, feats, initial_weights=np.zeros((1, 2, 3)))


class TwoStates:
    """Sutton and Barto's w-to-2w example (section 11.2): phi = 1, 2, then terminal."""

    n_features = 1

    def __call__(self, s):
        return [0], np.array([(1.0, 2.0, 0.0)[s]])


def _two_states():
    P = np.zeros((3, 1, 3))
    P[0, 0, 1] = P[1, 0, 2] = P[2, 0, 2] = 1.0
    return mqteach.MOMDP(P, np.zeros((3, 1, 2)), np.array([False, False, True]), 0)


def test_the_deadly_triad_diverges_and_is_reported():
    kw = dict(strategy="greedy", alpha=0.5, gamma=0.95, seed=0, initial_weights=np.ones((1, 2, 1)))
    # updates at x1 only: w <- w + 0.5 (0.95 * 2w - w) = 1.45 w, per update
    cut = train_linear(_two_states(), TwoStates(), episodes=20, max_steps=1, **kw)
    w = 1.0
    for _ in range(20):
        w += 0.5 * (0.95 * 2 * w - w)
    np.testing.assert_allclose(cut.W[0, :, 0], [w, w], rtol=1e-12)
    assert w == pytest.approx(1.45**20)
    # whole episodes: then also at x2, beta = 0.5 / 4: w <- w - 0.125 * 2w * 2, 0.725 w in all
    whole = train_linear(_two_states(), TwoStates(), episodes=20, max_steps=2, **kw)
    np.testing.assert_allclose(whole.W[0, :, 0], [0.725**20] * 2, rtol=1e-9)
    with pytest.raises(ValueError, match="diverged in episode .* alpha = 0.5: .*deadly triad"):
        train_linear(_two_states(), TwoStates(), episodes=5000, max_steps=1, **kw)


# ---------------------------------------------------------------- feature maps
def test_tile_coder_active_count_is_constant_and_blocks_are_disjoint():
    tc = TileCoder(20.0, 20.0, tile=4.0, tilings=8)
    assert tc.tiles == 6 and tc.n_features == 8 * 36 and tc.n_active == 8
    rng = np.random.default_rng(0)
    for x, y in rng.uniform(0, 20, size=(500, 2)):
        idx = tc.indices(x, y)
        assert idx.shape == (8,)
        # tiling k's feature lies in block k: all distinct, all in range
        np.testing.assert_array_equal(idx // 36, np.arange(8))
        phi = dense(tc, x, y)
        assert phi.sum() == 8 and set(np.unique(phi)) == {0.0, 1.0}


def test_tile_coder_edges_and_borders():
    tc = TileCoder(20.0, 20.0, tile=4.0, tilings=8)
    # tiling 0 has edges at multiples of 4: a position on an edge is in the tile it starts
    assert tc.indices(4.0, 0.0)[0] == 1 and tc.indices(3.999, 0.0)[0] == 0
    assert tc.indices(0.0, 8.0)[0] == 2 * 6
    # tiling 1 is shifted by 1/8 tile (0.5 m) in x and 3/8 tile (1.5 m) in y
    assert tc.indices(3.5, 0.0)[1] == 36 + 1 and tc.indices(3.4999, 0.0)[1] == 36
    assert tc.indices(0.0, 2.5)[1] == 36 + 6 and tc.indices(0.0, 2.4999)[1] == 36
    # the far border stays inside every tiling; beyond it is clipped onto it
    far = tc.indices(20.0, 20.0)  # column and row 5 (of 0-5) in every tiling
    np.testing.assert_array_equal(far, [k * 36 + 5 * 6 + 5 for k in range(8)])
    np.testing.assert_array_equal(tc.indices(25.0, 30.0), far)
    np.testing.assert_array_equal(tc.indices(-1.0, -3.0), tc.indices(0.0, 0.0))
    assert tile_indices(0.0, 0.0, 4.0, 6, 8) == [k * 36 for k in range(8)]


def test_tile_coder_generalises_locally():
    tc = TileCoder(20.0, 20.0, tile=4.0, tilings=8)
    shared = lambda a, b: len(set(tc.indices(*a)) & set(tc.indices(*b)))  # noqa: E731
    assert shared((5.0, 5.0), (5.0, 5.0)) == 8
    assert 0 < shared((5.0, 5.0), (6.0, 5.0)) < 8
    assert shared((5.0, 5.0), (15.0, 5.0)) == 0  # farther apart than a tile: nothing shared


def test_tile_coder_bad_input():
    with pytest.raises(ValueError, match="tile"):
        TileCoder(20, 20, tile=0.0)
    with pytest.raises(ValueError, match="tilings"):
        TileCoder(20, 20, tilings=0)
    with pytest.raises(TypeError, match="tilings"):
        TileCoder(20, 20, tilings=2.5)
    with pytest.raises(ValueError, match="finite"):
        TileCoder(20, 20).indices(math.nan, 1.0)


def test_rbf_is_normalised_and_peaks_at_the_nearest_centre():
    rbf = RBF(20.0, 10.0, spacing=2.0)
    assert rbf.n_features == 10 * 5
    rng = np.random.default_rng(1)
    for x, y in rng.uniform(0, 10, size=(200, 2)):
        phi = rbf.values(x, y)
        assert phi.shape == (50,) and np.all(phi > 0)
        assert abs(phi.sum() - 1.0) < 1e-12
        nearest = np.argmin(np.hypot(*(rbf.centres - (x, y)).T))
        assert np.argmax(phi) == nearest
    # far outside the box the sum still does not vanish
    assert abs(rbf.values(1e4, -1e4).sum() - 1.0) < 1e-12
    # on a centre, symmetric neighbours get equal weight
    phi = rbf.values(*rbf.centres[12])
    assert phi[11] == pytest.approx(phi[13]) and phi[2] == pytest.approx(phi[22])
    with pytest.raises(ValueError, match="spacing"):
        RBF(20, 10, spacing=-1)


def test_one_hot():
    oh = OneHot(5)
    np.testing.assert_array_equal(dense(oh, 3), [0, 0, 0, 1, 0])
    with pytest.raises(ValueError, match=r"s must be in \[0, 5\)"):
        oh(5)
    with pytest.raises(TypeError, match="s must be a state number"):
        oh(1.0)


def test_q_values_sparse_is_dense():
    rng = np.random.default_rng(3)
    W = rng.normal(size=(8, 2, 288))
    tc = TileCoder(20.0, 20.0)
    index, value = tc(7.3, 11.1)
    np.testing.assert_allclose(q_values(W, index, value), W @ dense(tc, 7.3, 11.1), atol=1e-12)


def test_mdp_env_draws_as_the_kernel():
    env = MDPEnv(mqteach.model.maps.windy_gridworld())
    with np.errstate(over="ignore"):
        s, key = env.reset(np.uint64(1))
        assert s == env.mdp.start and key == np.uint64(1)  # a fixed start draws nothing
        s2, r, terminal, collided, key2 = env.step(s, 0, key)
    assert key2 != key and r.shape == (2,) and not terminal


def test_exported_lazily():
    import subprocess
    import sys

    code = (
        "import sys, mqteach\n"
        "print(sorted(m for m in ('mqteach.learn.approx', 'mqteach.learn.features') if m in sys.modules))\n"
        "assert mqteach.train_linear is mqteach.learn.approx.train_linear\n"
        "assert mqteach.learn.features.TileCoder and 'train_linear' in mqteach.__all__\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_lineup_and_cli_know_the_linear_policy():
    import argparse

    from mqteach.driftworld.approximate_policy import ApproximatePolicy
    from mqteach.driftworld.cli import add_arguments
    from mqteach.driftworld.evaluate import evaluate
    from mqteach.driftworld.lineup import Lineup
    from mqteach.model.continuous import ContinuousWorld

    world = ContinuousWorld.from_grid(mqteach.model.maps.wei_ni_2019())
    lineup = Lineup(
        world, "double-gyre", include=("linear-q",), training_seeds=(0, 1), approx_episodes=3
    )
    ctrls = lineup(1.0)
    assert sorted(ctrls) == ["linear-q (seed 0)", "linear-q (seed 1)"]
    assert all(isinstance(c, ApproximatePolicy) for c in ctrls.values())
    assert len(lineup.trained[("linear-q", 1.0, 0)].steps) == 3
    rows = evaluate(world, ctrls, "double-gyre", 1.0, seeds=1, time_limit=2.0, progress=False)
    assert [r["controller"] for r in rows] == ["linear-q (seed 0)", "linear-q (seed 1)"]
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    assert parser.parse_args(["--controllers", "linear-q", "optimal"]).controllers == [
        "linear-q",
        "optimal",
    ]


def test_approximate_policy_and_kinematic_model_bad_input():
    from mqteach.driftworld.approximate_policy import ApproximatePolicy
    from mqteach.driftworld.kinematic import KinematicDrift
    from mqteach.model.continuous import ContinuousWorld

    world = ContinuousWorld.from_grid(mqteach.model.maps.wei_ni_2019())
    tiles = TileCoder.of_world(world)
    with pytest.raises(ValueError, match=r"W must have shape \(8, m, 288\)"):
        ApproximatePolicy(np.zeros((4, 2, 288)), tiles, (0.5, 0.5))
    with pytest.raises(ValueError, match="pool must be an integer >= 1"):
        KinematicDrift(world, pool=0)
    with pytest.raises(ValueError, match="anywhere"):
        KinematicDrift(world, anywhere=1.5)
    with pytest.raises(ValueError, match="substep must be > 0"):
        KinematicDrift(world, substep=0.0)


def test_kinematic_model_moves_collides_and_arrives():
    from mqteach.driftworld.kinematic import KinematicDrift
    from mqteach.model.continuous import ContinuousWorld

    world = ContinuousWorld.from_grid(mqteach.model.maps.wei_ni_2019())
    env = KinematicDrift(world, "uniform", 0.0, pool=1, anywhere=0.0)
    with np.errstate(over="ignore"):
        state = (5.5, 5.5, 0.0, 0)
        if world.is_free(5.5, 6.5, 0.3) and world.is_free(5.5, 5.5, 0.3):
            s2, r, terminal, collided, _ = env.step(state, 2, np.uint64(0))  # down, 1 s
            assert s2[:3] == pytest.approx((5.5, 6.5, 1.0)) and not collided
            assert r[0] == -1.0 and r[1] == pytest.approx(-float(world.danger(5.5, 6.5)), abs=0.1)
        s2, r, terminal, collided, _ = env.step((0.5, 0.5, 0.0, 0), 0, np.uint64(0))  # up: the wall
        assert collided and s2[:2] == (0.5, 0.5) and r[1] <= -world.grid.collision_penalty
        gx, gy = world.goal
        s2, r, terminal, collided, _ = env.step((gx - 0.9, gy, 0.0, 0), 1, np.uint64(0))  # right
        assert terminal and math.hypot(s2[0] - gx, s2[1] - gy) <= world.goal_radius
        diagonal = env.step((5.5, 5.5, 0.0, 0), 5, np.uint64(0))
    assert diagonal[1][0] == pytest.approx(-math.sqrt(2))  # a diagonal move pays sqrt 2
    assert diagonal[0][2] == pytest.approx(math.sqrt(2))  # and takes sqrt 2 s
