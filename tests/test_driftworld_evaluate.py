"""Evaluation over seeds: tidy rows, same seeds same table, summaries computed
from the rows, the lineup of controllers, and the ``mqteach drift`` command."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import case_id

import mqteach
from mqteach.cli import main
from mqteach.driftworld import LearnedPolicy, PlanFollower
from mqteach.driftworld.evaluate import (
    KEYS,
    METRICS,
    SUMMARY,
    evaluate,
    format_table,
    summarise,
    sweep,
    to_array,
)
from mqteach.driftworld.lineup import Lineup, strategy_of
from mqteach.model.continuous import ContinuousWorld


@pytest.fixture(scope="module")
def world():
    return ContinuousWorld.from_grid(mqteach.model.maps.wei_ni_2019())


@pytest.fixture(scope="module")
def controllers(world):
    sol = mqteach.value_iteration(world.grid.to_mdp(), (0.5, 0.5))
    straight = np.array([world.start, world.goal])
    return [
        LearnedPolicy(sol.Q, (0.5, 0.5), label="optimal"),
        PlanFollower(straight, label="straight"),
    ]


def nan_equal(a, b):
    return all(
        (x == y) or (isinstance(x, float) and math.isnan(x) and math.isnan(y))
        for x, y in zip(a.values(), b.values(), strict=True)
    )


def test_rows_are_tidy_and_reproducible(world, controllers):
    rows = evaluate(world, controllers, "double-gyre", 0.8, seeds=3, progress=False)
    assert len(rows) == 6
    assert list(rows[0]) == [*KEYS, *METRICS]
    assert [r["controller"] for r in rows[:2]] == ["optimal", "straight"]
    assert [r["seed"] for r in rows] == [0, 0, 1, 1, 2, 2]
    again = evaluate(world, controllers, "double-gyre", 0.8, seeds=[0, 1, 2], progress=False)
    assert all(nan_equal(a, b) for a, b in zip(rows, again, strict=True))
    energies = [r["energy"] for r in rows if r["controller"] == "optimal"]
    assert len(set(energies)) == 3  # different seeds, different water


def test_the_straight_line_plan_collides_and_the_policy_does_not(world, controllers):
    # The straight line from start to goal crosses obstacles: a plan follower that
    # never replans runs into them; the optimal grid policy steers around.
    rows = evaluate(world, controllers, "double-gyre", 0.0, seeds=2, progress=False)
    by = {(r["controller"], r["seed"]): r for r in rows}
    assert all(by[("straight", s)]["collisions"] >= 1 for s in range(2))
    assert all(
        by[("optimal", s)]["collisions"] == 0 and by[("optimal", s)]["success"] for s in range(2)
    )


def test_summaries_are_means_of_the_rows(world, controllers):
    rows = sweep(world, controllers, "vortex", strengths=[0.0, 1.0], seeds=4, progress=False)
    assert len(rows) == 16
    table = summarise(rows)
    assert [(t["strength"], t["controller"]) for t in table] == [
        (0.0, "optimal"),
        (0.0, "straight"),
        (1.0, "optimal"),
        (1.0, "straight"),
    ]
    for t in table:
        mine = [
            r for r in rows if r["strength"] == t["strength"] and r["controller"] == t["controller"]
        ]
        assert t["n"] == 4
        assert t["success_rate"] == pytest.approx(np.mean([r["success"] for r in mine]))
        assert t["energy"] == pytest.approx(np.mean([r["energy"] for r in mine]))
        # one column per metric (SUMMARY, from simulate.METRICS), each the mean of the rows
        assert list(t) == ["current", "strength", "controller", *SUMMARY]
        for name in set(METRICS) - {"success", "time_to_goal"}:
            assert t[name] == pytest.approx(np.mean([r[name] for r in mine]))
        arrived = [r["time_to_goal"] for r in mine if r["success"]]
        if arrived:
            assert t["time_to_goal"] == pytest.approx(np.mean(arrived))
        else:
            assert math.isnan(t["time_to_goal"])
    text = format_table(table, columns=["strength", "controller", "success_rate"])
    lines = text.splitlines()
    assert len(lines) == 2 + 4 and lines[0].split() == ["strength", "controller", "success_rate"]
    arr = to_array(rows)
    assert arr.shape == (16,) and arr["success"].dtype == bool
    assert arr["energy"].sum() == pytest.approx(sum(r["energy"] for r in rows))


EVALUATE_BAD = [
    ({"current": "gulf-stream"}, ValueError, "current must be one of"),
    ({"strength": -1.0}, ValueError, "strength must be"),
    ({"strength": float("nan")}, ValueError, "strength"),
    ({"strength": float("inf")}, ValueError, "strength"),
    ({"strength": "1"}, TypeError, "strength"),
    ({"seeds": 0}, ValueError, "seeds must be >= 1"),
    ({"seeds": -3}, ValueError, "seeds must be >= 1"),
    ({"seeds": "123"}, TypeError, "seeds must be a count"),  # not the seeds 1, 2, 3
    ({"seeds": b"12"}, TypeError, "seeds must be a count"),
    ({"seeds": True}, TypeError, "seeds must be a count"),
    ({"seeds": 2.0}, TypeError, "seeds must be a count"),
    ({"seeds": [1.5]}, TypeError, "the element 1.5"),
    ({"seeds": [True]}, TypeError, "the element True"),
    ({"seeds": ["1"]}, TypeError, "the element '1'"),
    ({"seeds": [-1]}, ValueError, "the seed -1"),
    ({"seeds": []}, ValueError, "seeds must not be empty"),
    ({"controllers": []}, ValueError, "at least one controller"),
    ({"controllers": "ab"}, TypeError, "controllers must be a list or dict"),
    ({"controllers": 3}, TypeError, "controllers must be a list or dict"),
    ({"controllers": [object()]}, TypeError, "controllers must hold controllers"),
    ({"time_limit": -1.0}, ValueError, "time_limit"),
    ({"time_limit": float("nan")}, ValueError, "time_limit"),
    ({"dt": 0.0}, ValueError, r"dt must be a finite number in \[0.001, 0.5\] \(s\), got 0.0"),
    ({"time_limit": 1e9}, ValueError, r"time_limit must be a finite number in \[0.05, 3600\]"),
    ({"time_limit": 0.0}, ValueError, "time_limit must be"),
    (
        {"dt": 1e-3, "time_limit": 3600.0},
        ValueError,
        "is 3,600,000 steps; an episode takes at most 1,000,000",
    ),
    ({"strength": 1e300}, ValueError, r"strength must be a finite number in \[0, 10\]"),
    ({"seeds": 10**9}, ValueError, "seeds=1000000000 would need about"),
    ({"jobs": 0}, ValueError, r"jobs must be an integer in \[1, 1024\] or -1"),
    ({"jobs": 2.0}, TypeError, "jobs must be an integer"),
    ({"current_options": [1]}, TypeError, "current_options must be a dict"),
    ({"current_options": {"colour": 1}}, TypeError, "colour"),
]


@pytest.mark.parametrize(("kwargs", "error", "match"), EVALUATE_BAD, ids=case_id)
def test_bad_evaluation_input(world, controllers, kwargs, error, match):
    args = {"controllers": controllers, "current": "vortex", "strength": 0.5, "seeds": 1}
    args.update(kwargs)
    with pytest.raises(error, match=match):
        evaluate(world, progress=False, **args)


SWEEP_BAD = [
    ({"strengths": "123"}, TypeError, "strengths must be an iterable"),
    ({"strengths": 0.5}, TypeError, "strengths must be an iterable"),
    ({"strengths": []}, ValueError, "strengths must not be empty"),
    ({"strengths": [0.5, float("nan")]}, ValueError, "strength must be a finite number"),
    ({"strengths": [-1]}, ValueError, r"strength must be a finite number in \[0, 10\]"),
    ({"strengths": [True]}, TypeError, "strength"),
    ({"seeds": "123"}, TypeError, "seeds must be a count"),
]


@pytest.mark.parametrize(("kwargs", "error", "match"), SWEEP_BAD, ids=case_id)
def test_bad_sweep_input(world, controllers, kwargs, error, match):
    args = {"strengths": (0.5,), "seeds": 1, **kwargs}
    with pytest.raises(error, match=match):
        sweep(world, controllers, "vortex", progress=False, **args)


def test_duplicate_labels_and_unknown_lineup_names(world, controllers):
    with pytest.raises(ValueError, match="distinct labels"):
        evaluate(world, [controllers[0], controllers[0]], "vortex", 0.5, seeds=1, progress=False)
    with pytest.raises(ValueError, match="include"):
        Lineup(world, "vortex", include=("A*", "dijkstra"))


def test_workers_give_the_same_rows_in_the_same_order(world, controllers):
    serial = evaluate(world, controllers, "double-gyre", 1.5, seeds=4, progress=False)
    forked = evaluate(world, controllers, "double-gyre", 1.5, seeds=4, progress=False, jobs=2)
    assert [r["seed"] for r in forked] == [0, 0, 1, 1, 2, 2, 3, 3]
    assert all(nan_equal(a, b) for a, b in zip(serial, forked, strict=True))


def test_starts_one_per_seed_as_simulate_would(world, controllers):
    starts = [world.to_xy((5, 2)), world.to_xy((12, 3))]
    rows = evaluate(
        world, controllers[:1], "vortex", 0.5, seeds=[3, 7], starts=starts, progress=False
    )
    for r, seed, xy in zip(rows, [3, 7], starts, strict=True):
        water = mqteach.driftworld.make_current("vortex", world, 0.5, seed=seed)
        ep = mqteach.driftworld.simulate(world, water, controllers[0], seed=seed, start=xy)
        assert nan_equal(r, {**r, **ep.metrics})
    with pytest.raises(ValueError, match="starts must hold one"):
        evaluate(world, controllers[:1], "vortex", 0.5, seeds=3, starts=starts, progress=False)
    with pytest.raises(ValueError, match="jobs"):
        evaluate(world, controllers[:1], "vortex", 0.5, seeds=1, jobs=0, progress=False)


def test_seeds_given_as_a_list_run_those_seeds(world, controllers):
    rows = evaluate(world, controllers[:1], "vortex", 0.5, seeds=[3, 7], progress=False)
    assert [r["seed"] for r in rows] == [3, 7]


def test_lineup_trains_for_the_current(world):
    pytest.importorskip("mqteach.learn.learner")
    pytest.importorskip("mqteach.baselines.astar")
    lineup = Lineup(world, "grid-drift", include=("A*", "softmax", "optimal"), episodes=300)
    ctrls = lineup(0.3)
    assert list(ctrls) == ["A*", "softmax", "optimal"]
    # at 0.3 m/s the grid-drift current's MDP is the map's own (drift probability 0.3)
    grid = lineup.grid_for(0.3)
    np.testing.assert_allclose(grid.to_mdp().P, world.grid.to_mdp().P)
    opt = mqteach.value_iteration(world.grid.to_mdp(), (0.5, 0.5))
    np.testing.assert_array_equal(ctrls["optimal"].greedy_policy(), opt.policy)
    assert ctrls["softmax"].Q.shape == (world.grid.n_states, 8, 2)
    assert lineup(0.3)["softmax"].Q is ctrls["softmax"].Q  # trained once per strength


def test_lineup_prepare_trains_every_strength_at_once_and_the_same_policies(world):
    """prepare(strengths) trains all runs in one batch (linear-q first, 2 workers); the
    policies are those of calling the lineup strength by strength, and calling it after
    prepare trains nothing more."""
    settings = dict(include=("linear-q", "softmax", "optimal"), training_seeds=[0, 1],
                    episodes=200, approx_episodes=12)  # fmt: skip
    one = Lineup(world, "double-gyre", **settings)
    each = {s: one(s) for s in (0.0, 2.0)}
    both = Lineup(world, "double-gyre", jobs=2, **settings)
    both.prepare([2.0, 0.0])
    assert len(both.trained) == 2 * (2 + 2 + 1)
    trained = dict(both.trained)
    for s, ctrls in each.items():
        again = both(s)
        assert list(again) == list(ctrls)
        for name, c in ctrls.items():
            if strategy_of(name) == "linear-q":
                np.testing.assert_array_equal(again[name].W, c.W)
                assert again[name].steer == c.steer
            else:
                np.testing.assert_array_equal(again[name].Q, c.Q)
    assert both.trained == trained  # nothing trained again
    with pytest.raises(ValueError, match="strengths must not be empty"):
        both.prepare([])
    with pytest.raises(TypeError, match="strengths must be an iterable"):
        both.prepare("1.0")


def test_lineup_follows_a_reproducible_ompl_plan(world):
    pytest.importorskip("ompl")
    pytest.importorskip("mqteach.baselines.ompl_planners")
    a = Lineup(world, "vortex", include=("OMPL",))(0.5)["OMPL"]
    b = Lineup(world, "vortex", include=("OMPL",))(0.5)["OMPL"]
    np.testing.assert_array_equal(a.waypoints, b.waypoints)  # seeded, iteration-bounded
    np.testing.assert_allclose(a.waypoints[0], world.start)
    assert np.hypot(*(a.waypoints[-1] - world.goal)) <= world.goal_radius


def test_cli_prints_the_table(capsys):
    code = main(
        ["drift", "--current", "uniform", "--strength", "0.2", "--seeds", "2",
         "--controllers", "A*", "optimal", "--no-progress"]
    )  # fmt: skip
    assert code == 0
    out = capsys.readouterr().out
    assert "uniform current" in out
    lines = [line.split() for line in out.splitlines()[1:]]
    assert lines[0][:3] == ["strength", "controller", "n"]
    assert [ln[1] for ln in lines[2:]] == ["A*", "optimal"]
    assert all(ln[2] == "2" for ln in lines[2:])


def test_cli_rejects_bad_arguments(capsys):
    for argv in (
        ["drift", "--current", "gyre"],
        ["drift", "--strength", "-0.5"],
        ["drift", "--seeds", "0"],
    ):
        assert main(argv) == 2
    err = capsys.readouterr().err
    assert "--strength: must be a finite number in [0, 5]" in err
    assert "invalid choice: 'gyre'" in err and "Traceback" not in err


def test_same_numbers_in_a_fresh_process(world, controllers):
    import json
    import subprocess
    import sys

    code = (
        "import json, numpy as np, mqteach\n"
        "from mqteach.model.continuous import ContinuousWorld\n"
        "from mqteach.driftworld import LearnedPolicy, PlanFollower\n"
        "from mqteach.driftworld.evaluate import evaluate\n"
        "world = ContinuousWorld.from_grid(mqteach.model.maps.wei_ni_2019())\n"
        "sol = mqteach.value_iteration(world.grid.to_mdp(), (0.5, 0.5))\n"
        "ctrls = [LearnedPolicy(sol.Q, (0.5, 0.5), label='optimal'),\n"
        "         PlanFollower(np.array([world.start, world.goal]), label='straight')]\n"
        "rows = evaluate(world, ctrls, 'vortex', 1.1, seeds=[5, 6], progress=False)\n"
        "print(json.dumps(rows))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    theirs = json.loads(out.stdout)
    mine = evaluate(world, controllers, "vortex", 1.1, seeds=[5, 6], progress=False)
    assert len(theirs) == len(mine) == 4
    for a, b in zip(mine, theirs, strict=True):
        for k in a:
            assert a[k] == b[k] or (math.isnan(a[k]) and math.isnan(b[k])), k  # JSON keeps NaN
