"""mqteach.validation: the public checks, their messages, and the old private name."""

import math

import numpy as np
import pytest
from conftest import case_id
from hypothesis import given
from hypothesis import strategies as st

from mqteach import _checks, validation
from mqteach.validation import (
    check_nonnegative,
    check_positive_int,
    check_probability,
    check_real,
    check_seed,
    check_weights,
    short_repr,
)


def test_checks_is_the_same_module_under_its_old_name():
    for name in validation.__all__:
        assert getattr(_checks, name) is getattr(validation, name)
    assert _checks._show is short_repr


def test_short_repr_cuts_long_values():
    text = short_repr(np.arange(1000))
    assert len(text) == 80 and text.endswith("...")
    assert short_repr((1, 2)) == "(1, 2)"


CASES = [
    (check_positive_int, ("n", 0), ValueError, "n must be an integer >= 1, got 0"),
    (check_positive_int, ("n", True), TypeError, "n must be an integer >= 1, got True"),
    (check_positive_int, ("n", np.True_), TypeError, "n must be an integer"),
    (check_positive_int, ("n", 2.0), TypeError, "n must be an integer"),
    (check_positive_int, ("n", "2"), TypeError, "got '2'"),
    (check_seed, ("seed", -1), ValueError, "seed must be an integer >= 0, got -1"),
    (check_seed, ("seed", None), TypeError, "seed must be an integer >= 0"),
    (check_probability, ("p", 1.5), ValueError, r"p must be in \[0, 1\], got 1.5"),
    (check_probability, ("p", "0.3"), TypeError, "p must be a real number in"),
    (check_probability, ("p", True), TypeError, "p must be a real number in"),
    (check_probability, ("p", float("nan")), ValueError, "p must be in"),
    (check_nonnegative, ("x", -1), ValueError, "x must be a finite number >= 0, got -1.0"),
    (check_nonnegative, ("x", math.inf), ValueError, "x must be a finite number >= 0"),
    (check_nonnegative, ("x", False), TypeError, "x must be a real number >= 0"),
    (check_real, ("x", 6, 0, 5), ValueError, r"x must be a finite number in \[0, 5\], got 6.0"),
    (check_real, ("x", 1e308 * 10, 0, 5), ValueError, "got inf"),
    (check_weights, ([True, False], 2), TypeError, "weights must be a sequence of 2 numbers"),
    (check_weights, ("12", 2), TypeError, "weights must be a sequence"),
    (check_weights, ([1, None], 2), TypeError, "weights must be a sequence"),
    (check_weights, ([1, 2, 3], 2), ValueError, "weights must have length 2"),
    (check_weights, (0.5, 2), ValueError, "weights must have length 2"),
    (check_weights, ([-1, 2], 2), ValueError, "weights must be >= 0"),
    (check_weights, ([0, 0], 2), ValueError, "weights must not all be zero"),
    (check_weights, ([math.nan, 1], 2), ValueError, "weights must be finite"),
]


@pytest.mark.parametrize(("check", "args", "error", "match"), CASES, ids=case_id)
def test_bad_values(check, args, error, match):
    with pytest.raises(error, match=match):
        check(*args)


def test_open_interval():
    assert check_real("x", 0.0, 0.0) == 0.0
    with pytest.raises(ValueError, match=r"x must be a finite number > 0, got 0.0"):
        check_real("x", 0.0, 0.0, low_open=True)
    with pytest.raises(ValueError, match=r"in \(0, 1\), got 1.0"):
        check_real("x", 1.0, 0.0, 1.0, low_open=True, high_open=True)


def test_good_values_come_back_plain():
    assert check_positive_int("n", np.int64(3)) == 3 and type(check_positive_int("n", 3)) is int
    assert check_seed("seed", 0) == 0
    assert check_real("x", np.float32(0.5), 0, 1) == 0.5
    np.testing.assert_array_equal(check_weights([1, 3], 2), [0.25, 0.75])
    np.testing.assert_array_equal(check_weights(np.array([2.0, 2.0]), 2), [0.5, 0.5])


@given(st.floats(allow_nan=True, allow_infinity=True), st.floats(-10, 10), st.floats(-10, 10))
def test_check_real_accepts_exactly_the_finite_numbers_in_range(x, a, b):
    low, high = min(a, b), max(a, b)
    if math.isfinite(x) and low <= x <= high:
        assert check_real("x", x, low, high) == x
    else:
        with pytest.raises(ValueError, match="x must be a finite number"):
            check_real("x", x, low, high)


def test_huge_weights_keep_their_shares():
    # The sum of (1e308, 1e308) overflows; the trade-off is still half and half.
    assert check_weights([1e308, 1e308], 2).tolist() == [0.5, 0.5]
    assert check_weights([1e308, 0.0], 2).tolist() == [1.0, 0.0]
