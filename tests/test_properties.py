"""Property-based tests: the map parser and the model's invariants on random maps."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mqteach import GridWorld, policy_evaluation, value_iteration
from mqteach.model.drift import swept_offsets

CELL = st.sampled_from(list("....#123"))


@st.composite
def maps_text(draw):
    h = draw(st.integers(1, 6))
    w = draw(st.integers(2 if h == 1 else 1, 6))
    cells = [[draw(CELL) for _ in range(w)] for _ in range(h)]
    flat = draw(st.permutations(range(h * w)))
    s, g = flat[0], flat[1]
    cells[s // w][s % w] = "S"
    cells[g // w][g % w] = "G"
    return "\n".join("".join(row) for row in cells)


@st.composite
def worlds(draw):
    text = draw(maps_text())
    actions = draw(st.sampled_from([4, 8]))
    h, w = len(text.splitlines()), len(text.splitlines()[0])
    # Drifts up to 2 cells, never larger than the map (which GridWorld refuses).
    drift = draw(
        st.lists(st.integers(-2, 2), min_size=h * w * 2, max_size=h * w * 2).map(
            lambda v: np.clip(np.array(v).reshape(h, w, 2), -np.array([h, w]), [h, w])
        )
    )
    prob = draw(st.floats(0, 1))
    return text, actions, drift, prob


@settings(max_examples=150, deadline=None)
@given(st.text(alphabet="#SG.129x \n", max_size=40))
def test_parser_accepts_or_explains(text):
    try:
        grid = GridWorld.from_ascii(text)
    except ValueError as err:
        assert str(err)  # a reason, never a crash of another kind
        return
    assert GridWorld.from_ascii(grid.to_ascii()).to_ascii() == grid.to_ascii()


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(worlds())
def test_model_invariants(world):
    text, actions, drift, prob = world
    try:
        grid = GridWorld.from_ascii(text, actions=actions, drift=drift, drift_prob=prob)
    except ValueError as err:
        assert "cannot be reached" in str(err)
        return
    assert grid.to_ascii() == text
    mdp = grid.to_mdp()
    out = mdp.outcomes
    np.testing.assert_allclose(mdp.P.sum(axis=2), 1.0)
    assert np.all(np.isfinite(mdp.R))
    live = ~mdp.terminal
    # o1 is minus the commanded move's length; o2 is never positive.
    lengths = np.hypot(*grid.moves.T)
    real = (out.prob > 0) & live[:, None, None]
    commanded = np.broadcast_to(lengths[None, :, None], out.prob.shape)
    np.testing.assert_allclose(out.reward[..., 0][real], -commanded[real])
    assert np.all(out.reward[..., 1] <= 0)
    # Never into an obstacle; collisions stay put and are penalised.
    cells = grid.cells[out.next_state]
    assert not grid.obstacles[cells[..., 0], cells[..., 1]].any()
    s_idx = np.broadcast_to(np.arange(grid.n_states)[:, None, None], out.next_state.shape)
    assert np.all(out.next_state[out.collision] == s_idx[out.collision])
    if grid.collision_penalty > 0:
        assert np.all(out.reward[..., 1][out.collision] <= -grid.collision_penalty)
    # The exact DP answer is a fixed point its own policy evaluation reproduces.
    sol = value_iteration(mdp, [0.5, 0.5], gamma=0.9)
    np.testing.assert_allclose(policy_evaluation(mdp, sol.policy, 0.9), sol.V_vector, atol=1e-8)
    assert sol.optimal_actions[np.arange(mdp.n_states), sol.policy].all()


@settings(max_examples=200, deadline=None)
@given(st.integers(-4, 4), st.integers(-4, 4))
def test_swept_cells_contain_the_target_and_are_symmetric(dr, dc):
    cells = set(swept_offsets(dr, dc))
    if (dr, dc) != (0, 0):
        assert (dr, dc) in cells
    assert {(-i, -j) for i, j in cells} == set(swept_offsets(-dr, -dc))
    # Straight moves sweep only their own line; the unit diagonal both orthogonal neighbours.
    if dr == 0 or dc == 0:
        assert all(i == 0 or j == 0 for i, j in cells)
    assert set(swept_offsets(1, 1)) == {(0, 1), (1, 0), (1, 1)}


def one_cell_rule(grid, cell, a):
    """The outcomes of one move written out from the rules (mqteach.model.drift.land for the
    landing, the reward formula of mqteach.model.rewards): the reference for the vectorised
    model, independent of it."""
    from mqteach.model.drift import land

    if tuple(cell) == grid.goal:
        return {(int(grid.state_of[grid.goal]), False): (1.0, (0.0, 0.0))}
    move, drift = grid.moves[a], grid.drift[tuple(cell)]
    p = float(grid.drift_prob[tuple(cell)])
    branches = [(p, move + drift), (1.0 - p, move)] if drift.any() else [(1.0, move)]
    ref = {}
    for prob, disp in branches:
        if prob > 0:
            nxt, col = land(cell, disp, grid.obstacles)
            key = (int(grid.state_of[nxt]), col)
            safety = 0.0 - grid.penalty[nxt] - grid.collision_penalty * col
            r = (-float(np.hypot(*move)), safety)
            ref[key] = (ref.get(key, (0.0, r))[0] + prob, r)
    return ref


@settings(max_examples=60, deadline=None)
@given(worlds())
def test_vectorised_outcomes_equal_the_one_cell_rule(world):
    text, actions, drift, prob = world
    try:
        grid = GridWorld.from_ascii(text, actions=actions, drift=drift, drift_prob=prob)
    except ValueError:
        return
    out = grid.outcomes
    for s in range(grid.n_states):
        for a in range(grid.n_actions):
            ref = one_cell_rule(grid, grid.cells[s], a)
            got = {
                (int(out.next_state[s, a, k]), bool(out.collision[s, a, k])): (
                    out.prob[s, a, k],
                    tuple(out.reward[s, a, k]),
                )
                for k in range(out.prob.shape[2])
                if out.prob[s, a, k] > 0
            }
            assert ref.keys() == got.keys()
            for key, (p, r) in ref.items():
                assert abs(got[key][0] - p) < 1e-12
                np.testing.assert_allclose(got[key][1], r, atol=1e-12)
            # step_outcomes reads the same model, in cells
            listed = grid.step_outcomes(grid.cells[s], a)
            assert {(int(grid.state_of[n]), c) for _, n, _, c in listed} == set(got)
