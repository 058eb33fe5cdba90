"""Notebook 07, function approximation: the numbers its text quotes, computed by the library,
and its hidden tests judged against the solution and against plausible mistakes.

The notebook checks its statements on its own run's numbers (``holds`` lines); these
tests pin the exact values behind the text for the default seed. The hidden tests are
``TEST = Test(...)`` cells (mqteach.grading.spec): :func:`judge` below draws their cases and
compares as the judge does, in this process.
"""

from __future__ import annotations

import copy
import json
import math

import nbformat
import numpy as np
import pytest
from _nbrun import run

import mqteach
from mqteach.driftworld import make_current, simulate
from mqteach.driftworld.approximate import ALPHA, MAX_MOVES, train_approximate
from mqteach.driftworld.approximate_policy import ApproximatePolicy
from mqteach.driftworld.kinematic import KinematicDrift
from mqteach.driftworld.lineup import Lineup
from mqteach.driftworld.plain_drift import PlainDrift
from mqteach.grading.builders import BUILDERS
from mqteach.grading.spec import Build, Invalid
from mqteach.learn.approx import train_linear
from mqteach.learn.features import OneHot, TileCoder
from mqteach.learn.strategies import make_strategy
from mqteach.model import maps
from mqteach.model.continuous import ContinuousWorld

ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]
SOURCE = ROOT / "instructor" / "07_function_approximation.ipynb"
NOTEBOOK = ROOT / "notebooks" / "07_function_approximation.ipynb"


@pytest.fixture(scope="module")
def world():
    return ContinuousWorld.from_grid(maps.wei_ni_2019())


def test_the_trapped_policy(world):
    """Section 1: the softmax policy of docs/drift-world.md's 1 m/s gyre (training seed 0) shuttles
    between (1, 3) and (1, 4) and never arrives."""
    policy = Lineup(world, "double-gyre", include=("softmax",), seed=0)(1.0)["softmax"]
    runs = [
        simulate(world, make_current("double-gyre", world, 1.0, seed=s), policy, seed=s)
        for s in range(3)
    ]
    assert not any(e.metrics["success"] for e in runs)
    late = runs[0].positions[len(runs[0].positions) // 2 :]
    assert sorted({world.to_cell(*p) for p in late}) == [(1, 3), (1, 4)]


def test_the_library_linear_policy(world):
    """The library's learner (the lineup's runs in section 5: replay, cells and 4 m tiles)
    at the default seed, 1 m/s, 150 episodes (gamma 0.97): 12889 decisions, all of the
    first six episodes arrive."""
    result, policy = train_approximate(world, "double-gyre", 1.0, seed=0, episodes=150)
    again, _ = train_approximate(world, "double-gyre", 1.0, seed=0, episodes=150)
    np.testing.assert_array_equal(result.W, again.W)
    assert result.W.shape == (8, 2, 21 * 21 + 8 * 36) and result.steps.sum() == 12889
    runs = [
        simulate(world, make_current("double-gyre", world, 1.0, seed=s), policy, seed=s).metrics
        for s in range(6)
    ]
    assert [m["success"] for m in runs] == [True] * 6
    assert [m["collisions"] for m in runs] == [0, 0, 1, 0, 1, 0]
    assert result.gamma == 0.97 and policy.steer == "heading"  # 1 m/s: not slower than the robot


def test_one_hot_cell_of_section_3():
    windy = maps.windy_gridworld()
    settings = dict(weights=(0.5, 0.5), strategy="softmax", episodes=10, alpha=0.5, seed=0)
    lin = train_linear(windy, OneHot(windy.n_states), **settings)
    tab = mqteach.train(windy, **settings)
    np.testing.assert_array_equal(lin.W.transpose(2, 0, 1), tab.Q)


def test_the_students_loop_of_section_4(world):
    """Section 4 trains with the solution's train_episodes (plain NumPy, dense features): the
    same seed gives the same weights; at the default seed (training seed 0) the policy arrives
    in all of the notebook's five episodes, where the trapped policy arrives in none, and at
    SEED = 1 (training seed 2, water seeds 100-104) in none: "some training seeds arrive at
    1 m/s and some do not"."""
    ns = _solutions()

    def trained(seed):
        env = PlainDrift(
            KinematicDrift(world, "double-gyre", 1.0, seed=seed), TILES(world), seed=seed
        )
        schedule = make_strategy("adaptive-epsilon").schedule_values(150)
        W = ns["train_episodes"](
            env, (0.5, 0.5), schedule, ALPHA, 0.95, np.random.default_rng(seed), MAX_MOVES
        )
        return W, env

    W, env = trained(0)
    np.testing.assert_array_equal(W, trained(0)[0])
    assert W.shape == (8, 2, 288) and env.episodes == 150
    for seed, water, arrives in ((0, range(5), [True] * 5), (2, range(100, 105), [False] * 5)):
        policy = ApproximatePolicy(trained(seed)[0], TILES(world), (0.5, 0.5))
        runs = [
            simulate(world, make_current("double-gyre", world, 1.0, seed=s), policy, seed=s)
            for s in water
        ]
        assert [e.metrics["success"] for e in runs] == arrives


def TILES(world):
    return TileCoder.of_world(world, tile=4.0, tilings=8)


def test_plain_drift_checks_its_arguments(world):
    env = KinematicDrift(world, "double-gyre", 1.0, seed=0)
    with pytest.raises(TypeError, match="env must be a KinematicDrift"):
        PlainDrift(object(), TILES(world))
    with pytest.raises(TypeError, match="feature_map"):
        PlainDrift(env, lambda x, y: 0)
    plain = PlainDrift(env, TILES(world), seed=3)
    x = plain.reset()
    assert plain.features(x).sum() == 8 and plain.features(x).shape == (288,)
    with pytest.raises(ValueError, match=r"a must be an action in \[0, 8\), got 8"):
        plain.step(x, 8)
    again = PlainDrift(KinematicDrift(world, "double-gyre", 1.0, seed=0), TILES(world), seed=3)
    assert again.reset() == x  # same seed, same start


def test_q1_example():
    from mqteach.learn.features import tile_indices

    assert tile_indices(4.0, 0.0, 4.0, 6, 2) == [1, 37]


# ------------------------------------------------------------------ the hidden tests
def _cells(kind: str) -> list[str]:
    nb = json.loads(SOURCE.read_text())
    return ["".join(c["source"]) for c in nb["cells"] if c["cell_type"] == kind]


def hidden_tests() -> dict[str, list]:
    """Question name -> its TEST objects, by executing each hidden cell (judge-side code)."""
    out, question = {}, None
    nb = json.loads(SOURCE.read_text())
    for cell in nb["cells"]:
        src = "".join(cell["source"])
        if cell["cell_type"] == "raw" and src.startswith("# BEGIN QUESTION"):
            question = src.split("name:")[1].split()[0]
        if cell["cell_type"] == "code" and src.startswith("# HIDDEN"):
            ns: dict = {}
            exec(compile(src, f"hidden {question}", "exec"), ns)
            t = ns["TEST"]
            out[question] = t if isinstance(t, list) else [t]
    return out


def judge(tests, fn=None, namespace=None):
    """None when every case is accepted, else why not (the first failing case)."""
    for t in tests:
        if t.read is not None:
            if t.read not in namespace:
                return "not answered"
            try:
                got = t.output({}, namespace[t.read])
            except Invalid as exc:
                return f"invalid: {exc}"
            verdict = t.compare({}, t.answer, got)
            if verdict:
                return verdict
            continue
        gen = np.random.default_rng(t.seed)
        answers = []
        for n, case in enumerate(t.cases(gen)):
            args = {
                k: BUILDERS[v.kind](**copy.deepcopy(v.args)) if isinstance(v, Build) else v
                for k, v in copy.deepcopy(case).items()
            }
            try:
                raw = fn(**args)
                got = t.output(case, raw)
            except Invalid as exc:
                return f"case {n}: invalid: {exc}"
            except Exception as exc:  # a submission that raises fails the case
                return f"case {n}: raised {type(exc).__name__}"
            log = {k: v.log() for k, v in args.items() if callable(getattr(v, "log", None))}
            if t.expected is not None:
                verdict = t.compare(case, t.expected(**copy.deepcopy(case)), got)
            else:
                verdict = t.check(case, got, log)
            if verdict:
                return f"case {n}: {verdict}"
            answers.append((case, got))
        if t.together is not None:
            verdict = t.together(answers)
            if verdict:
                return f"together: {verdict}"
    return None


def _solutions() -> dict:
    """The solution cells of the source, executed (with numpy as the notebook has it)."""
    ns: dict = {"np": np}
    for src in _cells("code"):
        if "# BEGIN SOLUTION" in src or "# SOLUTION" in src:
            exec(src, ns)
    return ns


def _tiles(x, y, tile, tiles, tilings, shift=(1, 3), floor=math.floor, mod=True, swap=False):
    out = []
    for k in range(tilings):
        ox, oy = shift[0] * k / tilings, shift[1] * k / tilings
        c, r = floor(x / tile + (ox % 1 if mod else ox)), floor(y / tile + (oy % 1 if mod else oy))
        if swap:
            c, r = r, c
        out.append(k * tiles * tiles + r * tiles + c)
    return out


def _update(W, phi, a, reward, phi_next, weights, alpha, gamma, terminal, mistake=None):
    W = np.array(W, dtype=float)
    w = np.asarray(weights) / np.sum(weights)
    q = W[a] @ phi
    q_next = W @ phi_next
    if terminal and mistake != "bootstrap terminal":
        y = np.asarray(reward, dtype=float)
    elif mistake == "max per objective":
        y = reward + gamma * q_next.max(axis=0)
    elif mistake == "first objective chooses":
        y = reward + gamma * q_next[int(np.argmax(q_next[:, 0]))]
    else:
        y = reward + gamma * q_next[int(np.argmax(q_next @ w))]
    beta = {
        "unscaled": alpha,
        "count": alpha / max(1, np.count_nonzero(phi)),
    }.get(mistake, alpha / float(phi @ phi))
    step = beta * np.outer(y - q, phi_next if mistake == "gradient at x'" else phi)
    if mistake == "all actions":
        W += step[None]
    else:
        W[a] += step
    return W


def test_hidden_tests_accept_the_solution():
    tests, ns = hidden_tests(), _solutions()
    assert sorted(tests) == ["q1", "q2", "q3", "q4", "q5", "q7", "q8"]
    assert judge(tests["q1"], ns["tile_indices"]) is None
    assert judge(tests["q2"], ns["semi_gradient_update"]) is None
    assert judge(tests["q3"], namespace=ns) is None and ns["MOVE_FACTOR"] == 4.0
    assert judge(tests["q4"], ns["train_episodes"]) is None
    assert judge(tests["q5"], namespace=ns) is None and ns["FAILING_PART"] == "c"
    assert judge(tests["q7"], namespace=ns) is None
    assert judge(tests["q1"], lambda **c: np.array(_tiles(**c))) is None  # an array is fine


@pytest.mark.parametrize(
    "mistake",
    [
        dict(shift=(0, 0)),  # no offsets
        dict(shift=(1, 1)),  # the same offset in x and y
        dict(mod=False),  # offsets not taken modulo one tile
        dict(floor=round),  # the nearest tile instead of the one containing x
        dict(floor=lambda v: math.ceil(v) - 1),  # an edge given to the tile before it
        dict(swap=True),  # row and column swapped
    ],
)
def test_q1_rejects_mistakes(mistake):
    assert judge(hidden_tests()["q1"], lambda **c: _tiles(**c, **mistake)) is not None


@pytest.mark.parametrize(
    "mistake",
    [
        "unscaled",
        "count",
        "max per objective",
        "first objective chooses",
        "bootstrap terminal",
        "gradient at x'",
        "all actions",
    ],
)
def test_q2_rejects_mistakes(mistake):
    assert judge(hidden_tests()["q2"], lambda **c: _update(**c, mistake=mistake)) is not None
    assert judge(hidden_tests()["q2"], lambda **c: _update(**c)) is None


def test_q8_the_grader_passes_the_solutions_features_and_fails_those_too_coarse():
    """Question 8's judge: the solution's 2 m tiles in 2 tilings (242 features) arrive in
    60 of the 60 hidden episodes; 10 m tiles in one tiling (9 features, too coarse to tell
    the hazard zones apart) in 20, one constant feature (the same move everywhere) in 3
    (`python -m benchmarks.features` measures the designs on other seeds)."""
    test = hidden_tests()["q8"][0]
    ns = _solutions()
    assert judge([test], ns["my_features"]) is None
    assert judge([test], lambda x, y: np.ones(1)) == (
        "together: over your features the learner arrived in 3 of 60 episodes at 2 m/s (5%); "
        "80% are needed"
    )
    coarse = TileCoder(20.0, 20.0, tile=10.0, tilings=1)

    def blurred(x, y):
        phi = np.zeros(coarse.n_features)
        phi[coarse.indices(x, y)] = 1.0
        return phi

    assert judge([test], blurred) == (
        "together: over your features the learner arrived in 20 of 60 episodes at 2 m/s (33%); "
        "80% are needed"
    )


def _diverging(x, y):
    """16 of 256 features at random per 0.5 m square, values up to 1000: semi-gradient TD
    over them diverges (the judge says so rather than failing on the exception)."""
    gen = np.random.default_rng(int(2 * x) * 40 + int(2 * y))
    phi = np.zeros(256)
    phi[gen.choice(256, 16, replace=False)] = gen.uniform(-1000.0, 1000.0, 16)
    return phi


@pytest.mark.parametrize(
    "features, why",
    [
        (lambda x, y: np.eye(257)[0], "case 0: a 1-D array of 1 to 256 features expected"),
        (lambda x, y: np.ones(17), "case 0: 17 non-zero features at (0.25, 0.25); 1 to 16"),
        (lambda x, y: np.zeros(4), "case 0: 0 non-zero features"),
        (lambda x, y: np.full(2, 1e4), "case 0: a feature of 10000 at (0.25, 0.25)"),
        (lambda x, y: np.ones((2, 2)), "case 0: a 1-D array of 1 to 256 features expected"),
        (lambda x, y: np.array([1.0, np.nan if x > 3 else 0.0]), "case 6: invalid: every value"),
        (lambda x, y: None, "case 0: invalid"),
        (lambda x, y: np.ones(1 if x < 10 else 2), "together: the features must have one length"),
        (_diverging, "together: over your features the learner could not be trained: the weights"),
    ],
)
def test_q8_refuses_features_of_the_wrong_form_or_that_diverge(features, why):
    assert judge(hidden_tests()["q8"], features).startswith(why)


def test_q3_q5_q7_reject_wrong_answers():
    tests = hidden_tests()
    for wrong in (0.5, 8.0, "4", True):
        assert judge(tests["q3"], namespace={"MOVE_FACTOR": wrong}) is not None
    for wrong in ("bootstrapping", "function approximation", "Off-policy", 2):
        assert judge(tests["q7"], namespace={"TRIAD_PART": wrong}) is not None
    for wrong in ("a", "b", "d", "C"):
        assert judge(tests["q5"], namespace={"FAILING_PART": wrong}) is not None


def _loop(env, weights, epsilons, alpha, gamma, rng, max_steps, mistake=None):
    """train_episodes with one plausible mistake (None: right, ties to the first action)."""
    ns = _solutions()
    update = ns["semi_gradient_update"]
    w = np.asarray(weights) / np.sum(weights)
    W = np.zeros((env.n_actions, env.n_objectives, env.n_features))
    for epsilon in epsilons:
        x = env.reset()
        phi = env.features(x)
        a = None
        for _ in range(max_steps + (mistake == "one step too many")):
            explore = rng.random() < (0.0 if mistake == "never explores" else epsilon)
            if mistake == "sarsa" and a is not None:
                pass  # the action chosen for x at the last step
            elif explore:
                a = int(rng.integers(env.n_actions))
            else:
                a = int(np.argmax((W @ phi) @ w))
            reward, x_next, terminal = env.step(x, a)
            phi_next = env.features(x_next)
            if mistake == "sarsa":
                nxt = int(rng.integers(env.n_actions)) if rng.random() < epsilon else None
                a_next = int(np.argmax((W @ phi_next) @ w)) if nxt is None else nxt
                y = reward if terminal else reward + gamma * (W[a_next] @ phi_next)
                W = W.copy()
                W[a] += alpha / (phi @ phi) * np.outer(y - W[a] @ phi, phi)
            else:
                W = update(W, phi, a, reward, phi_next, weights, alpha, gamma,
                           terminal and mistake != "bootstraps the goal")  # fmt: skip
            if mistake == "sarsa":
                a = a_next
            if terminal and mistake != "runs past the goal":
                break
            x, phi = x_next, phi_next
    return W


def test_q4_accepts_first_action_ties():
    assert judge(hidden_tests()["q4"], _loop) is None


@pytest.mark.parametrize(
    "mistake",
    ["never explores", "sarsa", "bootstraps the goal", "runs past the goal", "one step too many"],
)
def test_q4_rejects_mistakes(mistake):
    assert judge(hidden_tests()["q4"], lambda **c: _loop(**c, mistake=mistake)) is not None


def test_student_notebook_holds_no_solution():
    text = NOTEBOOK.read_text()
    for marker in (
        "# HIDDEN",
        "BEGIN SOLUTION",
        "_reference",
        "MOVE_FACTOR = 4.0",
        '"off-policy"  #',
        "rng.choice(np.flatnonzero(v == v.max()))",
    ):
        assert marker not in text
    nb = json.loads(text)
    first = "".join(nb["cells"][0]["source"])
    assert "../docs/glossary.md" in first and "What you need first" in first
    assert first.startswith("# 07 ·")  # the title first, then the grader cell
    assert "grader = Notebook(" in "".join(nb["cells"][1]["source"])
    sources = ["".join(c["source"]) for c in nb["cells"]]
    summary = next(i for i, s in enumerate(sources) if "## Summary" in s)
    # the Summary ends the lesson; only the hand-in (its text and grader.export()) follows
    assert summary == len(sources) - 3 and "## Hand in" in sources[-2]
    assert sources[-1] == "grader.export()"
    assert any("**Question 6 ·" in s for s in sources[:summary])  # the written one before it
    prompts = [s.split("**Question ")[1] for s in sources if "**Question " in s]
    assert [f"**Question {p.split(' ·')[0]}" for p in prompts] == [
        f"**Question {n}" for n in range(1, 9)
    ]


@pytest.mark.slow
def test_the_diagnosis_section_5_quotes(world):
    """Section 5's diagnosis, `python -m benchmarks.approximate --diagnose`: the DP policy
    flown in the kinematic model arrives in 100 % at 0-3 m/s; trained from the DP weights
    (one feature per cell) with the one-sample update alone, 100 / 100 / 40 / 50 %, with
    replay 100 % at every strength; the median action gap 0.11 (0.10 at 3 m/s, which the
    text rounds with the others); the TD noise 0.34 / 0.50 / 0.55 / 1.06."""
    from benchmarks.approximate import diagnose

    rows = diagnose(world, [0.0, 1.0, 2.0, 3.0])
    assert [r["dp_arrives"] for r in rows] == [1.0, 1.0, 1.0, 1.0]
    assert [r["trained_from_dp_arrives"] for r in rows] == [1.0, 1.0, 0.4, 0.5]
    assert [r["with_replay_arrives"] for r in rows] == [1.0, 1.0, 1.0, 1.0]
    assert [round(r["action_gap"], 2) for r in rows] == [0.11, 0.11, 0.11, 0.10]
    assert [round(r["td_noise"], 2) for r in rows] == [0.34, 0.50, 0.55, 1.06]


HOLDS = 15  # the notebook's holds lines: every section's statements reached


def _solved(nb):
    """The student notebook with the source's solutions in its answer cells, in order."""
    solutions = [src for src in _cells("code") if "# BEGIN SOLUTION" in src or "# SOLUTION" in src]
    answers = [
        c
        for c in nb.cells
        if c.cell_type == "code" and "otter_answer_cell" in c.metadata.get("tags", [])
    ]
    assert len(answers) == len(solutions) == 7
    for cell, src in zip(answers, solutions):
        assert cell.source.split()[:2] == src.split()[:2], (cell.source, src)  # the same name
        lines = [
            ln
            for ln in src.splitlines()
            if ln.strip() not in ("# BEGIN SOLUTION", "# END SOLUTION")
        ]
        cell.source = "\n".join(ln.replace("  # SOLUTION", "") for ln in lines)
    return nb


@pytest.mark.slow
@pytest.mark.parametrize("solved", [False, True], ids=["blank", "solved"])
@pytest.mark.parametrize("seed", range(10))
def test_every_statement_holds_for_seeds_0_to_9(seed, solved):
    """Issue 28: with SEED 0-9, blank (the library's fallbacks) and solved, every holds
    line of 07 is true and every section's statements are reached."""
    nb = nbformat.read(NOTEBOOK, as_version=4)
    params = [c for c in nb.cells if "parameters" in c.metadata.get("tags", [])]
    assert len(params) == 1 and "SEED = 0" in params[0].source
    params[0].source = params[0].source.replace("SEED = 0", f"SEED = {seed}")
    run(_solved(nb) if solved else nb, NOTEBOOK.parent)
    text = ""
    for cell in nb.cells:
        for o in cell.get("outputs", []):
            assert o.get("output_type") != "error", f"{o.get('ename')}: {o.get('evalue')}"
            text += o.get("text", "") + "\n"
    assert "not written yet" not in text if solved else "not written yet" in text
    assert "NOT in this run" not in text, [ln for ln in text.splitlines() if "NOT in" in ln]
    assert sum(ln.startswith("holds ") for ln in text.splitlines()) == HOLDS
