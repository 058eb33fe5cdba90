import numpy as np
import pytest

from mqteach.learn.td import q_update, td_error, td_target, td_update


def test_one_update_by_hand():
    q_sa = np.array([-1.0, -2.0])
    r = np.array([-1.0, -0.5])
    q_next = np.array([[-4.0, 0.0], [-1.0, -1.0], [-3.0, -3.0]])  # SOF: -2, -1, -3 -> a* = 1
    rng = np.random.default_rng(0)
    new, delta, a_star = td_update(q_sa, r, q_next, (0.5, 0.5), alpha=0.5, gamma=0.9, rng=rng)
    assert a_star == 1
    # delta = r + 0.9 Q(s', 1) - Q(s, a) = (-1 - 0.9 + 1, -0.5 - 0.9 + 2)
    np.testing.assert_allclose(delta, [-0.9, 0.6])
    np.testing.assert_allclose(new, [-1.45, -1.7])


def test_vector_update_is_m_scalar_updates_sharing_a_star():
    rng = np.random.default_rng(3)
    for _ in range(50):
        m, A = rng.integers(1, 5), rng.integers(1, 9)
        q_sa, r = rng.normal(size=m), rng.normal(size=m)
        q_next = rng.normal(size=(A, m))
        w = rng.random(m) + 0.01
        alpha, gamma = rng.random() * 0.9 + 0.1, rng.random()
        new, _, a_star = td_update(q_sa, r, q_next, w, alpha, gamma, rng=rng)
        assert a_star == np.argmax(q_next @ (w / w.sum()))
        for o in range(m):
            scalar = q_sa[o] + alpha * (r[o] + gamma * q_next[a_star, o] - q_sa[o])
            assert new[o] == pytest.approx(scalar)


def test_m_equal_one_is_textbook_q_learning():
    q_next = np.array([[3.0], [7.0], [5.0]])
    new, _, _ = td_update(
        [2.0], [1.0], q_next, (1.0,), alpha=0.1, gamma=0.5, rng=np.random.default_rng(0)
    )
    assert new[0] == pytest.approx(2.0 + 0.1 * (1.0 + 0.5 * 7.0 - 2.0))


def test_terminal_does_not_bootstrap():
    new, delta, a_star = td_update(
        [0.0, 0.0], [-1.0, -2.0], np.full((4, 2), -100.0), (1, 1), 1.0, 0.9, terminal=True
    )
    np.testing.assert_allclose(new, [-1.0, -2.0])
    assert a_star == -1
    np.testing.assert_allclose(td_target([-1.0, 2.0], [5.0, 5.0], 0.5, terminal=True), [-1.0, 2.0])
    np.testing.assert_allclose(td_error([1.0, 1.0], [0.0, 3.0]), [-1.0, 2.0])


def test_ties_in_a_star_are_random():
    q_next = np.array([[0.0, -2.0], [-2.0, 0.0], [-5.0, -5.0]])
    rng = np.random.default_rng(0)
    seen = {
        td_update([0.0, 0.0], [0.0, 0.0], q_next, (1, 1), 0.5, 0.9, rng=rng)[2] for _ in range(100)
    }
    assert seen == {0, 1}


def test_ties_are_random_across_calls_sharing_one_generator():
    # All four actions tie (a fresh zero table): a* must vary from call to call, and the
    # same seed must give the same sequence of a*.
    q_next = np.zeros((4, 2))

    def stars(seed):
        rng = np.random.default_rng(seed)
        return [
            td_update([0.0, 0.0], [-1.0, 0.0], q_next, (1, 1), 0.5, 0.9, rng=rng)[2]
            for _ in range(400)
        ]

    seq = stars(11)
    counts = np.bincount(seq, minlength=4)
    # Uniform over the four tied actions: each count within 5 sigma of 100.
    assert np.all(np.abs(counts - 100) <= 5 * np.sqrt(400 * 0.25 * 0.75))
    assert stars(11) == seq and stars(12) != seq


def test_rng_is_required_unless_terminal():
    q_next = np.array([[0.0, -2.0], [-2.0, 0.0]])  # a tie
    for call in (
        lambda: td_update([0.0, 0.0], [0.0, 0.0], q_next, (1, 1), 0.5, 0.9),
        lambda: td_update([0.0, 0.0], [0.0, 0.0], q_next, (1, 1), 0.5, 0.9, rng=0),
        lambda: q_update(np.zeros((2, 2, 2)), 0, 0, [0.0, 0.0], 1, False, (1, 1), 0.5, 0.9),
    ):
        with pytest.raises(TypeError, match="rng must be a numpy Generator"):
            call()
    # nothing to choose at a terminal s': no generator needed
    new, _, a_star = td_update([0.0, 0.0], [-1.0, 0.0], q_next, (1, 1), 0.5, 0.9, terminal=True)
    assert a_star == -1 and np.allclose(new, [-0.5, 0.0])


def test_q_update_in_place():
    Q = np.zeros((3, 2, 2))
    Q[2] = [[-1.0, -1.0], [-3.0, 0.0]]
    delta = q_update(Q, 0, 1, [-1.0, 0.0], 2, False, (1, 1), 0.5, 1.0, np.random.default_rng(0))
    np.testing.assert_allclose(delta, [-2.0, -1.0])
    np.testing.assert_allclose(Q[0, 1], [-1.0, -0.5])
    assert np.all(Q[0, 0] == 0) and np.all(Q[1] == 0)


@pytest.mark.parametrize(
    "kw, match", [({"alpha": 0.0}, "alpha"), ({"alpha": 1.5}, "alpha"), ({"gamma": 1.1}, "gamma")]
)
def test_bad_parameters(kw, match):
    args = {"alpha": 0.5, "gamma": 0.9} | kw
    with pytest.raises(ValueError, match=match):
        td_update([0.0], [0.0], [[0.0]], (1,), **args, rng=np.random.default_rng(0))
