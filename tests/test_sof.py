import numpy as np
import pytest

from mqteach.model.sof import eev, normalise_weights, sof


def test_sof_is_the_weighted_sum_with_normalised_weights():
    q = np.array([[-1.0, -3.0], [-2.0, 0.0]])
    np.testing.assert_allclose(sof(q, (0.5, 0.5)), [-2.0, -1.0])
    np.testing.assert_allclose(sof(q, (1, 1)), [-2.0, -1.0])  # normalised: same trade-off
    np.testing.assert_allclose(sof(q, (1, 0)), [-1.0, -2.0])
    np.testing.assert_allclose(sof(q, (1, 3)), [-2.5, -0.5])


def test_sof_of_a_table_and_eev():
    Q = np.arange(24.0).reshape(3, 4, 2)
    np.testing.assert_allclose(sof(Q, (0.25, 0.75)), Q[..., 0] * 0.25 + Q[..., 1] * 0.75)
    assert eev(Q[1], (0.25, 0.75), 2) == pytest.approx(0.25 * 12 + 0.75 * 13)


@pytest.mark.parametrize("bad", [(-1, 2), (0, 0), (1, 2, 3), (np.nan, 1)])
def test_bad_weights_name_the_parameter(bad):
    with pytest.raises(ValueError, match="weights"):
        normalise_weights(bad, 2)


def test_eev_checks_the_action():
    with pytest.raises(ValueError, match="action"):
        eev(np.zeros((4, 2)), (1, 1), 4)
