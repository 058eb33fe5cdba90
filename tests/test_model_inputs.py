"""Bad input to the model's entry points: a clear TypeError or ValueError naming the
parameter, one table per entry point (issue 13.4)."""

import numpy as np
import pytest
from test_dp import hand_mdp

from mqteach import MOMDP, GridWorld, maps, most_likely_path, policy_evaluation, value_iteration

SMALL = "S..\n...\n..G"
NAN = float("nan")

FROM_ASCII = [
    (dict(drift=(2**63 - 1, 0)), ValueError, "drift must not be larger than the 3 x 3 map"),
    (dict(drift=(1e300, 0)), ValueError, "drift must not be larger than the 3 x 3 map"),
    (dict(drift=(2**70, 0)), ValueError, "drift must not be larger"),
    (dict(drift=(-4, 0)), ValueError, r"\|drow\| <= 3"),
    (dict(drift=(0, 4)), ValueError, r"\|dcol\| <= 3"),
    (dict(drift=(NAN, 0)), ValueError, "drift must hold finite numbers"),
    (dict(drift=(0.5, 0)), ValueError, "whole cells"),
    (dict(drift=("a", 0)), TypeError, "drift must hold whole numbers"),
    (dict(drift=(True, False)), TypeError, "drift must hold whole numbers"),
    (dict(drift=np.zeros((2, 2, 2), int)), ValueError, r"drift must have shape \(3, 3, 2\)"),
    (dict(drift=(1, 0), drift_prob="0.3"), TypeError, "drift_prob must be a number"),
    (dict(drift=(1, 0), drift_prob=True), TypeError, "drift_prob must be a number"),
    (dict(drift=(1, 0), drift_prob=np.ones((3, 3), bool)), TypeError, "drift_prob"),
    (dict(drift=(1, 0), drift_prob=[0.3, "x"]), TypeError, "drift_prob"),
    (dict(drift=(1, 0), drift_prob=1.5), ValueError, r"drift_prob must be in \[0, 1\], got 1.5"),
    (dict(drift=(1, 0), drift_prob=NAN), ValueError, r"drift_prob must be in \[0, 1\]"),
    (dict(drift=(1, 0), drift_prob=np.ones(4)), ValueError, "drift_prob must be a scalar"),
    (dict(actions=8.0), TypeError, r"actions must be the integer 4 or 8 .*, got 8.0"),
    (dict(actions=True), TypeError, "actions must be the integer 4 or 8"),
    (dict(actions="8"), TypeError, "actions must be the integer 4 or 8"),
    (dict(actions=6), ValueError, "actions must be 4 or 8"),
    (dict(danger_radius=-1), ValueError, "danger_radius"),
    (dict(danger_radius="2"), TypeError, "danger_radius"),
    (dict(collision_penalty=NAN), ValueError, "collision_penalty"),
    (dict(text=["S.G"]), TypeError, "text must be a str"),
    (dict(text=""), ValueError, "empty"),
    (dict(unknown=1), TypeError, "unknown"),
]


@pytest.mark.parametrize("kwargs, error, match", FROM_ASCII)
def test_from_ascii_refuses(kwargs, error, match):
    kwargs = dict(kwargs)
    text = kwargs.pop("text", SMALL)
    with pytest.raises(error, match=match):
        GridWorld.from_ascii(text, **kwargs)


CELLS = [
    ((0.7, 0), TypeError, r"start must be a \(row, col\) pair of integers"),
    ((0, 1.0), TypeError, "pair of integers"),
    ((True, 0), TypeError, "pair of integers"),
    (("0", "0"), TypeError, "pair of integers"),
    ((0, 0, 0), TypeError, r"\(row, col\) pair"),
    (5, TypeError, r"\(row, col\) pair"),
    ((3, 0), ValueError, "outside the 3 x 3 grid"),
    ((-1, 0), ValueError, "outside"),
    ((1, 1), ValueError, "on an obstacle"),
]


@pytest.mark.parametrize("cell, error, match", CELLS)
def test_start_cells_are_integers_inside_the_grid(cell, error, match):
    obstacles = np.zeros((3, 3), bool)
    obstacles[1, 1] = True
    with pytest.raises(error, match=match):
        GridWorld(obstacles, np.zeros((3, 3), int), cell, (2, 2))


def _momdp_args():
    P = np.zeros((2, 1, 2))
    P[:, 0, 1] = 1.0
    return dict(P=P, R=np.zeros((2, 1, 1)), terminal=np.array([False, True]), start=0)


MOMDP_TABLE = [
    (dict(P=np.full((2, 1, 2), 0.6)), ValueError, "must sum to 1"),
    (dict(P=np.zeros((2, 1, 3))), ValueError, r"P must have shape \(S, A, S\)"),
    (dict(P=np.full((2, 1, 2), NAN)), ValueError, "P must be finite"),
    (dict(P=np.array([[[1.5, -0.5]], [[0, 1]]])), ValueError, "P must be >= 0"),
    (dict(P=np.full((2, 1, 2), "x")), TypeError, "P must be an array of numbers"),
    (dict(P=np.ones((2, 1, 2), bool)), TypeError, "P must be an array of numbers"),
    (dict(R=np.zeros((3, 1, 1))), ValueError, r"R must have shape \(S, A, m\)"),
    (dict(R=np.full((2, 1, 1), np.inf)), ValueError, "R must be finite"),
    (dict(R=None), TypeError, "both P and R"),
    (dict(terminal=np.array([0, 1])), ValueError, "terminal must be a bool array"),
    (dict(terminal=None), TypeError, "terminal"),
    (dict(start=5), ValueError, r"start must be a state index in \[0, 2\)"),
    (dict(start=0.7), TypeError, "start as a state index must be an integer"),
    (dict(start=True), TypeError, "start must be a state index"),
    (dict(start=[0.5, 0.6]), ValueError, "probability vector of length 2"),
    (dict(start="a"), TypeError, "start must be a state index"),
    (dict(objectives=("a", "b")), ValueError, "objectives must name all 1"),
    (dict(outcomes="x"), TypeError, "outcomes must be an Outcomes"),
]


@pytest.mark.parametrize("changes, error, match", MOMDP_TABLE)
def test_momdp_refuses(changes, error, match):
    args = _momdp_args()
    args.update(changes)
    with pytest.raises(error, match=match):
        MOMDP(**args)


VALUE_ITERATION = [
    (dict(mdp=maps.wei_ni_2019()), TypeError, "mdp must be an MOMDP"),
    (dict(mdp="mdp"), TypeError, "mdp must be an MOMDP"),
    (dict(weights=[-0.5, 1.5]), ValueError, ">= 0"),
    (dict(weights=[NAN, 1]), ValueError, "finite"),
    (dict(weights=[1, 0, 0]), ValueError, "length 2"),
    (dict(weights=[0, 0]), ValueError, "not all be zero"),
    (dict(gamma=1.5), ValueError, r"gamma must be in \[0, 1\]"),
    (dict(gamma=NAN), ValueError, "gamma must be in"),
    (dict(gamma="0.9"), TypeError, "gamma must be a real number"),
    (dict(gamma=True), TypeError, "gamma must be a real number"),
    (dict(tol=-1), ValueError, "tol must be a finite number >= 0, got -1.0"),
    (dict(tol=NAN), ValueError, "tol must be a finite number >= 0"),
    (dict(tol=float("inf")), ValueError, "tol must be a finite number"),
    (dict(tol="x"), TypeError, "tol must be a real number >= 0, got 'x'"),
    (dict(tol=True), TypeError, "tol must be a real number"),
    (dict(max_sweeps=0), ValueError, "max_sweeps must be an integer >= 1"),
    (dict(max_sweeps=10.0), TypeError, "max_sweeps must be an integer"),
]


@pytest.mark.parametrize("changes, error, match", VALUE_ITERATION)
def test_value_iteration_refuses(changes, error, match):
    args = dict(mdp=hand_mdp(), weights=[1, 0])
    args.update(changes)
    with pytest.raises(error, match=match):
        value_iteration(**args)


POLICY_EVALUATION = [
    (dict(mdp=maps.wei_ni_2019()), TypeError, "mdp must be an MOMDP"),
    (dict(policy=[0, 1]), ValueError, "policy must have shape"),
    (dict(policy=np.array([0, 5, 0])), ValueError, "integers in"),
    (dict(policy=np.array([0, -1, 0])), ValueError, "integers in"),
    (dict(policy=np.array([0.0, 1.0, 0.0])), ValueError, "integers in"),
    (dict(policy=np.array([True, False, True])), TypeError, "policy must be"),
    (dict(policy=["a", "b", "c"]), TypeError, "policy must be"),
    (dict(policy=np.full((3, 2), 0.6)), ValueError, "summing to 1"),
    (dict(policy=np.full((3, 2), NAN)), ValueError, "summing to 1"),
    (dict(gamma=-0.1), ValueError, "gamma must be in"),
    (dict(gamma="x"), TypeError, "gamma"),
]


@pytest.mark.parametrize("changes, error, match", POLICY_EVALUATION)
def test_policy_evaluation_refuses(changes, error, match):
    args = dict(mdp=hand_mdp(), policy=np.array([0, 0, 0]))
    args.update(changes)
    with pytest.raises(error, match=match):
        policy_evaluation(**args)


MOST_LIKELY_PATH = [
    (dict(mdp=maps.wei_ni_2019()), TypeError, "mdp must be an MOMDP"),
    (dict(policy=[0]), ValueError, "policy must have shape"),
    (dict(policy=np.array([0, 9, 0])), ValueError, "integers in"),
    (dict(start=0.7), TypeError, "start must be a state index"),
    (dict(start=True), TypeError, "start must be a state index"),
    (dict(start="0"), TypeError, "start must be a state index"),
    (dict(start=3), ValueError, r"start must be a state in \[0, 3\)"),
    (dict(start=-1), ValueError, "start must be a state in"),
    (dict(max_steps=0), ValueError, "max_steps must be an integer >= 1"),
    (dict(max_steps=2.5), TypeError, "max_steps must be an integer"),
]


@pytest.mark.parametrize("changes, error, match", MOST_LIKELY_PATH)
def test_most_likely_path_refuses(changes, error, match):
    args = dict(mdp=hand_mdp(), policy=np.array([0, 0, 0]))
    args.update(changes)
    with pytest.raises(error, match=match):
        most_likely_path(**args)


def test_a_drift_as_large_as_the_map_is_still_allowed():
    g = GridWorld.from_ascii("S..\n...\n..G", drift=(3, 0), drift_prob=0.5)
    # pushed 3 rows down from row 0, clipped at the border: row 2
    outs = {nxt for _, nxt, _, _ in g.step_outcomes((0, 0), 1)}
    assert outs == {(2, 1), (0, 1)}
