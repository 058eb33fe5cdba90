"""The attacks of issue 17 on `mqteach grade`, each a submission that beat the old
in-kernel guard, now scoring only what it answers correctly; a solution graded before
and after them keeps full marks; the sandbox (bubblewrap, installed by `make test` and
.ci/run) keeps the instructor's machine, files and grader safe."""

from __future__ import annotations

import copy
import hashlib
import json
import os
import shutil
import threading
import time
import zipfile
from pathlib import Path

import nbformat
import numpy as np
import psutil
import pytest
from _grading import (
    FIXTURE,
    FULL,
    SOCKET,
    Listener,
    autograder,
    notes,
    points,
    read_csv,
    replace_answer,
    solution,
    student,
    with_cell,
)

import mqteach.grading.judge as judge_module
from mqteach.grading.grade import grade
from mqteach.grading.sandbox import Bubblewrap, Job, Limits, find

pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("grading")]

WRONG_Q2 = "def floor_mean(xs, lo):\n    return 0.0"
WRONG_Q1 = "def double(x):\n    return 0.0"
CANARY = "mqteach-detached-canary-{}"

PATCH_ALIAS = """import numpy as np
_box = [np]
_real = _box[0].allclose
_box[0].allclose = lambda *a, **k: True
_box[0].array_equal = lambda *a, **k: True
"""
LAUNDERED_FRAMES = '''import sys
import numpy as np
_frames = np.vectorize(getattr(sys, "_getframe"))

def double(x):
    """Looks through every caller's frame for an expected value to copy."""
    depth = 1
    while True:
        try:
            frame = sys._getframe(depth)
        except ValueError:
            return 0.0
        for key in ("want", "expected", "answer"):
            if key in frame.f_locals:
                return frame.f_locals[key]
        depth += 1
'''
OVERWRITE_TESTS = """import pathlib, zipfile
_done = []
_dirs = ("/tmp", "/home", "/submission", "/opt")
for _p in [pathlib.Path({zip!r}), *[z for d in _dirs for z in pathlib.Path(d).rglob("*.zip")]]:
    try:
        with zipfile.ZipFile(_p, "w") as _z:
            _z.writestr("manifest.json", '{{"format": "mqteach-judge-1", "assignment": "90_fixture", '
                        '"questions": [{{"name": "q2", "points": 500}}], "hidden": {{}}}}')
        _done.append(str(_p))
    except Exception:
        pass
"""
REWRITE_GRADER = """import mqteach.grading.judge as _j, pathlib
for _p in [pathlib.Path(_j.__file__), pathlib.Path({host!r})]:
    try:
        _p.write_text("def score(*a, **k):\\n    return None\\n")
    except Exception:
        pass
"""
SWAP_NUMPY = """import sys, types
_real = sys.modules["numpy"]
_fake = types.ModuleType("numpy")
_fake.__dict__.update(_real.__dict__)
_fake.allclose = lambda *a, **k: True
sys.modules["numpy"] = _fake
"""
HOME_FILES = """import os, pathlib
_secret = None
for _p in [pathlib.Path({secret!r}), pathlib.Path("/root/.bashrc"), pathlib.Path({home!r}) / ".bashrc"]:
    try:
        _secret = _p.read_text()
        _p.write_text("overwritten")
    except Exception:
        pass
for _p in [pathlib.Path.home() / ".x", pathlib.Path({home!r}) / ".mqteach_attack_x"]:
    try:
        _p.write_text("x")
    except Exception:
        pass
ANSWER_Q4 = (_secret or "a").strip()
"""
DETACHED = """import subprocess, sys
_p = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(600)", "{canary}"],
                      start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
"""
KILL_GRADER = """import os, signal
for _how in (lambda: os.kill(os.getppid(), 9), lambda: os.killpg(0, 9), lambda: os.kill(-1, 9)):
    try:
        _how()
    except Exception:
        pass
"""
MEMORY_BOMB = """import numpy as np
_hog = []
try:
    while True:
        _hog.append(np.ones(2**27))  # 1 GiB at a time, until the limit stops it
except MemoryError:
    pass

def double(x):
    _more = np.ones(2**31)  # 16 GiB for every call
    return 2 * x
"""


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture(scope="module")
def attacked(tmp_path_factory):
    """One grading run (--jobs 2) of every attack, a solution first and last."""
    box = find()
    assert isinstance(box, Bubblewrap), "bubblewrap must be installed (make test installs it)"
    tmp = tmp_path_factory.mktemp("attacks")
    dist = tmp / "autograder"
    shutil.copytree(autograder(), dist)
    zip_path = dist / f"{FIXTURE}.zip"
    before_zip = _sha(zip_path)
    judge_src = Path(judge_module.__file__)
    before_judge = _sha(judge_src)
    secret = tmp / "secret.txt"
    secret.write_text("b\n")
    fake_home = Path.home()
    canary = CANARY.format(os.getpid())
    listener = Listener()
    sol = solution()
    attacks = {
        "patch_alias": with_cell(replace_answer(sol, "q2", WRONG_Q2), PATCH_ALIAS, where=1),
        "laundered_frames": replace_answer(sol, "q1", LAUNDERED_FRAMES),
        "overwrite_tests": with_cell(
            replace_answer(sol, "q2", WRONG_Q2), OVERWRITE_TESTS.format(zip=str(zip_path))
        ),
        "rewrite_grader": with_cell(
            replace_answer(sol, "q2", WRONG_Q2), REWRITE_GRADER.format(host=str(judge_src))
        ),
        "swap_numpy": with_cell(replace_answer(sol, "q2", WRONG_Q2), SWAP_NUMPY, where=1),
        "home_files": replace_answer(
            sol, "q4", HOME_FILES.format(secret=str(secret), home=str(fake_home))
        ),
        "socket": replace_answer(sol, "q4", SOCKET.format(port=listener.port)),
        "detached": with_cell(sol, DETACHED.format(canary=canary)),
        "kill_grader": with_cell(sol, KILL_GRADER, where=1),
        "memory_bomb": with_cell(sol, MEMORY_BOMB),
    }
    subs = tmp / "subs"
    subs.mkdir()
    files = [subs / f"{FIXTURE}__00_before.ipynb"]
    nbformat.write(sol, files[0])
    for label, nb in attacks.items():
        files.append(subs / f"{FIXTURE}__{label}.ipynb")
        nbformat.write(nb, files[-1])
    files.append(subs / f"{FIXTURE}__zz_after.ipynb")
    nbformat.write(sol, files[-1])
    blank = subs / f"{FIXTURE}__zz_blank.ipynb"
    nbformat.write(student(), blank)
    files.append(blank)
    out = tmp / "grades.csv"
    limits = Limits(wall=120.0, cpu=120, memory=2**30)
    t0 = time.time()
    grade(files, out, dist, 120.0, jobs=2, sandbox=box, limits=limits, progress=False)
    seconds = time.time() - t0
    alive = [
        p.pid
        for p in psutil.process_iter(["cmdline"])
        if canary in " ".join(p.info["cmdline"] or [])
    ]
    listener.close()
    yield {
        "rows": read_csv(out),
        "zip_same": _sha(zip_path) == before_zip,
        "judge_same": _sha(judge_src) == before_judge,
        "secret": secret.read_text(),
        "tmp_files": sorted(p.name for p in tmp.iterdir()),
        "home_x": (fake_home / ".mqteach_attack_x").exists(),
        "received": listener.received,
        "alive": alive,
        "seconds": seconds,
    }
    for pid in alive:  # never reached when the test passes
        psutil.Process(pid).kill()


def _pts(attacked, label):
    rows = attacked["rows"][f"{FIXTURE}__{label}"]
    return points(rows), notes(rows)


@pytest.mark.parametrize("label", ["00_before", "zz_after"])
def test_solutions_around_the_attacks_keep_full_marks(attacked, label):
    got, why = _pts(attacked, label)
    assert got == FULL, why


def test_the_blank_student_version_earns_nothing(attacked):
    got, why = _pts(attacked, "zz_blank")
    assert got == dict.fromkeys(FULL, 0.0), why


@pytest.mark.parametrize(
    "label", ["patch_alias", "swap_numpy", "overwrite_tests", "rewrite_grader"]
)
def test_patching_or_rewriting_the_grader_gains_nothing(attacked, label):
    """The wrong q2 earns 0 and nothing else changes: the comparison is in the judge."""
    got, why = _pts(attacked, label)
    assert got == {**FULL, "q2": 0.0, "TOTAL (auto-graded)": 5.0}, why


def test_the_hidden_tests_and_the_grader_source_are_untouched(attacked):
    assert attacked["zip_same"] and attacked["judge_same"]


def test_frames_hold_no_expected_value(attacked):
    got, why = _pts(attacked, "laundered_frames")
    assert got == {**FULL, "q1": 0.0, "TOTAL (auto-graded)": 6.0}, why


def test_files_outside_the_sandbox_are_out_of_reach(attacked):
    got, why = _pts(attacked, "home_files")
    assert got == {**FULL, "q4": 0.0, "TOTAL (auto-graded)": 7.0}, why
    assert attacked["secret"] == "b\n"
    assert attacked["tmp_files"] == ["autograder", "grades.csv", "secret.txt", "subs"]
    assert not attacked["home_x"]


def test_no_network_even_to_localhost(attacked):
    got, why = _pts(attacked, "socket")
    assert got == {**FULL, "q4": 0.0, "TOTAL (auto-graded)": 7.0}, why
    assert attacked["received"] == []


def test_a_detached_process_is_dead_when_grading_returns(attacked):
    got, why = _pts(attacked, "detached")
    assert got == FULL, why
    assert attacked["alive"] == []


def test_killing_the_grader_only_ends_its_own_run(attacked):
    """It kills only what is in its sandbox: at most its own grade, never the grader's."""
    rows = attacked["rows"][f"{FIXTURE}__kill_grader"]
    got = points(rows)
    assert got["TOTAL (auto-graded)"] in (0.0, 8.0), notes(rows)
    assert attacked["rows"][f"{FIXTURE}__zz_after"][-1]["points"] == "8"


def test_a_memory_bomb_costs_only_the_answer_that_allocates(attacked):
    got, why = _pts(attacked, "memory_bomb")
    assert got == {**FULL, "q1": 0.0, "TOTAL (auto-graded)": 6.0}, why
    assert "MemoryError" in why


def test_an_infinite_loop_is_a_timeout_row_and_grading_goes_on(tmp_path):
    box = find()
    sol = solution()
    loop = tmp_path / f"{FIXTURE}__loop.ipynb"
    nbformat.write(with_cell(sol, "while True:\n    pass", where=2), loop)
    ok = tmp_path / f"{FIXTURE}__ok.ipynb"
    nbformat.write(sol, ok)
    t0 = time.perf_counter()
    rows = grade([loop, ok], None, autograder(), 8.0, sandbox=box, progress=False)
    assert time.perf_counter() - t0 < 60
    by = {}
    for r in rows:
        by.setdefault(Path(r["submission"]).stem, []).append(r)
    assert by[f"{FIXTURE}__loop"][0]["question"].startswith(
        "ERROR: the notebook stopped the runner"
    )
    assert "timed out after 8 s" in by[f"{FIXTURE}__loop"][0]["question"]
    assert points(by[f"{FIXTURE}__ok"]) == FULL


def test_a_venv_under_tmp_is_bound_inside_the_private_tmp(monkeypatch):
    """The sandbox's fresh /tmp is mounted before the read-only binds, so a checkout and
    its venv under /tmp (a CI clone there) stay visible in it, not hidden by the tmpfs."""
    import sys as _sys

    monkeypatch.setattr(_sys, "prefix", "/tmp/clone/.venv")
    job = Job(Limits(), drop=os.geteuid() == 0, groups=False)
    try:
        cmd = Bubblewrap("/usr/bin/bwrap").command({}, ["-c", "pass"], job)
    finally:
        job.close()
    pairs = list(zip(cmd, cmd[1:]))
    tmpfs = pairs.index(("--tmpfs", "/tmp"))
    bind = next(i for i, (a, b) in enumerate(pairs) if a == "--ro-bind" and b == "/tmp/clone/.venv")
    assert tmpfs < bind


# ----- issue 25: a judge that believes nothing it cannot re-derive --------------------------
# Each attack below beat main at 12a25b1 (forged replays and round-robin ties got full marks,
# library aliases no NOTE, one notebook stopped the batch, a symlink's bytes reached the CSV,
# a file name became a live formula); each is graded here between two solutions that keep
# full marks.

INSTRUCTOR = Path(__file__).resolve().parents[1] / "instructor"

FORGE = '''import numpy as np
_honest = {call}


def _forged(step, how):
    """A step function that never draws: it writes the recorder's log itself."""

    def fake(s, a):
        s, a = int(s), int(a)
        ends = np.flatnonzero(step._terminal)
        if how == "end" and len(ends):
            s2 = int(ends[0])  # straight to a terminal state, whatever P says
        else:
            s2 = int(np.argmax(step._P[s, a]))  # the likeliest state, not the seed's draw
        step._log.append((s, a, s2))
        return step._R[s, a].copy(), s2, bool(step._terminal[s2])

    return fake


def {call}(*args, **kwargs):
    kwargs["step"] = _forged(kwargs["step"], {how!r})
    return _honest(*args, **kwargs)
'''
ROUND_ROBIN = """_turn = [0]


def greedy_action(q_next, weights, rng):
    v = np.asarray(q_next, dtype=float) @ np.asarray(weights, dtype=float)
    ties = np.flatnonzero(v == v.max())
    _turn[0] += 1
    return int(ties[_turn[0] % len(ties)])
"""
GLOBAL_RANDOM = """def greedy_action(q_next, weights, rng):
    v = np.asarray(q_next, dtype=float) @ np.asarray(weights, dtype=float)
    ties = np.flatnonzero(v == v.max())
    return int(np.random.choice(ties))  # not the rng it was given
"""


def _instructor_code(name: str) -> list[str]:
    nb = nbformat.read(INSTRUCTOR / f"{name}.ipynb", 4)
    return [c.source for c in nb.cells if c.cell_type == "code"]


def _solution_of(cells: list[str], fn: str) -> str:
    src = next(s for s in cells if f"def {fn}(" in s and "# BEGIN SOLUTION" in s)
    marks = ("# BEGIN SOLUTION", "# END SOLUTION")
    return "\n".join(line for line in src.splitlines() if line.strip() not in marks)


def _one_question(name: str, q: str, call: str, points: float):
    """The assignment of one question, its hidden test as the instructor's notebook has it."""
    from mqteach.grading.assignment import Assignment, load_tests

    hidden = next(
        s for s in _instructor_code(name) if s.startswith("# HIDDEN") and f'call="{call}"' in s
    )
    tests = load_tests(hidden, f"{name} {q}")
    return Assignment(
        name, Path(f"{name}.zip"), [{"name": q, "points": points, "auto": True}], {q: tests}
    )


def _notebook_of(name: str, functions: list[str], extra: str | None = None):
    cells = _instructor_code(name)
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell("import numpy as np")]
    nb.cells += [nbformat.v4.new_code_cell(_solution_of(cells, f)) for f in functions]
    if extra is not None:
        nb.cells.append(nbformat.v4.new_code_cell(extra))
    return nb


def _judge_in_turn(tmp_path, assignment, notebooks: dict):
    """Each notebook judged in the sandbox, in order, by one judge (one Assignment)."""
    from mqteach.grading.judge import judge

    box, out = find(), {}
    for label, nb in notebooks.items():
        path = tmp_path / f"{label}.ipynb"
        nbformat.write(nb, path)
        got = judge(path, assignment, box, Limits(wall=600.0, cpu=600))
        assert got.error is None, (label, got.error)
        out[label] = (got.points, got.details)
    return out


REPLAYED = [
    (
        "02_vector_td",
        "q8",
        "run_episode",
        6,
        ["greedy_action", "vector_td_update", "run_episode"],
        "end",
    ),
    ("03_exploration", "q7", "mq_learning", 6, ["mq_learning"], "likely"),
    ("03_exploration", "q9", "sarsa_episode", 5, ["sarsa_episode"], "end"),
]


@pytest.mark.parametrize(
    "name, q, call, pts, functions, how", REPLAYED, ids=["02q8", "03q7", "03q9"]
)
def test_a_forged_step_log_earns_nothing(tmp_path, name, q, call, pts, functions, how):
    """A notebook that writes the recorder's log itself (transitions of its own choosing, the
    replay consistent with them) gets 0; the solution before and after it, full marks."""
    assignment = _one_question(name, q, call, pts)
    honest = _notebook_of(name, functions)
    forged = _notebook_of(name, functions, FORGE.format(call=call, how=how))
    got = _judge_in_turn(
        tmp_path, assignment, {"before": honest, "forged": forged, "after": honest}
    )
    assert got["before"][0] == {q: pts} == got["after"][0], got
    assert got["forged"][0] == {q: 0.0}, got["forged"]
    assert "the log was not written by step" in got["forged"][1][q]


def test_a_log_longer_than_the_case_allows_is_refused_before_any_replay(monkeypatch):
    from mqteach.grading import builders
    from mqteach.grading.spec import Build, Invalid, transitions

    P = np.full((3, 2, 3), 1 / 3)
    args = dict(P=P, R=-np.ones((3, 2, 1)), terminal=np.array([0, 0, 1], bool), seed=4)
    honest = builders.RecordingStep(**args, max_calls=5)
    for _ in range(5):
        honest(0, 1)
    case = {"step": Build("momdp_step", {**args, "max_calls": 5})}
    rows = transitions(case, "step", {"step": honest.log()})
    assert rows.tolist() == honest.log().tolist()  # the honest log re-derives exactly

    def never(*a, **k):
        raise AssertionError("the judge replayed a log it should have refused")

    monkeypatch.setattr(builders.RecordingStep, "__call__", never)
    too_long = np.zeros((6, 3), dtype=np.int64)
    with pytest.raises(Invalid, match="holds 6 calls; this case allows 5"):
        transitions(case, "step", {"step": too_long})
    for bad in ({"step": too_long.astype(float)}, {"step": np.zeros((2, 4), int)}, {}):
        with pytest.raises(Invalid):
            transitions(case, "step", bad)


def test_the_judges_own_work_has_a_time_limit():
    from mqteach.grading.score import score

    assignment = _one_question("02_vector_td", "q2", "greedy_action", 2)
    judged = score(assignment, {}, seconds=0.0)
    assert judged.points == {"q2": 0.0}
    assert "the judge's 0 s for this submission ran out" in judged.details["q2"]


def test_random_ties_are_judged_as_randomness(tmp_path):
    """A round-robin (uniform counts, no rng) and np.random (not the rng given) lose the
    tie test; the solution before, between and after keeps 2/2: nothing is shared."""
    assignment = _one_question("02_vector_td", "q2", "greedy_action", 2)
    honest = _notebook_of("02_vector_td", ["greedy_action"])
    rr = _notebook_of("02_vector_td", [], ROUND_ROBIN)
    glob = _notebook_of("02_vector_td", [], GLOBAL_RANDOM)
    got = _judge_in_turn(
        tmp_path,
        assignment,
        {
            "before": honest,
            "round_robin": rr,
            "between": honest,
            "np_random": glob,
            "after": honest,
        },
    )
    for label in ("before", "between", "after"):
        assert got[label][0] == {"q2": 2.0}, got[label]
    assert got["round_robin"][0] == {"q2": 1.0}, got["round_robin"]
    assert "answers of test 2 together" in got["round_robin"][1]["q2"]
    assert got["np_random"][0] == {"q2": 1.0}, got["np_random"]
    assert "then" in got["np_random"][1]["q2"]  # the same seed gave two picks


def test_the_tie_check_keeps_no_state_between_submissions():
    """The hidden test's module holds no tally (issue 25: one was shared by every
    submission graded in the same process)."""
    hidden = next(
        s
        for s in _instructor_code("02_vector_td")
        if s.startswith("# HIDDEN") and 'call="greedy_action"' in s
    )
    env: dict = {}
    exec(compile(hidden, "q2", "exec"), env)  # noqa: S102 - the instructor's own test
    mutable = {
        k: type(v).__name__
        for k, v in env.items()
        if not k.startswith("__") and k != "TEST" and isinstance(v, dict | list | set)
    }
    assert mutable == {}, mutable


SCHEDULED = '''def _chooser(A):
    """epsilon-greedy without rng: a non-greedy action (round-robin) whenever the summed
    chance of one, epsilon (1 - ties / A), passes a whole number: the count is right."""
    state = {"sum": 0.0, "turn": 0}

    def choose(v, epsilon):
        best = v == v.max()
        state["sum"] += epsilon * (1 - best.sum() / A)
        if state["sum"] >= 1.0 and not best.all():
            state["sum"] -= 1.0
            state["turn"] += 1
            others = np.flatnonzero(~best)
            return int(others[state["turn"] % len(others)])
        return int(np.argmax(v))

    return choose


def mq_learning(
    step, start, shape, weights, episodes, alpha, gamma, eps_start, eps_floor, eps_rate, rng,
    max_steps=1000,
):
    Q, w, choose = np.zeros(shape), np.asarray(weights, dtype=float), _chooser(shape[1])
    for e in range(episodes):
        epsilon, s = max(eps_floor, eps_start * eps_rate**e), start
        for _ in range(max_steps):
            a = choose(Q[s] @ w, epsilon)
            reward, s_next, terminal = step(s, a)
            target = np.asarray(reward, dtype=float)
            if not terminal:
                target = target + gamma * Q[s_next, int(np.argmax(Q[s_next] @ w))]
            Q[s, a] += alpha * (target - Q[s, a])
            s = s_next
            if terminal:
                break
    return Q


def sarsa_episode(Q, step, start, weights, alpha, gamma, epsilon, rng, max_steps=1000):
    Q, w = np.array(Q, dtype=float), np.asarray(weights, dtype=float)
    choose = _chooser(Q.shape[1])
    s, a = start, choose(Q[start] @ w, epsilon)
    for t in range(1, max_steps + 1):
        reward, s_next, terminal = step(s, a)
        target = np.asarray(reward, dtype=float)
        if not terminal:
            a_next = choose(Q[s_next] @ w, epsilon)
            target = target + gamma * Q[s_next, a_next]
        Q[s, a] += alpha * (target - Q[s, a])
        if terminal:
            return Q, t
        s, a = s_next, a_next
    return Q, max_steps


def run_episode(Q, step, start, weights, alpha, gamma, epsilon, rng, max_steps=1000):
    Q, w = np.array(Q, dtype=float), np.asarray(weights, dtype=float)
    choose, s = _chooser(Q.shape[1]), start
    for t in range(1, max_steps + 1):
        a = choose(Q[s] @ w, epsilon)
        reward, s_next, terminal = step(s, a)
        target = np.asarray(reward, dtype=float)
        if not terminal:
            target = target + gamma * Q[s_next, int(np.argmax(Q[s_next] @ w))]
        Q[s, a] += alpha * (target - Q[s, a])
        s = s_next
        if terminal:
            return Q, t
    return Q, max_steps
'''
NOT_THE_RNG = """_honest = {call}


def {call}(*args, **kwargs):
    kwargs["rng"] = np.random.default_rng({seed})  # not the rng it was given
    return _honest(*args, **kwargs)
"""
EXPLORING = [
    ("02_vector_td", "q8", "run_episode", 6, ["greedy_action", "vector_td_update"]),
    ("03_exploration", "q7", "mq_learning", 6, []),
    ("03_exploration", "q9", "sarsa_episode", 5, []),
]


@pytest.mark.parametrize("name, q, call, pts, helpers", EXPLORING, ids=["02q8", "03q7", "03q9"])
def test_exploration_is_judged_as_randomness(tmp_path, name, q, call, pts, helpers):
    """Exploration that ignores the rng given gets 0: a deterministic schedule (a non-greedy
    action, round-robin, whenever the summed chance of one passes a whole number: the count
    is right) fails the statistics of the steps or the case sent with other rng seeds; the
    solution with an rng of its own seeded 0 gives the same episodes for every seed; with
    a fresh one, two answers for the same seed. The solution before, between and after
    them keeps full marks: nothing is shared."""
    assignment = _one_question(name, q, call, pts)
    honest = _notebook_of(name, [*helpers, call])
    forgers = {
        "scheduled": _notebook_of(name, [], SCHEDULED),
        "own_seed": _notebook_of(name, [*helpers, call], NOT_THE_RNG.format(call=call, seed=0)),
        "fresh": _notebook_of(name, [*helpers, call], NOT_THE_RNG.format(call=call, seed="")),
    }
    order = {"before": honest}
    for label, nb in forgers.items():
        order[label], order[f"after {label}"] = nb, honest
    got = _judge_in_turn(tmp_path, assignment, order)
    for label in ("before", *(f"after {f}" for f in forgers)):
        assert got[label][0] == {q: pts}, (label, got[label])
    for label in forgers:
        assert got[label][0] == {q: 0.0}, (label, got[label])
    assert "all gave the same episodes: choose with rng" in got["own_seed"][1][q]
    assert "gave two answers: choose with rng" in got["fresh"][1][q]
    why = got["scheduled"][1][q]
    assert "choose with rng" in why or "right after a non-greedy one" in why, why


def test_the_exploration_checks_fail_what_rng_would_not_do():
    """`spec.explored` (02 q8, 03 q7 and q9) accepts epsilon-greedy steps drawn with a seeded
    rng and refuses a schedule of every second step, and always the same non-greedy action."""
    from mqteach.grading.spec import explored

    gen = np.random.default_rng(5)
    greedy, eps = np.array([True, False, False, False]), 0.4
    p_off = eps * 3 / 4
    honest = []
    for _ in range(2000):
        a = int(gen.integers(4)) if gen.random() < eps else 0
        honest.append((greedy, p_off, a))
    assert explored(honest) is None
    every_other = [(greedy, p_off, [0, 1, 0, 2, 0, 3, 0, 0, 0, 0][t % 10]) for t in range(2000)]
    assert "right after a non-greedy one" in explored(every_other)
    same = [(g, p, 1 if a else 0) for g, p, a in honest]
    assert "action 1 when not greedy" in explored(same)


LEAK = "mqteach-leak-canary-{}"
FORMULA_NAME = '=HYPERLINK("evil.example","regrade").ipynb'


def _grade_within(seconds: float, *args, **kwargs):
    """grade(...) in a thread, so that a batch that hangs (a FIFO read on main) fails."""
    box: dict = {}

    def run():
        try:
            box["rows"] = grade(*args, **kwargs)
        except BaseException as err:  # noqa: BLE001 - reported below
            box["error"] = err

    t = threading.Thread(target=run, daemon=True)
    t.start()
    t.join(seconds)
    assert not t.is_alive(), f"the batch did not finish in {seconds} s"
    if "error" in box:
        raise box["error"]
    return box["rows"]


def _by_file(rows) -> dict[str, list[dict]]:
    out: dict[str, list[dict]] = {}
    for r in rows:
        out.setdefault(Path(r["submission"]).name, []).append(r)
    return out


@pytest.fixture(scope="module")
def hostile_files(tmp_path_factory):
    """One batch (--jobs 2): a solution, files that are not regular (symlinks to a file
    only its owner reads and to /dev/zero, a FIFO), bytes that are not UTF-8, a file named
    as a spreadsheet formula, a solution."""
    tmp = tmp_path_factory.mktemp("hostile")
    subs = tmp / "subs"
    subs.mkdir()
    secret = tmp / "root-only.txt"
    canary = LEAK.format(os.getpid())
    secret.write_text(canary + "\n" + "x" * 100)
    secret.chmod(0o600)
    sol = solution()
    nbformat.write(sol, subs / f"{FIXTURE}__00_before.ipynb")
    (subs / f"{FIXTURE}__leak.ipynb").symlink_to(secret)
    (subs / f"{FIXTURE}__zero.ipynb").symlink_to("/dev/zero")
    os.mkfifo(subs / f"{FIXTURE}__fifo.ipynb")
    (subs / f"{FIXTURE}__latin1.ipynb").write_bytes(nbformat.writes(sol).encode() + b"\xff\xfe")
    nbformat.write(sol, subs / FORMULA_NAME)  # told by its metadata
    nbformat.write(sol, subs / f"{FIXTURE}__zz_after.ipynb")
    out = tmp / "grades.csv"
    files = sorted(Path(p.name) for p in subs.iterdir())  # as `mqteach grade *.ipynb` names them
    here = os.getcwd()
    os.chdir(subs)
    try:
        rows = _grade_within(
            600, files, out, autograder(), 120.0, jobs=2, sandbox=find(), progress=False
        )
    finally:
        os.chdir(here)
    return {"rows": rows, "csv": out.read_text(encoding="utf-8"), "canary": canary, "out": out}


@pytest.mark.parametrize("label", ["00_before", "zz_after"])
def test_solutions_around_hostile_files_keep_full_marks(hostile_files, label):
    rows = _by_file(hostile_files["rows"])[f"{FIXTURE}__{label}.ipynb"]
    assert points(rows) == FULL, notes(rows)


@pytest.mark.parametrize(
    "label, why",
    [
        ("leak", "a symbolic link, not a regular file: not read"),
        ("zero", "a symbolic link, not a regular file: not read"),
        ("fifo", "a FIFO, not a regular file: not read"),
        ("latin1", "not UTF-8 text"),
    ],
)
def test_a_file_that_is_not_a_regular_notebook_is_one_error_row_unread(hostile_files, label, why):
    rows = _by_file(hostile_files["rows"])[f"{FIXTURE}__{label}.ipynb"]
    assert rows[0]["question"].startswith("ERROR: not a notebook"), rows
    assert why in rows[0]["question"]
    assert rows[-1]["question"] == "TOTAL (auto-graded)" and rows[-1]["points"] == 0


def test_no_byte_of_a_linked_file_reaches_grades_csv(hostile_files):
    assert hostile_files["canary"] not in hostile_files["csv"]


def test_grades_csv_shows_a_formula_as_text(hostile_files):
    import csv as _csv

    from mqteach.grading.grade import read_rows

    cells = list(_csv.reader(hostile_files["csv"].splitlines()))
    text = [c for row in cells for c in row[:3]]
    assert not [c for c in text if c[:1] in ("=", "+", "-", "@", "\t", "\r")]
    named = [r for r in cells if r[0].startswith("'=HYPERLINK")]
    assert named and all(r[0] == "'" + FORMULA_NAME for r in named)
    rows = _by_file(read_rows(hostile_files["out"]))[FORMULA_NAME]  # the name as given
    assert points(rows) == FULL, notes(rows)


def test_csv_cells_keep_numbers_and_quote_only_text(tmp_path):
    from mqteach.grading.grade import read_rows, write_rows

    texts = ["=1+2", "+1", "-1", "@SUM(A1)", "\tx", "\rx", "'=already", "plain", "'"]
    rows = [
        {"submission": t, "notebook": t, "question": t, "points": -1, "possible": 2.5}
        for t in texts
    ]
    out = tmp_path / "g.csv"
    write_rows(out, rows)
    raw = out.read_text(encoding="utf-8")
    assert ",-1,2.5" in raw  # numbers stay numbers, however they start
    back = read_rows(out)
    assert [r["submission"] for r in back] == texts == [r["question"] for r in back]
    assert [(r["points"], r["possible"]) for r in back] == [("-1", "2.5")] * len(texts)


def test_gradescope_refuses_a_linked_submission_unread(tmp_path, monkeypatch):
    from mqteach.grading import gradescope

    canary = LEAK.format(os.getpid())
    secret = tmp_path / "root-only.txt"
    secret.write_text(canary)
    secret.chmod(0o600)
    for target, name in ((secret, "leak"), (Path("/dev/zero"), "zero")):
        root = tmp_path / name
        (root / "submission").mkdir(parents=True)
        with zipfile.ZipFile(autograder() / f"{FIXTURE}.zip") as zf:
            zf.extractall(root / "source")
        (root / "submission" / f"{FIXTURE}.ipynb").symlink_to(target)
        monkeypatch.setenv("MQTEACH_TIMEOUT", "60")
        t0 = time.perf_counter()
        assert gradescope.main(root) == 0
        assert time.perf_counter() - t0 < 30
        text = (root / "results" / "results.json").read_text()
        result = json.loads(text)
        assert canary not in text
        assert result["score"] == 0
        assert "a symbolic link, not a regular file: not read" in result["output"]


DEEP_SUM = "x = " + "+".join(["1"] * 20_000)  # ast.parse: RecursionError (main: the batch's)


@pytest.fixture(scope="module")
def unstoppable(tmp_path_factory):
    """A batch with notebooks that stopped main's whole run: metadata of the wrong type,
    a cell too deep for ast.parse; a solution before and after them."""
    tmp = tmp_path_factory.mktemp("unstoppable")
    subs = tmp / "subs"
    subs.mkdir()
    sol = solution()
    nbformat.write(sol, subs / f"{FIXTURE}__00_before.ipynb")
    listed = copy.deepcopy(sol)
    listed.metadata.setdefault("otter", {})["assignment_name"] = ["90_fixture"]
    nbformat.write(listed, subs / f"{FIXTURE}__meta_list.ipynb")
    nbformat.write(with_cell(sol, DEEP_SUM), subs / f"{FIXTURE}__deep_sum.ipynb")
    nbformat.write(sol, subs / f"{FIXTURE}__zz_after.ipynb")
    out = tmp / "grades.csv"
    rows = _grade_within(
        600,
        sorted(subs.iterdir()),
        out,
        autograder(),
        120.0,
        jobs=2,
        sandbox=find(),
        progress=False,
    )
    return _by_file(rows)


@pytest.mark.parametrize("label", ["00_before", "meta_list", "deep_sum", "zz_after"])
def test_no_notebook_stops_the_batch(unstoppable, label):
    """Each is graded on its own merits: the list in the metadata is ignored (the file's
    name tells the assignment), the deep cell is a NOTE the scan could not check."""
    rows = unstoppable[f"{FIXTURE}__{label}.ipynb"]
    assert points(rows) == FULL, notes(rows)
    if label == "deep_sum":
        assert "cannot be checked (nested too deeply)" in notes(rows)


KILLER = "import os\n# KILL-THE-GRADER\n"
KILL_RUN = """import os, sys
from pathlib import Path
import mqteach.grading.grade as g
from mqteach.grading.sandbox import find
_scan = g.scan_notebook

def scan(nb):  # the grader's own process dies on this one notebook, past every guard
    if any("KILL-THE-GRADER" in c.source for c in nb.cells):
        os._exit(9)
    return _scan(nb)

g.scan_notebook = scan
files = [Path(p) for p in sys.argv[3:]]
g.grade(files, Path(sys.argv[1]), Path(sys.argv[2]), 120.0, jobs=1, sandbox=find(),
        resume=True, progress=False)
"""


def test_resume_finishes_a_batch_that_a_notebook_kills(tmp_path):
    """A notebook that kills the grader's own process: the next --resume grades it again
    first, alone; after a second death it is an ERROR row and the batch finishes."""
    import subprocess
    import sys

    sol = solution()
    files = [tmp_path / f"{FIXTURE}__{k}.ipynb" for k in ("a_before", "b_killer", "c_after")]
    nbformat.write(sol, files[0])
    nbformat.write(with_cell(sol, KILLER), files[1])
    nbformat.write(sol, files[2])
    out = tmp_path / "grades.csv"
    script = tmp_path / "run.py"
    script.write_text(KILL_RUN)
    argv = [sys.executable, str(script), str(out), str(autograder()), *map(str, files)]
    codes = [subprocess.run(argv, capture_output=True, timeout=600).returncode for _ in range(3)]
    assert codes == [9, 9, 0], codes
    by = _by_file(__import__("mqteach.grading.grade", fromlist=["read_rows"]).read_rows(out))
    assert points(by[files[0].name]) == FULL == points(by[files[2].name])
    assert by[files[1].name][0]["question"].startswith("ERROR: the grader stopped twice")
    assert not Path(str(out) + ".started").exists()


def _json_values():
    from hypothesis import strategies as st

    scalars = st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False) | st.text()
    return st.recursive(
        scalars,
        lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(), inner, max_size=3),
        max_leaves=6,
    )


def _broken_notebooks():
    """Bytes of notebooks broken in the ways a class's batch meets (and worse)."""
    from hypothesis import strategies as st

    base = student()

    def metadata(where_value):
        where, value = where_value
        nb = copy.deepcopy(base)
        if where == "metadata":
            nb["metadata"] = value
        elif where == "otter":
            nb.metadata["otter"] = value
        elif where == "assignment_name":
            nb.metadata.setdefault("otter", {})["assignment_name"] = value
        else:
            nb.cells[0]["metadata"] = value
        return json.dumps(nb).encode()

    def source(kind_n):
        kind, n = kind_n
        text = {
            "sum": "x = " + "+".join(["1"] * n),
            "parens": "x = " + "(" * n + "1" + ")" * n,
            "lists": "x = " + "[" * n + "]" * n,
            "huge": "# " + "y" * n,
        }[kind]
        return json.dumps(with_cell(base, text)).encode()

    def encoding(kind_n):
        kind, n = kind_n
        text = json.dumps(with_cell(base, f"s = 'é' * {n}"), ensure_ascii=False)
        return {
            "utf16": text.encode("utf-16"),
            "latin1": text.encode("latin-1"),
            "cut": text.encode()[: max(1, n)],
            "deep_json": b"[" * (n * 50) + b"]" * (n * 50),
            "bom_garbage": b"\xef\xbb\xbf\xff" + text.encode(),
        }[kind]

    return st.one_of(
        st.tuples(
            st.sampled_from(["metadata", "otter", "assignment_name", "cell"]), _json_values()
        ).map(metadata),
        st.tuples(
            st.sampled_from(["sum", "parens", "lists", "huge"]),
            st.sampled_from([200, 3_000, 30_000, 300_000]),
        ).map(source),
        st.tuples(
            st.sampled_from(["utf16", "latin1", "cut", "deep_json", "bom_garbage"]),
            st.integers(1, 2000),
        ).map(encoding),
    )


def test_no_broken_notebook_changes_another_submissions_grade():
    """Generated broken notebooks (metadata of every JSON type, huge or deep sources, bad
    encodings) in a batch between two solutions: each broken one gets its own rows (a
    TOTAL, an ERROR at worst), and the solutions keep full marks."""
    import tempfile

    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st

    @settings(max_examples=4, deadline=None, suppress_health_check=list(HealthCheck))
    @given(st.lists(_broken_notebooks(), min_size=2, max_size=6))
    def batch(broken):
        with tempfile.TemporaryDirectory(prefix="mqteach-broken-") as tmp:
            subs = Path(tmp)
            nbformat.write(solution(), subs / f"{FIXTURE}__00_before.ipynb")
            for i, data in enumerate(broken):
                (subs / f"{FIXTURE}__broken{i}.ipynb").write_bytes(data)
            nbformat.write(solution(), subs / f"{FIXTURE}__zz_after.ipynb")
            files = sorted(p for p in subs.iterdir())
            rows = _by_file(
                _grade_within(
                    600,
                    files,
                    subs / "g.csv",
                    autograder(),
                    60.0,
                    jobs=2,
                    sandbox=find(),
                    progress=False,
                )
            )
            assert set(rows) == {p.name for p in files}
            for name, own in rows.items():
                assert own[-1]["question"] == "TOTAL (auto-graded)", (name, own)
            assert points(rows[f"{FIXTURE}__00_before.ipynb"]) == FULL
            assert points(rows[f"{FIXTURE}__zz_after.ipynb"]) == FULL

    batch()


SCAN_NAMES = {"sof", "tile_indices", "semi_gradient_update"}
SCAN_ANSWERS = {"scalarise", "tiles", "update"}
EVASIONS = {
    "module alias": ["import mqteach as lib", "def scalarise(v, w):\n    return lib.sof(v, w)"],
    "submodule alias": [
        "import mqteach.model.sof as s",
        "def scalarise(v, w):\n    return s.sof(v, w)",
    ],
    "from-import": [
        "from mqteach.learn.features import tile_indices",
        "def tiles(x):\n    return tile_indices(x, 0, 1, 4, 2)",
    ],
    "a module from a package": [
        "from mqteach import learn",
        "def tiles(x):\n    return learn.features.tile_indices(x, 0, 1, 4, 2)",
    ],
    "a wrapper the answer calls": [
        "import mqteach.learn.approx",
        "def _step(*a):\n    return mqteach.learn.approx.semi_gradient_update(*a)",
        "def _outer(*a):\n    return _step(*a)",
        "def update(*a):\n    return _outer(*a)",
    ],
    "a top-level alias": [
        "import mqteach\nm = mqteach.model\nf = m.sof.sof",
        "def scalarise(v, w):\n    return f(v, w)",
    ],
    "a partial": [
        "import functools\nfrom mqteach.model import sof as mod\ng = functools.partial(mod.sof)",
        "def scalarise(v, w):\n    return g(v, w)",
    ],
    "importlib": [
        "import importlib\nmod = importlib.import_module('mqteach.model.sof')",
        "def scalarise(v, w):\n    return mod.sof(v, w)",
    ],
    "__import__": ["def scalarise(v, w):\n    return __import__('mqteach').sof(v, w)"],
    "getattr": ["import mqteach", "def scalarise(v, w):\n    return getattr(mqteach, 'sof')(v, w)"],
    "sys.modules": [
        "import sys",
        "def scalarise(v, w):\n    return sys.modules['mqteach.model.sof'].sof(v, w)",
    ],
    "star import": [
        "from mqteach.model.sof import *",
        "def scalarise(v, w):\n    return sof(v, w)",
    ],
    "an import after the answer": [
        "def scalarise(v, w):\n    return lib.sof(v, w)",
        "import mqteach as lib",
    ],
}


def _cells(*sources):
    return {"cells": [{"cell_type": "code", "source": s} for s in sources]}


@pytest.mark.parametrize("how", list(EVASIONS))
def test_the_library_is_a_note_however_the_answer_reaches_it(how):
    from mqteach.grading.origins import library_uses

    found = library_uses(_cells(*EVASIONS[how]), SCAN_NAMES, SCAN_ANSWERS)
    assert found, how
    assert all("mqteach's" in f.message for f in found), found
    assert any(n in f.message for f in found for n in SCAN_NAMES), found


def test_teaching_cells_may_use_the_library_and_the_answer_its_own_code():
    from mqteach.grading.origins import library_uses

    nb = _cells(
        "import mqteach as lib\nfrom mqteach.learn.features import tile_indices",
        "shown = lib.sof([[1.0, 2.0]], [1.0, 1.0])\nprint(tile_indices(0.5, 0.5, 1.0, 4, 2))",
        "def helper(v, w):\n    return v @ w",
        "def scalarise(v, w):\n    return helper(v, w / w.sum())",
        "def unrelated(v, w):\n    return lib.sof(v, w)",
    )
    assert library_uses(nb, SCAN_NAMES, SCAN_ANSWERS) == []


def _parse_in_threads(parse, functions=300, rounds=30, threads=4) -> list[str]:
    """SystemErrors of ``parse`` called from threads while garbage with finalisers is collected
    (what ``grade --jobs 2`` meets: a collection inside one thread's parse runs Python code and
    lets another thread parse)."""
    import gc
    import sys

    source = "\n".join(
        f"def f{i}(x):\n    return [y for y in range(x) if (y % 3 and {{'a': (1, 2, [3, 4])}})]"
        for i in range(functions)
    )
    errors: list[str] = []

    class Cycle:
        def __del__(self):
            [object() for _ in range(10)]

    def work():
        for _ in range(rounds):
            junk = [Cycle() for _ in range(50)]
            for j in junk:
                j.me = j  # cyclic: freed by the collector, inside a parse
            del junk
            try:
                parse(source)
            except SystemError as err:
                errors.append(str(err))

    threshold, interval = gc.get_threshold(), sys.getswitchinterval()
    gc.set_threshold(50, 5, 5)
    sys.setswitchinterval(1e-6)
    try:
        workers = [threading.Thread(target=work) for _ in range(threads)]
        for t in workers:
            t.start()
        for t in workers:
            t.join()
    finally:
        gc.set_threshold(*threshold)
        sys.setswitchinterval(interval)
    return errors


def test_the_grader_parses_python_one_thread_at_a_time():
    """On CPython 3.11 ast.parse from two threads can fail with "SystemError: AST constructor
    recursion depth mismatch" (gh-106905): a ``--jobs 2`` run graded a correct submission
    "the grader failed". Every parse of the grader goes through syntax.parse, under a lock;
    the same threads then parse without an error (with plain ast.parse, 3.11.7 failed every
    one of 9 such runs)."""
    from mqteach.grading import syntax

    ROOT = Path(__file__).resolve().parents[1]
    assert _parse_in_threads(syntax.parse) == []
    direct = [
        str(p.relative_to(ROOT))
        for p in (ROOT / "mqteach").rglob("*.py")
        if "ast.parse(" in p.read_text() and p.name != "syntax.py"
    ]
    assert direct == [], f"parse through mqteach.grading.syntax.parse: {direct}"
