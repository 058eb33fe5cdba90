"""grading.builders: the objects the runner rebuilds, here the recording step function."""

from __future__ import annotations

import numpy as np
import pytest

from mqteach.grading.builders import BUILDERS


def _chain():
    P = np.zeros((3, 2, 3))
    P[0, 0] = [0.0, 0.75, 0.25]  # action 0 from 0: state 1 or the goal
    P[0, 1, 0] = P[1, :, 2] = P[2, :, 2] = 1.0
    R = np.arange(12, dtype=float).reshape(3, 2, 2)
    return dict(P=P, R=R, terminal=[False, False, True], seed=4)


def test_step_samples_P_and_logs_every_call():
    step = BUILDERS["momdp_step"](**_chain())
    n = 4000
    seen = [step(0, 0) for _ in range(n)]
    assert all(np.array_equal(r, [0.0, 1.0]) for r, _, _ in seen)  # the reward R[s, a]
    to_goal = sum(s2 == 2 for _, s2, _ in seen)
    assert abs(to_goal - 0.25 * n) <= 5 * (n * 0.25 * 0.75) ** 0.5
    assert all(done == (s2 == 2) for _, s2, done in seen)
    log = step.log()
    assert log.shape == (n, 3) and log.dtype == np.int64
    assert set(map(tuple, log[:, :2])) == {(0, 0)} and set(log[:, 2]) == {1, 2}


def test_same_seed_same_transitions():
    a, b = BUILDERS["momdp_step"](**_chain()), BUILDERS["momdp_step"](**_chain())
    for _ in range(50):
        a(0, 0), b(0, 0)
    assert np.array_equal(a.log(), b.log())


@pytest.mark.parametrize(
    "s, a, message",
    [
        (5, 0, "s must be in 0..2, got 5"),
        (0, -1, "a must be in 0..1, got -1"),
        (0, 0.5, "a must be an integer, got 0.5"),
        (2, 0, "state 2 is terminal"),
    ],
)
def test_bad_calls_name_the_argument(s, a, message):
    step = BUILDERS["momdp_step"](**_chain())
    with pytest.raises(ValueError, match=message):
        step(s, a)
    assert step.log().shape == (0, 3)


def test_a_loop_that_never_stops_is_cut():
    step = BUILDERS["momdp_step"](**_chain(), max_calls=10)
    for _ in range(10):
        step(0, 1)
    with pytest.raises(ValueError, match="more than 10 times"):
        step(0, 1)
