import numpy as np
import pytest

from mqteach.schedules import (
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
