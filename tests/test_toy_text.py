import gymnasium as gym
import numpy as np
import pytest
from gymnasium.wrappers import TransformObservation, TransformReward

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


def sampled_transitions_follow_the_model(env, n=3000, seed=0):
    """Step the real env and check every outcome against the model: a next state the
    model gives positive probability with the reward step() returned, and, for one
    stochastic (state, action), frequencies within sampling error."""
    mdp = from_toy_text(env)
    out = mdp.outcomes
    base = env.unwrapped
    rng = np.random.default_rng(seed)
    S, A = base.observation_space.n, base.action_space.n
    live = np.flatnonzero(~mdp.terminal[:S])
    base.reset(seed=seed)

    def step(s, a):
        base.s = s
        t, r, terminated, _, _ = base.step(a)
        if terminated and mdp.n_states > S and not mdp.terminal[t]:
            t = mdp.n_states - 1  # a done transition into a live state: the sink
        ks = np.flatnonzero((out.next_state[s, a] == t) & (out.prob[s, a] > 0))
        assert len(ks), f"the env went {s} -a{a}-> {t}, which the model rules out"
        assert r in out.reward[s, a, ks, 0]
        return t

    for _ in range(n):
        step(int(rng.choice(live)), int(rng.integers(A)))
    stochastic = np.argwhere((out.prob[:S] > 0).sum(axis=2) > 1)
    s, a = (int(v) for v in stochastic[0])
    counts = np.bincount([step(s, a) for _ in range(n)], minlength=mdp.n_states)
    np.testing.assert_allclose(counts / n, mdp.P[s, a], atol=0.03)
    return mdp


@pytest.mark.parametrize(
    "make",
    [
        lambda: gym.make("FrozenLake-v1", is_slippery=True, success_rate=0.5),
        lambda: gym.make("FrozenLake-v1", reward_schedule=(2, -1, 0)),
        lambda: gym.make("CliffWalkingSlippery-v1"),
        lambda: gym.make("Taxi-v4", is_rainy=True),
    ],
    ids=["frozen-lake-success-rate", "frozen-lake-rewards", "cliff-slippery", "taxi-rainy"],
)
def test_variants_that_live_in_P_are_modelled_exactly(make):
    env = make()
    mdp = sampled_transitions_follow_the_model(env)
    np.testing.assert_allclose(mdp.P.sum(axis=2), 1.0)


def test_rainy_taxi_probabilities():
    mdp = from_toy_text(gym.make("Taxi-v4", is_rainy=True, rainy_probability=0.8))
    env = gym.make("Taxi-v4").unwrapped
    s = env.encode(2, 2, 0, 1)  # open road in every direction
    assert sorted(mdp.P[s, 1][mdp.P[s, 1] > 0].round(12)) == [0.1, 0.1, 0.8]


def test_fickle_passenger_is_refused():
    with pytest.raises(ValueError, match="fickle_passenger=True: Taxi's fickle passenger"):
        from_toy_text(gym.make("Taxi-v4", fickle_passenger=True))


class Toy:
    """A two-state env with a P table: the smallest thing from_toy_text reads."""

    def __init__(self, P=None, n_states=2, start=0):
        from gymnasium import spaces

        self.P = (
            P
            if P is not None
            else {
                0: {0: [(1.0, 1, 1.0, True)], 1: [(1.0, 0, 0.0, False)]},
                1: {0: [(1.0, 1, 0.0, True)], 1: [(1.0, 1, 0.0, True)]},
            }
        )
        self.observation_space = spaces.Discrete(n_states, start=start)
        self.action_space = spaces.Discrete(2)
        self.initial_state_distrib = np.eye(n_states)[0]


def toy_with(entry, s=0, a=0):
    toy = Toy()
    toy.P = {k: dict(v) for k, v in toy.P.items()}
    toy.P[s][a] = entry
    return toy


def test_the_toy_is_a_model():
    mdp = from_toy_text(Toy())
    assert mdp.terminal.tolist() == [False, True] and mdp.R[0, 0, 0] == 1.0


BAD_ENVS = [
    (lambda: gym.make("CartPole-v1"), TypeError, "env.P"),
    (lambda: object(), TypeError, "env.P"),
    (lambda: "FrozenLake-v1", TypeError, "env.P"),
    (lambda: TransformReward(gym.make("FrozenLake-v1"), lambda r: 2 * r), ValueError,
     "wrapped in TransformReward"),
    (lambda: TransformObservation(gym.make("FrozenLake-v1"), lambda o: o, None), ValueError,
     "wrapped in TransformObservation"),
    (lambda: gym.make("Taxi-v4", fickle_passenger=True), ValueError, "fickle_passenger"),
    (lambda: Toy(start=1), TypeError, "Discrete space starting at 0"),
    (lambda: toy_with([(1.5, 1, 0.0, True)]), ValueError, r"env.P\[0\]\[0\]\[0\]: prob"),
    (lambda: toy_with([(-0.1, 1, 0.0, True), (1.1, 0, 0.0, False)]), ValueError, "prob"),
    (lambda: toy_with([(0.5, 1, 0.0, True)]), ValueError, "sum to 0.5, not 1"),
    (lambda: toy_with([(1.0, 2, 0.0, True)]), ValueError, r"next_state must be a state in \[0, 2\)"),
    (lambda: toy_with([(1.0, -1, 0.0, True)]), ValueError, "next_state"),
    (lambda: toy_with([(1.0, 1.0, 0.0, True)]), ValueError, "next_state"),
    (lambda: toy_with([(1.0, 1, float("nan"), True)]), ValueError, "reward must be a finite"),
    (lambda: toy_with([(1.0, 1, "1", True)]), ValueError, "reward"),
    (lambda: toy_with([(1.0, 1)]), ValueError, r"must be \(prob, next_state, reward, done\)"),
    (lambda: toy_with([]), ValueError, "non-empty list of outcomes"),
    (lambda: Toy(P={0: {0: [(1.0, 0, 0.0, False)]}}), ValueError, r"env.P\[0\]\[1\] is missing"),
]  # fmt: skip


@pytest.mark.parametrize(("make", "error", "match"), BAD_ENVS, ids=range(len(BAD_ENVS)))
def test_bad_env(make, error, match):
    with pytest.raises(error, match=match):
        from_toy_text(make())
