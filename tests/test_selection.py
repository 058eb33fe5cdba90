import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from mqteach.selection import (
    epsilon_greedy,
    epsilon_greedy_probs,
    greedy,
    greedy_probs,
    roulette,
    roulette_probs,
    roulette_wheel,
    softmax,
    softmax_probs,
)

W = (0.5, 0.5)
Qs = arrays(float, st.tuples(st.integers(1, 8), st.just(2)), elements=st.floats(-1e6, 1e6))


@settings(max_examples=60, deadline=None)
@given(q=Qs, eps=st.floats(0, 1), tau=st.floats(1e-8, 1e3))
def test_every_rule_gives_probabilities_summing_to_one(q, eps, tau):
    for p in (greedy_probs(q, W), epsilon_greedy_probs(q, W, eps), softmax_probs(q, W, tau)):
        assert np.all(np.isfinite(p)) and np.all(p >= 0)
        assert p.sum() == pytest.approx(1.0)
    pos = np.abs(q)
    p = roulette_probs(pos, W)
    assert p.sum() == pytest.approx(1.0) and np.all(p >= 0)


def test_greedy_breaks_ties_at_random():
    q = np.array([[-1.0, -1.0], [0.0, -2.0], [-3.0, 0.0], [-5.0, 0.0]])  # SOF -1, -1, -1.5, -2.5
    rng = np.random.default_rng(0)
    picks = [greedy(q, W, rng) for _ in range(400)]
    assert set(picks) == {0, 1}
    assert 150 < picks.count(0) < 250
    np.testing.assert_allclose(greedy_probs(q, W), [0.5, 0.5, 0, 0])


def test_epsilon_greedy_probabilities_exact():
    q = np.array([[0.0, 0.0], [-1.0, -1.0], [-2.0, 0.0], [0.0, -4.0]])
    np.testing.assert_allclose(epsilon_greedy_probs(q, W, 0.2), [0.85, 0.05, 0.05, 0.05])


@pytest.mark.parametrize(
    "rule, probs",
    [
        (lambda q, rng: epsilon_greedy(q, W, 0.3, rng), lambda q: epsilon_greedy_probs(q, W, 0.3)),
        (lambda q, rng: softmax(q, W, 0.5, rng), lambda q: softmax_probs(q, W, 0.5)),
        (lambda q, rng: roulette(np.abs(q), W, rng), lambda q: roulette_probs(np.abs(q), W)),
    ],
)
def test_draws_follow_their_probabilities(rule, probs):
    q = np.array([[-0.2, -0.4], [-1.0, 0.0], [0.0, -0.1], [-2.0, -0.5]])
    rng = np.random.default_rng(1)
    n = 20_000
    freq = np.bincount([rule(q, rng) for _ in range(n)], minlength=4) / n
    p = probs(q)
    # 5 standard errors of a binomial share
    assert np.all(np.abs(freq - p) <= 5 * np.sqrt(p * (1 - p) / n) + 1e-12)


def test_roulette_refuses_negative_fitness_and_says_why():
    q = np.array([[1.0, 1.0], [-1.0, 0.0]])
    with pytest.raises(ValueError, match="non-negative fitness") as err:
        roulette_probs(q, W)
    assert "softmax" in str(err.value) and "-0.5" in str(err.value)
    with pytest.raises(ValueError, match="non-negative"):
        roulette(q, W, np.random.default_rng(0))


def test_roulette_probabilities_are_fitness_shares():
    q = np.array([[1.0, 1.0], [3.0, 3.0], [0.0, 0.0]])
    np.testing.assert_allclose(roulette_probs(q, W), [0.25, 0.75, 0.0])
    np.testing.assert_allclose(roulette_probs(np.zeros((4, 2)), W), [0.25] * 4)


def test_roulette_wheel_picks_the_first_cumulative_above_u():
    p = [0.2, 0.0, 0.5, 0.3]
    assert [roulette_wheel(p, u) for u in (0.0, 0.19, 0.2, 0.69, 0.7, 0.999999)] == [
        0,
        0,
        2,
        2,
        3,
        3,
    ]
    with pytest.raises(ValueError, match="u"):
        roulette_wheel(p, 1.0)


def test_softmax_is_stable_at_extremes():
    q = np.array([[1e6, 1e6], [-1e6, -1e6], [1e6 - 1e-6, 1e6]])
    p = softmax_probs(q, W, 1e-8)
    assert np.all(np.isfinite(p)) and p[0] > 0.99 and p[1] == 0.0
    p = softmax_probs(q, W, 1e12)  # huge temperature: nearly uniform
    np.testing.assert_allclose(p, [1 / 3] * 3, rtol=1e-3)
    np.testing.assert_allclose(softmax_probs([[0, 0], [0, 0]], W, 1e-8), [0.5, 0.5])


def test_softmax_matches_the_textbook_formula():
    q = np.array([[-1.0, -1.0], [-2.0, 0.0], [0.0, -3.0]])
    v = np.array([-1.0, -1.0, -1.5])
    expected = np.exp(v / 0.7) / np.exp(v / 0.7).sum()
    np.testing.assert_allclose(softmax_probs(q, W, 0.7), expected)


@pytest.mark.parametrize("tau", [0, -1, np.inf, np.nan])
def test_bad_tau(tau):
    with pytest.raises(ValueError, match="tau"):
        softmax_probs(np.zeros((2, 2)), W, tau)


def test_bad_epsilon_and_rng():
    with pytest.raises(ValueError, match="epsilon"):
        epsilon_greedy_probs(np.zeros((2, 2)), W, 1.5)
    with pytest.raises(TypeError, match="rng"):
        epsilon_greedy(np.zeros((2, 2)), W, 0.5, 42)
