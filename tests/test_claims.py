"""The paper's claims as data: measured on summaries, decided by their predicates,
labelled with the windows actually measured."""

import json
from dataclasses import asdict, replace

import pytest

from mqteach.study import claims as C
from mqteach.study.experiment import COVERAGE_VISITS, StrategySummary, run_experiment


def row(name, **kw) -> StrategySummary:
    base = dict(
        strategy=name, runs=10, collision_free_runs=10, reaches_goal_runs=10,
        mean_steps_last=37.5, std_steps_last=0.5, mean_steps_first=60.0, optimal_steps=37.0,
        greedy_expected_steps=37.0, optimal_share=0.6, optimal_share_min=0.55, settles=True,
        window=200, episodes=1000,
    )  # fmt: skip
    base.update(kw)
    return StrategySummary(**base)


def test_the_seven_claims_and_their_predicates():
    rows = {
        "epsilon-greedy": row("epsilon-greedy", mean_steps_last=42.0, mean_steps_first=50.0),
        "adaptive-epsilon": row("adaptive-epsilon", mean_steps_first=55.0),
        "softmax": row("softmax", optimal_share=0.97, optimal_share_min=0.9),
    }
    claims = C.evaluate_claims(rows)
    # all but the coverage measure, which needs recorded visits
    assert [c.claim for c in claims] == [c.claim for c in C.PAPER_CLAIMS if not c.uses]
    assert len(claims) == 7 == len(C.PAPER_CLAIMS) - 1
    assert all(c.holds for c in claims), [c for c in claims if not c.holds]
    # 42 steps is 13.5 % above 37: not settled; 38.8 (4.9 %) is
    assert not C.settled(42.0, 37.0) and C.settled(38.8, 37.0) and not C.settled(38.9, 37.0)
    worse = dict(rows, softmax=row("softmax", mean_steps_first=52.0, optimal_share=0.5))
    holds = {c.claim: c.holds for c in C.evaluate_claims(worse)}
    assert not holds["softmax explores more early"]
    assert not holds["the softmax policy is right in (nearly) every cell"]
    assert not holds["softmax is right in more cells than the epsilon variants"]
    one_crash = dict(rows, softmax=row("softmax", collision_free_runs=9))
    first = C.evaluate_claims(one_crash)[0]
    assert not first.holds and "softmax: 9/10" in first.measured


def test_exploration_is_also_judged_on_coverage_when_visits_were_recorded():
    def rows(softmax, adaptive, eps):
        return {
            "epsilon-greedy": row("epsilon-greedy", mean_steps_first=50.0, coverage=eps),
            "adaptive-epsilon": row("adaptive-epsilon", mean_steps_first=55.0, coverage=adaptive),
            "softmax": row("softmax", coverage=softmax),
        }

    def early(rs):
        return [c for c in C.evaluate_claims(rs) if c.claim == "softmax explores more early"]

    steps, coverage = early(rows(0.9, 0.8, 0.7))
    assert steps.holds and coverage.holds
    assert coverage.measured == (
        f"cells visited >= {COVERAGE_VISITS} times in training: softmax 90.0%, "
        "epsilon-greedy 70.0%, adaptive-epsilon 80.0%"
    )
    assert not early(rows(0.8, 0.8, 0.7))[1].holds  # a tie is not "more"
    assert not early(rows(0.7, 0.8, 0.6))[1].holds
    tie = early(rows(1.0, 1.0, 1.0))[1]
    assert not tie.holds and "coverage cannot separate them" in tie.measured
    # one strategy without recorded visits: the coverage measure is left out
    partial = dict(rows(0.9, 0.8, 0.7), softmax=row("softmax"))
    assert len(early(partial)) == 1
    md = C.claims_markdown(rows(0.9, 0.8, 0.7))
    assert f"| cells visited >= {COVERAGE_VISITS} times |" in md and "| 90.0% |" in md
    assert "cells visited" not in C.claims_markdown(partial).split("\n")[0]


def test_claims_about_strategies_not_run_are_left_out():
    only = {"softmax": row("softmax")}
    names = [c.claim for c in C.evaluate_claims(only)]
    assert names == [
        "all strategies find a collision-free path",
        "softmax settles on the optimal episode length",
        "the softmax policy is right in (nearly) every cell",
    ]
    assert C.evaluate_claims({"roulette": row("roulette")})[0].measured == "roulette: 10/10"
    with pytest.raises(TypeError, match="ExperimentResult or a mapping"):
        C.evaluate_claims(42)


def test_windows_are_labelled_as_measured():
    short = {"softmax": row("softmax", window=50, episodes=50)}
    settles = C.evaluate_claims(short)[1]
    assert "all 50 episodes" in settles.measured and "200" not in settles.measured
    part = {"softmax": row("softmax", window=200, episodes=300), "x": row("x", episodes=300)}
    text = {c.claim: c.measured for c in C.evaluate_claims(part)}
    assert text["softmax settles on the optimal episode length"].startswith("last 200 of 300")
    assert text["softmax explores more early"].startswith("first 200 of 300 episodes")


def test_an_experiment_reads_its_claims_from_the_table():
    ex = run_experiment(runs=1, episodes=30, seed=0, progress=False)
    assert ex.window == 30 and ex.episodes == 30
    claims = ex.claims()
    assert claims == C.evaluate_claims(ex) and len(claims) == 7
    assert all("200" not in c.measured for c in claims)  # a 30-episode run says so
    md = ex.claims_markdown()
    assert md == C.claims_markdown(ex) and "mean steps, last 30" in md
    json.dumps([asdict(c) for c in claims])  # reproduce writes them as JSON
    json.dumps([asdict(s) for s in ex.summary()])
    # a custom claim is data too
    mine = replace(C.PAPER_CLAIMS[0], claim="no run collides", source="mine")
    assert [c.claim for c in C.evaluate_claims(ex, claims=(mine,))] == ["no run collides"]
