import gymnasium as gym
import numpy as np
import pytest

from mqteach import from_toy_text, most_likely_path, value_iteration

# The classic optimal values of FrozenLake 4x4 (slippery), gamma = 0.9.
FROZEN_LAKE_V = [0.069, 0.061, 0.074, 0.056, 0.092, 0, 0.112, 0,
                 0.145, 0.247, 0.300, 0, 0, 0.380, 0.639, 0]  # fmt: skip


def test_frozen_lake_textbook_values():
    mdp = from_toy_text(gym.make("FrozenLake-v1"))
    assert mdp.n_states == 16 and mdp.n_objectives == 1
    assert mdp.terminal.sum() == 5  # four holes and the goal
    sol = value_iteration(mdp, [1.0], gamma=0.9)
    np.testing.assert_allclose(sol.V, FROZEN_LAKE_V, atol=5e-4)


def test_cliff_walking_optimal_path_runs_along_the_cliff():
    mdp = from_toy_text(gym.make("CliffWalking-v1"))
    sol = value_iteration(mdp, [1.0], gamma=0.99)
    path = most_likely_path(mdp, sol.policy)
    assert len(path) - 1 == 13  # Sutton and Barto, Example 6.6: the optimal path
    assert mdp.terminal[path[-1]] and path[-1] == 47


def test_taxi_done_transitions_go_to_an_absorbing_state():
    env = gym.make("Taxi-v4")
    mdp = from_toy_text(env)
    assert mdp.n_states == 501 and mdp.terminal[500] and mdp.terminal.sum() == 1
    sol = value_iteration(mdp, [1.0], gamma=0.95)
    # From a reset state the optimal policy delivers the passenger: +20 at the end.
    s, _ = env.reset(seed=0)
    path = most_likely_path(mdp, sol.policy, start=s)
    assert path[-1] == 500 and len(path) - 1 <= 20
    before = path[-2]
    assert mdp.R[before, sol.policy[before], 0] == 20.0  # the drop-off's reward


def test_needs_a_model():
    with pytest.raises(TypeError, match="env.P"):
        from_toy_text(gym.make("CartPole-v1"))
