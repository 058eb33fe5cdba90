import numpy as np
import pytest
from test_dp import hand_mdp

from mqteach import MOMDP, maps


def test_grid_mdp_is_a_valid_model():
    grid = maps.wei_ni_2019()
    mdp = grid.to_mdp()
    S, A = grid.n_states, grid.n_actions
    assert mdp.P.shape == (S, A, S) and mdp.R.shape == (S, A, 2)
    np.testing.assert_allclose(mdp.P.sum(axis=2), 1.0)
    out = mdp.outcomes
    np.testing.assert_allclose(out.prob.sum(axis=2), 1.0)
    np.testing.assert_allclose(np.einsum("sak,sakm->sam", out.prob, out.reward), mdp.R)
    assert mdp.terminal.sum() == 1 and mdp.terminal[grid.state_of[grid.goal]]
    assert mdp.objectives == ("path", "safety")
    # Collisions stay put.
    s_idx = np.broadcast_to(np.arange(S)[:, None, None], out.next_state.shape)
    assert np.all(out.next_state[out.collision] == s_idx[out.collision])
    assert out.collision[out.prob > 0].any()


def test_outcomes_derived_for_a_hand_built_mdp():
    mdp = hand_mdp()
    out = mdp.outcomes
    assert out.next_state.shape == (3, 2, 2)
    assert set(out.next_state[1, 1][out.prob[1, 1] > 0]) == {1, 2}
    np.testing.assert_allclose(out.reward[1, 1, 0], mdp.R[1, 1])


def test_validation_messages():
    P = np.full((2, 1, 2), 0.5)
    R = np.zeros((2, 1, 1))
    with pytest.raises(ValueError, match="must sum to 1"):
        MOMDP(P * 1.2, R, np.array([False, True]), 0)
    with pytest.raises(ValueError, match=r"R must have shape \(S, A, m\)"):
        MOMDP(P, np.zeros((3, 1, 1)), np.array([False, True]), 0)
    with pytest.raises(ValueError, match="R must be finite"):
        MOMDP(P, np.full((2, 1, 1), np.nan), np.array([False, True]), 0)
    with pytest.raises(ValueError, match="terminal must be a bool array"):
        MOMDP(P, R, np.array([0, 1]), 0)
    with pytest.raises(ValueError, match="start must be a state index"):
        MOMDP(P, R, np.array([False, True]), 5)
    with pytest.raises(ValueError, match="P must be >= 0"):
        MOMDP(np.array([[[1.5, -0.5]], [[0, 1]]]), R, np.array([False, True]), 0)
    with pytest.raises(ValueError, match="objectives must name all 1"):
        MOMDP(P, R, np.array([False, True]), 0, ("a", "b"))


def test_arrays_are_read_only():
    mdp = hand_mdp()
    with pytest.raises(ValueError):
        mdp.P[0, 0, 0] = 1.0
