import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from mqteach.learn.selection import (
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


# ------------------------------------------------------------ properties (hypothesis)
from mqteach.learn.selection import (  # noqa: E402
    boltzmann_weights,
    epsilon_greedy_action,
    greedy_action,
    roulette_action,
    softmax_action,
    wheel,
)
from mqteach.learn.splitmix import wrapping  # noqa: E402

VALUES = arrays(float, st.integers(1, 8), elements=st.floats(-1e3, 1e3))
KEYS = st.integers(0, 2**64 - 1).map(np.uint64)


@settings(max_examples=80, deadline=None)
@given(v=VALUES, key=KEYS, eps=st.floats(0, 1), tau=st.floats(1e-3, 1e3))
def test_every_draw_has_positive_probability(v, key, eps, tau):
    q = np.stack([v, v], axis=1)  # SOF(q) = v for any weights summing to 1
    with wrapping():
        g, _ = greedy_action(v, key)
        e, _ = epsilon_greedy_action(v, eps, key)
        s, _ = softmax_action(v, tau, np.empty(len(v)), key)
        r, _ = roulette_action(np.abs(v), np.empty(len(v)), key)
    assert v[g] == v.max()
    assert epsilon_greedy_probs(q, W, eps)[e] > 0
    assert softmax_probs(q, W, tau)[s] > 0
    assert roulette_probs(np.abs(q), W)[r] > 0
    assert roulette_action(v - v.max() - 1.0, np.empty(len(v)), key)[0] == -1  # negative


@settings(max_examples=80, deadline=None)
@given(v=VALUES, shift=st.floats(-1e3, 1e3), scale=st.floats(1e-3, 1e3), tau=st.floats(1e-2, 1e2))
def test_softmax_ignores_a_shift_and_roulette_a_scale(v, shift, scale, tau):
    q = np.stack([v, v], axis=1)
    np.testing.assert_allclose(
        softmax_probs(q + shift, W, tau), softmax_probs(q, W, tau), atol=1e-9
    )
    pos = np.abs(q)
    np.testing.assert_allclose(roulette_probs(pos * scale, W), roulette_probs(pos, W), atol=1e-12)
    ints = np.rint(q)  # exact sums: the argmax set itself is shift-invariant
    np.testing.assert_array_equal(greedy_probs(ints + 7.0, W), greedy_probs(ints, W))


@settings(max_examples=100, deadline=None)
@given(
    p=arrays(float, st.integers(1, 8), elements=st.floats(0, 1)),
    u=st.floats(0, 1, exclude_max=True),
)
def test_the_wheel_is_the_inverse_cdf(p, u):
    total = float(p.sum())
    a = wheel(p, total, u)
    if total == 0:
        return
    assert p[a] > 0  # never an action without a share
    cum = np.cumsum(p)
    expected = int(np.searchsorted(cum, u * total, side="right"))
    assert a == min(expected, int(np.flatnonzero(p > 0)[-1]))


@settings(max_examples=60, deadline=None)
@given(q=Qs, tau=st.floats(1e-8, 1e3))
def test_boltzmann_weights_never_overflow(q, tau):
    v = q.sum(axis=1) / 2
    p = np.empty(len(v))
    total = boltzmann_weights(v, tau, p)
    assert 1.0 <= total <= len(v) and p.max() == 1.0


def test_roulette_of_huge_values_is_a_distribution():
    q = np.full((4, 2), 1e308)
    q[1] = 5e307
    p = roulette_probs(q, W)
    np.testing.assert_allclose(p, [2 / 7, 1 / 7, 2 / 7, 2 / 7])
    assert roulette(q, W, np.random.default_rng(0)) in range(4)


def test_public_draws_run_the_loops_rules():
    # The Generator draws one key, and the key rules do the rest: same key, same action.
    from mqteach.learn.splitmix import key_from

    q = np.array([[0.0, 0.0], [0.0, 0.0], [-1.0, 0.0], [0.0, 0.0]])  # three-way tie
    for seed in range(20):
        key = key_from(np.random.default_rng(seed))
        with wrapping():
            a_key = greedy_action(q.mean(axis=1), key)[0]
            s_key = softmax_action(q.mean(axis=1), 0.3, np.empty(4), key)[0]
        assert greedy(q, W, np.random.default_rng(seed)) == a_key
        assert softmax(q, W, 0.3, np.random.default_rng(seed)) == s_key
