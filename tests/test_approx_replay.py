"""Experience replay (mqteach.learn.replay), concatenated features, and the drift world's
linear learner as the library trains it: the sliding kinematic model and the holding
controller (mqteach.driftworld.approximate)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mqteach
from mqteach.learn.approx import train_linear
from mqteach.learn.features import Concat, OneHot, TileCoder, dense
from mqteach.learn.replay import Replay, ReplayBuffer, replay_sweep


def _buffer(transitions, d, m=2):
    buf = ReplayBuffer(1, m, capacity=2)  # grows by doubling past 2
    for s, a, r, s2, terminal in transitions:
        buf.add([s], [1.0], a, np.asarray(r, float), [s2], [1.0], terminal)
    return buf


def test_a_sweep_over_one_hot_features_is_the_mean_target():
    # 3 states one-hot, 2 actions; W[a, o, s] = Q_o(s, a)
    W = np.zeros((2, 2, 3))
    W[:, :, 2] = [[4.0, -2.0], [1.0, 0.0]]  # Q(2, 0) = (4, -2), Q(2, 1) = (1, 0): SOF 1 vs 0.5
    trans = [
        (0, 1, [-1.0, 0.0], 2, False),  # y = (-1, 0) + 0.9 (4, -2) = (2.6, -1.8)
        (0, 1, [-1.0, -3.0], 1, False),  # Q(1, .) = 0 (ties: action 0): y = (-1, -3)
        (1, 0, [-1.0, -1.0], 2, True),  # terminal: y = r
    ]
    buf = _buffer(trans, 3)
    assert buf.n == 3 and len(buf.action) == 4  # doubled once
    delta = replay_sweep(W, np.array([0.5, 0.5]), buf, alpha=1.0, gamma=0.9)
    np.testing.assert_allclose(delta, [[2.6, -1.8], [-1.0, -3.0], [-1.0, -1.0]], atol=1e-12)
    # alpha = 1: Q(0, 1) becomes the mean of its two targets, Q(1, 0) its one target
    np.testing.assert_allclose(W[1, :, 0], [0.8, -2.4], atol=1e-12)
    np.testing.assert_allclose(W[0, :, 1], [-1.0, -1.0], atol=1e-12)
    # nothing else moved: no transition updates (2, .), (0, 0) or (1, 1)
    np.testing.assert_array_equal(W[:, :, 2], [[4.0, -2.0], [1.0, 0.0]])
    assert W[0, :, 0].tolist() == [0.0, 0.0] and W[1, :, 1].tolist() == [0.0, 0.0]
    # alpha = 0.5: half way to the mean, from the new weights (targets held in a sweep)
    W2 = W.copy()
    replay_sweep(W2, np.array([0.5, 0.5]), buf, alpha=0.5, gamma=0.9)
    np.testing.assert_allclose(W2[1, :, 0], [0.8, -2.4], atol=1e-12)  # already the mean


def test_a_sweep_over_overlapping_features_moves_by_the_mean_semi_gradient():
    W = np.zeros((1, 1, 2))
    buf = ReplayBuffer(2, 1)
    # phi = (1, 1) twice, terminal rewards 2 and 4: delta 2 and 4, phi . phi = 2
    buf.add([0, 1], [1.0, 1.0], 0, np.array([2.0]), [0, 1], [1.0, 1.0], True)
    buf.add([0, 1], [1.0, 1.0], 0, np.array([4.0]), [0, 1], [1.0, 1.0], True)
    replay_sweep(W, np.array([1.0]), buf, alpha=1.0, gamma=0.9)
    # n_0,i = 2 transitions x phi . phi 2 = 4; W_i += (2 + 4) / 4 = 1.5: Q = 3, the mean
    np.testing.assert_allclose(W[0, 0], [1.5, 1.5])


def _sweep_per_transition(W, w, transitions, alpha, gamma):
    """An independent reference: every Q of the sweep computed transition by transition."""
    A, m, d = W.shape
    visits = np.zeros((A, d))
    for index, value, a, _, _, _, _ in transitions:
        np.add.at(visits[a], index, value * (value @ value))
    old, g = W.copy(), np.zeros_like(W)
    deltas = []
    for index, value, a, r, index2, value2, terminal in transitions:
        q = old[a][:, index] @ value
        if terminal:
            q_star = np.zeros(m)
        else:
            q2 = old[:, :, index2] @ value2  # (A, m)
            q_star = q2[int(np.argmax(q2 @ w))]  # ties: the lowest action
        delta = r + gamma * q_star - q
        np.add.at(g[a], (slice(None), index), delta[:, None] * value)
        deltas.append(delta)
    W += np.where(visits > 0, alpha / np.where(visits > 0, visits, 1.0), 0.0)[:, None, :] * g
    return np.array(deltas)


def test_a_sweep_computes_each_distinct_state_once_and_matches_the_per_transition_sweep():
    """The buffer keeps each distinct phi(x') and (phi(x), a) once (as a training run
    revisits its raster squares); the sweep over them is the sweep over every transition."""
    gen = np.random.default_rng(5)
    A, m, d, k = 3, 2, 12, 3
    states = [
        (np.sort(gen.choice(d, k, replace=False)), gen.uniform(0.2, 1.5, k)) for _ in range(6)
    ]
    buf, transitions = ReplayBuffer(k, m, capacity=2), []
    for _ in range(40):
        (i1, v1), (i2, v2) = (states[j] for j in gen.integers(0, len(states), 2))
        t = (i1, v1, int(gen.integers(A)), gen.normal(size=m), i2, v2, bool(gen.random() < 0.2))
        buf.add(*t)
        transitions.append(t)
    assert buf.n == 40 and buf.n_states <= 6 and buf.n_pairs <= 18
    assert {tuple(buf.states_index[s]) for s in buf.state2[:40]} <= {tuple(i) for i, _ in states}
    W = gen.normal(size=(A, m, d))
    w = np.array([0.3, 0.7])
    want = W.copy()
    expected = _sweep_per_transition(want, w, transitions, 0.7, 0.9)
    delta = replay_sweep(W, w, buf, 0.7, 0.9)
    np.testing.assert_allclose(delta, expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(W, want, rtol=0, atol=1e-12)


def test_replay_and_buffer_bad_input():
    with pytest.raises(ValueError, match="every must be"):
        Replay(every=0)
    with pytest.raises(ValueError, match="alpha must be in"):
        Replay(alpha=0.0)
    with pytest.raises(ValueError, match="alpha"):
        Replay(alpha=1.5)
    buf = ReplayBuffer(2, 2)
    with pytest.raises(ValueError, match="2 active features"):
        buf.add([0], [1.0], 0, np.zeros(2), [0, 1], [1.0, 1.0], False)
    grid = mqteach.model.maps.windy_gridworld()
    with pytest.raises(TypeError, match="replay must be a mqteach.learn.replay.Replay"):
        train_linear(grid, OneHot(grid.n_states), episodes=2, replay=(10, 10, 0.7))


def test_train_linear_with_replay_is_reproducible_and_differs_from_without():
    grid = mqteach.model.maps.windy_gridworld()
    feats = OneHot(grid.n_states)
    kw = dict(episodes=20, alpha=0.5, seed=3, max_steps=200)
    one = train_linear(grid, feats, replay=Replay(every=5, sweeps=3, alpha=0.7), **kw)
    two = train_linear(grid, feats, replay=Replay(every=5, sweeps=3, alpha=0.7), **kw)
    plain = train_linear(grid, feats, **kw)
    np.testing.assert_array_equal(one.W, two.W)
    np.testing.assert_array_equal(one.steps, two.steps)
    assert not np.array_equal(one.W, plain.W)
    # the first 5 episodes are the same (replay starts after episode 5)
    np.testing.assert_array_equal(one.steps[:5], plain.steps[:5])
    assert not np.array_equal(one.steps[5:], plain.steps[5:])


def test_concat_offsets_and_active_count():
    a, b = TileCoder(20.0, 20.0, 1.0, 1), TileCoder(20.0, 20.0, 4.0, 8)
    both = Concat(a, b)
    assert both.n_features == a.n_features + b.n_features == 441 + 288
    assert both.n_active == 9 and both.offsets == [0, 441]
    index, value = both(7.3, 11.1)
    assert index[0] == 11 * 21 + 7 and np.all(index[1:] >= 441) and value.tolist() == [1.0] * 9
    np.testing.assert_array_equal(
        dense(both, 7.3, 11.1), np.concatenate([dense(a, 7.3, 11.1), dense(b, 7.3, 11.1)])
    )
    with pytest.raises(ValueError, match="at least one"):
        Concat()
    with pytest.raises(TypeError, match="n_features"):
        Concat(a, lambda x, y: x)


# ------------------------------------------------------ the drift world's learner
def _world():
    from mqteach.model.continuous import ContinuousWorld

    return ContinuousWorld.from_grid(mqteach.model.maps.wei_ni_2019())


def test_kinematic_model_slides_along_a_wall():
    from mqteach.driftworld.kinematic import KinematicDrift

    world = _world()
    env = KinematicDrift(world, "uniform", 0.0, pool=1, anywhere=0.0)
    with np.errstate(over="ignore"):
        # up-left (drow, dcol) = (-1, -1) from 0.5 m off the left border, still water: the
        # disc (radius 0.3) meets the wall after one substep and slides up the rest of
        # the move (sqrt 2 s at 1/sqrt 2 m/s upward: 1 m), as the pymunk disc slides
        a = [tuple(m) for m in mqteach.model.actions.MOVES_8].index((-1, -1))
        s2, r, terminal, collided, _ = env.step((0.5, 5.5, 0.0, 0), a, np.uint64(0))
    assert collided and not terminal
    assert s2[1] == pytest.approx(4.5, abs=1e-9)  # the move stopped at the wall gave 5.33
    assert 0.3 < s2[0] < 0.35 and s2[2] == pytest.approx(math.sqrt(2))
    assert r[1] <= -world.grid.collision_penalty


def test_the_controller_holds_a_decision_for_its_move():
    from mqteach.driftworld.approximate_policy import ApproximatePolicy
    from mqteach.driftworld.robot import Robot

    world = _world()
    cells = TileCoder.of_world(world, tile=1.0, tilings=1)
    W = np.zeros((8, 2, cells.n_features))
    moves = [tuple(m) for m in mqteach.model.actions.MOVES_8]
    east, west = moves.index((0, 1)), moves.index((0, -1))
    W[east, :, 5 * cells.tiles + 5] = 1.0  # cell (row 5, col 5): east is best
    W[west, :, 5 * cells.tiles + 6] = 1.0  # cell (5, 6): west is best
    rng = np.random.default_rng(0)
    for hold in (True, False):
        pol = ApproximatePolicy(W, cells, (0.5, 0.5), hold=hold)
        pol.reset(world, Robot(), rng)
        assert pol.desired_velocity(5.9, 5.5, 0.0) == pytest.approx((1.0, 0.0))
        # 0.2 s later, across the boundary, where west is greedy
        expected = (1.0, 0.0) if hold else (-1.0, 0.0)
        assert pol.desired_velocity(6.1, 5.5, 0.2) == pytest.approx(expected)
        # after the move's 1 s the held decision is taken again, here: west
        assert pol.desired_velocity(6.1, 5.5, 1.0) == pytest.approx((-1.0, 0.0))
    with pytest.raises(TypeError, match="hold must be True or False"):
        ApproximatePolicy(W, cells, (0.5, 0.5), hold=1)


def test_kinematic_model_ends_in_the_goal_cell():
    from mqteach.driftworld.kinematic import KinematicDrift

    world = _world()
    env = KinematicDrift(world, "uniform", 0.0, pool=1, anywhere=0.0)
    right = [tuple(m) for m in mqteach.model.actions.MOVES_8].index((0, 1))
    with np.errstate(over="ignore"):
        # one cell east into the goal cell (19, 19), landing 0.64 m from the goal: outside
        # the goal radius (0.5 m), which alone was terminal until this release
        s2, r, terminal, collided, _ = env.step((18.05, 19.05, 0.0, 0), right, np.uint64(0))
    assert world.to_cell(s2[0], s2[1]) == world.grid.goal and not collided
    assert math.hypot(s2[0] - world.goal[0], s2[1] - world.goal[1]) > world.goal_radius
    assert terminal and r[0] == -1.0
    # no exploring start lies in the goal cell
    assert all(world.to_cell(x, y) != world.grid.goal for x, y in env._anywhere)


def test_the_aiming_controller_flies_at_the_target_cells_centre():
    from mqteach.driftworld.approximate_policy import ApproximatePolicy
    from mqteach.driftworld.robot import Robot

    world = _world()
    cells = TileCoder.of_world(world, tile=1.0, tilings=1)
    W = np.zeros((8, 2, cells.n_features))
    moves = [tuple(m) for m in mqteach.model.actions.MOVES_8]
    east = moves.index((0, 1))
    W[east, :, 5 * cells.tiles + 5] = 1.0  # cell (row 5, col 5): east is best, aimed at (6.5, 5.5)
    heading = ApproximatePolicy(W, cells, (0.5, 0.5))
    aim = ApproximatePolicy(W, cells, (0.5, 0.5), steer="aim")
    assert heading.steer == "heading" and aim.steer == "aim"
    rng = np.random.default_rng(0)
    heading.reset(world, Robot(), rng)
    aim.reset(world, Robot(), rng)
    # 0.3 m below the row's centre line: the heading flies east, the aim climbs back to it
    assert heading.desired_velocity(5.1, 5.8, 0.0) == pytest.approx((1.0, 0.0))
    assert aim.desired_velocity(5.1, 5.8, 0.0) == pytest.approx(
        np.array([1.4, -0.3]) / np.hypot(1.4, 0.3)
    )
    # re-aimed at the same target during the held move, from wherever the robot is
    assert aim.desired_velocity(6.0, 5.0, 0.5) == pytest.approx(
        np.array([0.5, 0.5]) / np.hypot(0.5, 0.5)
    )
    # at the target itself: the move's heading
    assert aim.desired_velocity(6.5, 5.5, 0.9) == pytest.approx((1.0, 0.0))
    with pytest.raises(ValueError, match=r"steer must be one of \('heading', 'aim'\), got 'cell'"):
        ApproximatePolicy(W, cells, (0.5, 0.5), steer="cell")


def test_steering_aims_only_where_the_current_is_slower_than_the_robot():
    from mqteach.driftworld.approximate import train_approximate
    from mqteach.driftworld.approximate_policy import steering
    from mqteach.driftworld.lineup import Lineup
    from mqteach.driftworld.robot import Robot

    robot = Robot()  # top speed 1 m/s
    assert [steering(s, robot) for s in (0.0, 0.5, 0.99, 1.0, 2.0, 3.0)] == [
        "aim", "aim", "aim", "heading", "heading", "heading",
    ]  # fmt: skip
    assert steering(1.5, Robot(max_thrust=4.0)) == "aim"  # top speed 2 m/s
    with pytest.raises(ValueError, match="strength"):
        steering(-1.0, robot)
    world = _world()
    for strength, steer in ((0.0, "aim"), (3.0, "heading")):
        _, ctrl = train_approximate(world, "double-gyre", strength, seed=0, episodes=2)
        assert ctrl.steer == steer
    _, ctrl = train_approximate(world, "double-gyre", 0.0, seed=0, episodes=2, steer="heading")
    assert ctrl.steer == "heading"
    with pytest.raises(ValueError, match="steer must be None or one of"):
        train_approximate(world, "double-gyre", 0.0, episodes=2, steer="straight")
    with pytest.raises(ValueError, match="steer must be None or one of"):
        Lineup(world, include=("linear-q",), steer="straight")
    lineup = Lineup(world, include=("linear-q",), approx_episodes=2)
    assert lineup(0.0)["linear-q"].steer == "aim" and lineup(3.0)["linear-q"].steer == "heading"
    forced = Lineup(world, include=("linear-q",), approx_episodes=2, steer="heading")
    assert forced(0.0)["linear-q"].steer == "heading"


def _episode(xs, ys, success=False, collisions=0, contact=0.0, dt=1.0):
    from mqteach.driftworld.simulate import Episode

    n = len(xs)
    metrics = {"success": success, "collisions": collisions, "contact_time": contact}
    return Episode("test", np.arange(n) * dt, np.column_stack([xs, ys]), np.zeros((n - 1, 2)),
                   np.zeros(n, dtype=np.int64), metrics)  # fmt: skip


def test_failures_are_classified_by_their_last_seconds():
    from benchmarks.approximate_failures import classify

    world = _world()  # goal (19.5, 19.5)
    t = np.arange(91.0)
    # shuttle: 60 s out to (10.5, 10.5), then 30 s between x = 10.5 and 11.5
    xs = np.where(t <= 60, 0.5 + t / 6, 10.5 + (t % 2))
    ys = np.where(t <= 60, 0.5 + t / 6, 10.5)
    f = classify(_episode(xs, ys, collisions=3, contact=9.0), world)
    assert f["kind"] == "shuttle" and f["collisions"] == 3 and f["contact_share"] == 0.1
    assert f["final_distance"] == pytest.approx(math.hypot(9.0, 9.0))
    # swept back: up to (19.5, 16.5) at 45 s (3 m from the goal), then carried south to y = 1.5
    xs = np.where(t <= 45, 0.5 + 19 * t / 45, 19.5)
    ys = np.where(t <= 45, 0.5 + 16 * t / 45, 16.5 - (t - 45) / 3)
    f = classify(_episode(xs, ys), world)
    assert f["kind"] == "swept back" and f["closest"] == pytest.approx(3.0)
    assert f["closest_at"] == 45.0 and f["final_distance"] == pytest.approx(18.0)
    # short: straight at the goal, too slowly (0.1 m/s along the diagonal)
    xs = ys = 0.5 + 0.1 * t / math.sqrt(2)
    f = classify(_episode(xs, ys), world)
    assert f["kind"] == "short" and f["closest_at"] == 90.0
    assert f["final_distance"] == pytest.approx(19 * math.sqrt(2) - 9.0)
    with pytest.raises(ValueError, match="failed episode"):
        classify(_episode(xs, ys, success=True), world)


def test_failures_sum_the_classified_episodes_per_controller():
    from benchmarks.approximate_failures import failures
    from mqteach.driftworld.lineup import Lineup

    world = _world()
    # a linear policy trained for 3 episodes fails at 3 m/s; the DP policy arrives
    lineup = Lineup(
        world, include=("linear-q", "optimal"), approx_episodes=3, training_seeds=[0, 1]
    )
    rows = failures(world, lineup, [3.0], 3)
    lin, dp = rows
    assert (lin["controller"], lin["n"], lin["failures"]) == ("linear-q", 6, 6)
    assert (lin["shuttle"], lin["swept back"], lin["short"]) == (1, 3, 2)
    assert lin["final_min"] <= lin["final_distance"] <= lin["final_max"]
    assert round(lin["final_distance"], 2) == 18.48 and lin["collisions"] == 7.5
    assert (dp["controller"], dp["n"], dp["failures"]) == ("optimal", 3, 0)
    assert math.isnan(dp["final_distance"])
    # the same rows on 2 workers (NaN compared as NaN)
    assert repr(failures(world, lineup, [3.0], 3, jobs=2)) == repr(rows)
