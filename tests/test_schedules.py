import numpy as np
import pytest

from mqteach.learn.schedules import (
    Constant,
    ExponentialDecay,
    LinearDecay,
    as_schedule,
    exponential_decay,
    linear_decay,
)


def test_constant():
    np.testing.assert_array_equal(Constant(0.1).values(5), [0.1] * 5)
    assert as_schedule(0.2) == Constant(0.2)


def test_linear_decay_reaches_its_floor_at_the_last_decay_episode():
    v = LinearDecay(1.0, 0.1, episodes=10).values(15)
    np.testing.assert_allclose(v[:10], np.linspace(1.0, 0.1, 10))
    np.testing.assert_allclose(v[9:], 0.1)
    assert linear_decay(4.5, 1.0, 0.0, 10) == pytest.approx(0.5)


def test_exponential_decay_values_and_floor():
    s = ExponentialDecay(1.0, 0.01, 0.5)
    np.testing.assert_allclose(s.values(8), [1, 0.5, 0.25, 0.125, 0.0625, 0.03125, 0.015625, 0.01])
    assert exponential_decay(100, 1.0, 0.01, 0.5) == 0.01


def test_reaching_hits_the_floor_exactly_at_the_last_episode_of_the_run():
    s = ExponentialDecay.reaching(2.0, 0.02, 100)
    assert s.rate == pytest.approx(0.01 ** (1 / 99))
    v = s.values(150)
    assert v[0] == 2.0 and v[98] > 0.02 and v[99] == 0.02 and v[-1] == 0.02


@pytest.mark.parametrize("n", [2, 3, 7, 10, 100, 999, 1000])
@pytest.mark.parametrize("start, floor", [(1.0, 0.1), (1.0, 0.001), (2.0, 0.02), (0.3, 0.2999)])
def test_linear_and_exponential_decays_over_n_episodes_agree_on_when(n, start, floor):
    # "A decay over n episodes": start at episode 0, exactly floor from episode n - 1.
    for sched in (LinearDecay(start, floor, n), ExponentialDecay.reaching(start, floor, n)):
        v = sched.values(n + 5)
        assert v[0] == start
        assert v[n - 2] > floor and np.all(v[n - 1 :] == floor), sched
        assert np.all(np.diff(v) <= 0)


def test_a_decay_needs_two_episodes():
    with pytest.raises(ValueError, match="episodes must be an integer >= 2"):
        LinearDecay(1.0, 0.1, 1)
    with pytest.raises(ValueError, match="episodes must be an integer >= 2"):
        ExponentialDecay.reaching(1.0, 0.1, 1)
    with pytest.raises(ValueError, match="floor"):
        ExponentialDecay.reaching(1.0, 0.0, 10)


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: ExponentialDecay(1.0, 0.1, 1.0), "rate"),
        (lambda: ExponentialDecay(0.1, 1.0, 0.5), "floor"),
        (lambda: LinearDecay(1.0, 0.0, 0), "episodes"),
        (lambda: Constant(-1), "value"),
        (lambda: as_schedule("fast"), "schedule"),
    ],
)
def test_bad_parameters(make, match):
    with pytest.raises((ValueError, TypeError), match=match):
        make()


# ------------------------------------------------------------ properties (hypothesis)
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from mqteach.learn.schedules import VisitCount, as_alpha  # noqa: E402

START_FLOOR = st.tuples(st.floats(1e-6, 10), st.floats(0, 1)).map(lambda t: (t[0], t[0] * t[1]))


@settings(max_examples=80, deadline=None)
@given(sf=START_FLOOR, rate=st.floats(1e-3, 0.999), n=st.integers(2, 300), k=st.integers(1, 300))
def test_episode_schedules_stay_between_floor_and_start(sf, rate, n, k):
    start, floor = sf
    for sched in (LinearDecay(start, floor, n), ExponentialDecay(start, floor, rate)):
        v = sched.values(max(n, k))
        assert v[0] == start and np.all(v >= floor) and np.all(v <= start)
        assert np.all(np.diff(v) <= 0)
        np.testing.assert_array_equal(sched.values(k), v[:k])  # prefix-stable


@settings(max_examples=80, deadline=None)
@given(power=st.floats(1e-3, 1), floor=st.floats(0, 1), n=st.integers(1, 10**6))
def test_visit_count_rates_fall_from_one_to_the_floor(power, floor, n):
    rule = VisitCount(power, floor)
    rates = rule.rate(np.array([1, n, n + 1]))
    assert rates[0] == 1.0 and np.all(rates >= floor) and np.all(rates <= 1.0)
    assert rates[1] >= rates[2]


@settings(max_examples=50, deadline=None)
@given(alpha=st.floats(0, 1, exclude_min=True))
def test_a_number_alpha_is_a_constant(alpha):
    assert as_alpha(alpha) == Constant(alpha)


def test_visit_count_is_not_an_exploration_schedule():
    with pytest.raises(TypeError, match="epsilon"):
        as_schedule(VisitCount(), "epsilon")
    assert as_alpha(VisitCount(0.6)) == VisitCount(0.6, 0.0)
