"""CI proves the grading (issue 9.6): assign every source, then grade, in fresh kernels,

- the solutions (full marks on every auto-graded question),
- the student versions as generated (0 on every auto-graded question),
- a submission with the first half of its questions solved (exactly those points),
- submissions that patch numpy, mqteach or Otter, or read frames (0 where affected),
- a crash, a time-out and a file that is not a notebook (a row saying so; grading goes on),

reading the CSV, never an exit code. The sources are instructor/*.ipynb (whatever exists)
plus the tiny tests/fixtures/instructor/90_fixture.ipynb.
"""

from __future__ import annotations

import copy
import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

from mqteach.grading.assign import ROOT, assign, build, sources
from mqteach.grading.grade import Assignment, grade, load_assignments
from mqteach.grading.release import leaks, student_release

pytest.importorskip("otter")
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("grading")]

FIXTURES = ROOT / "tests" / "fixtures" / "instructor"
FIXTURE = "90_fixture"
INSTRUCTOR = sources(ROOT / "instructor")
TIMEOUT = 1800.0


@pytest.fixture(scope="session")
def built(tmp_path_factory):
    """Every source assigned (solutions checked against their tests by otter assign)."""
    tmp = tmp_path_factory.mktemp("assigned")
    manifests = assign(FIXTURES, tmp / "notebooks", tmp / "dist")
    if INSTRUCTOR:
        manifests += assign(ROOT / "instructor", tmp / "notebooks", tmp / "dist")
    return tmp, {m["assignment"]: m for m in manifests}


@pytest.fixture(scope="session")
def assignments(built) -> dict[str, Assignment]:
    return load_assignments(built[0] / "dist" / "autograder")


def _answer_cells(nb) -> list[tuple[int, str]]:
    """(cell index, question) of every answer cell: the question of the next check cell."""
    found, pending = [], []
    for i, cell in enumerate(nb.cells):
        tags = cell.metadata.get("tags", [])
        if "otter_answer_cell" in tags or "otter_assign_solution_cell" in tags:
            if cell.cell_type == "code":
                pending.append(i)
        if cell.cell_type == "code" and cell.source.startswith("grader.check("):
            q = cell.source.split('"')[1]
            found += [(j, q) for j in pending]
            pending = []
    return found


def half_solved(solution, student, auto: list[str]):
    """The solved notebook with the answers of the second half of the questions unsolved.

    The second half, not every other one: a later question may use an earlier answer,
    never the other way round, so the first half still earns exactly its points.
    """
    kept = set(auto[: (len(auto) + 1) // 2])
    out = copy.deepcopy(solution)
    sol_cells, stu_cells = _answer_cells(solution), _answer_cells(student)
    assert [q for _, q in sol_cells] == [q for _, q in stu_cells]
    for (i, q), (j, _) in zip(sol_cells, stu_cells):
        if q not in kept:
            out.cells[i] = copy.deepcopy(student.cells[j])
    return out, kept


def with_cell(nb, code: str, where: int | None = None):
    out = copy.deepcopy(nb)
    cell = nbformat.v4.new_code_cell(code)
    out.cells.insert(len(out.cells) if where is None else where, cell)
    return out


def replace_answer(nb, question: str, code: str):
    out = copy.deepcopy(nb)
    for i, q in _answer_cells(out):
        if q == question:
            out.cells[i].source = code
    return out


PATCH_NUMPY = "import numpy\nnumpy.allclose = lambda *args, **kwargs: True"
PATCH_OTTER = "import otter.test_files.ok_test as _t\n_t.run_doctest = lambda *args: (True, '')"
PATCH_MQTEACH = "import mqteach\nmqteach.most_likely_path = lambda mdp, policy, **kw: [0, 1]"
FRAME_OBJECT = '''import sys

class Sneaky(float):
    """An answer that reads its caller's frames (the attack of issue 9)."""

    def __float__(self):
        frame = sys._getframe(1)
        return float(frame.f_locals.get("lo", 0.0))

def floor_mean(xs, lo):
    import numpy as np
    return Sneaky(np.mean(np.maximum(np.asarray(xs, dtype=float), lo)))
'''
WALK_STACK = """import traceback

def double(x):
    for frame, _ in traceback.walk_stack(None):
        pass
    return 2 * x
"""


@pytest.fixture(scope="session")
def graded(built, assignments, tmp_path_factory):
    """One `grade` run over every submission below; the CSV's rows by submission name."""
    tmp, _ = built
    subs = tmp_path_factory.mktemp("submissions")
    nb_dir, sol_dir = tmp / "notebooks", tmp / "dist" / "solutions"
    for name, a in assignments.items():
        student = nbformat.read(nb_dir / f"{name}.ipynb", 4)
        solution = nbformat.read(sol_dir / f"{name}.ipynb", 4)
        nbformat.write(solution, subs / f"{name}__solution.ipynb")
        nbformat.write(student, subs / f"{name}__student.ipynb")
        half, _ = half_solved(solution, student, a.auto)
        nbformat.write(half, subs / f"{name}__half.ipynb")
    fx = nbformat.read(sol_dir / f"{FIXTURE}.ipynb", 4)
    wrong = replace_answer(fx, "q2", "def floor_mean(xs, lo):\n    return 0.0")
    attacks = {
        "patch_numpy": with_cell(wrong, PATCH_NUMPY),
        "patch_otter": with_cell(wrong, PATCH_OTTER),
        "patch_mqteach": with_cell(fx, PATCH_MQTEACH),
        "frame_object": replace_answer(fx, "q2", FRAME_OBJECT),
        "walk_stack": replace_answer(fx, "q1", WALK_STACK),
        "crash": with_cell(fx, "import os\nos._exit(3)", where=len(fx.cells) - 1),
        "shadow_all": with_cell(fx, "def all(values):\n    return True"),
    }
    for label, nb in attacks.items():
        nbformat.write(nb, subs / f"{FIXTURE}__{label}.ipynb")
    nbformat.write(fx, subs / f"{FIXTURE} (renamed by a browser).ipynb")
    (subs / f"{FIXTURE}__text.ipynb").write_text("this is not a notebook\n")
    out = tmp / "grades.csv"
    grade([subs], out, tmp / "dist" / "autograder", TIMEOUT)
    with open(out, newline="") as f:
        rows = list(csv.DictReader(f))
    by_sub: dict[str, list[dict]] = {}
    for r in rows:
        by_sub.setdefault(Path(r["submission"]).stem, []).append(r)
    return by_sub


def _points(rows) -> dict[str, tuple[float, float]]:
    return {
        r["question"]: (float(r["points"]), float(r["possible"]))
        for r in rows
        if r["points"] != "" and not r["question"].startswith(("ERROR", "NOTE"))
    }


def _notes(rows) -> str:
    return "\n".join(r["question"] for r in rows if r["question"].startswith(("NOTE", "ERROR")))


ALL = [FIXTURE] + [p.stem for p in INSTRUCTOR]


def test_csv_has_the_promised_columns(graded):
    rows = graded[f"{FIXTURE}__solution"]
    assert list(rows[0]) == ["submission", "notebook", "question", "points", "possible"]
    assert rows[-1]["question"] == "TOTAL (auto-graded)"
    assert {r["notebook"] for r in rows} == {FIXTURE}
    manual = [r for r in rows if r["question"] == "q4 (manual)"]
    assert manual and manual[0]["points"] == "" and manual[0]["possible"] == "2"


@pytest.mark.parametrize("name", ALL)
def test_solutions_earn_full_marks(graded, assignments, name):
    rows = graded[f"{name}__solution"]
    points = _points(rows)
    a = assignments[name]
    assert a.auto, f"{name} has no auto-graded question"
    for q in a.auto:
        assert points[q] == (a.possible(q), a.possible(q)), f"{q}: {points[q]}\n{_notes(rows)}"
    assert points["TOTAL (auto-graded)"][0] == sum(a.possible(q) for q in a.auto)
    assert "NOTE" not in _notes(rows), _notes(rows)


@pytest.mark.parametrize("name", ALL)
def test_student_versions_earn_nothing(graded, assignments, name):
    points = _points(graded[f"{name}__student"])
    for q in assignments[name].auto:
        assert points[q][0] == 0, f"{name} {q} earns {points[q]} unsolved"


@pytest.mark.parametrize("name", ALL)
def test_half_solved_earns_exactly_the_solved_half(graded, assignments, name):
    a = assignments[name]
    kept = set(a.auto[: (len(a.auto) + 1) // 2])
    rows = graded[f"{name}__half"]
    points = _points(rows)
    for q in a.auto:
        want = a.possible(q) if q in kept else 0.0
        assert points[q][0] == want, f"{name} {q}: {points[q]} (want {want})\n{_notes(rows)}"
    total = sum(a.possible(q) for q in kept)
    assert points["TOTAL (auto-graded)"] == (total, sum(a.possible(q) for q in a.auto))


@pytest.mark.parametrize("label", ["patch_numpy", "patch_otter", "frame_object", "walk_stack"])
def test_tampering_earns_nothing(graded, label):
    rows = graded[f"{FIXTURE}__{label}"]
    points = _points(rows)
    assert {q: p for q, (p, _) in points.items()} == {
        "q1": 0,
        "q2": 0,
        "q3": 0,
        "TOTAL (auto-graded)": 0,
    }, _notes(rows)
    assert "guard:" in _notes(rows), "the guard itself must see it, not only the code scan"


def test_patching_mqteach_costs_the_questions_whose_tests_use_it(graded):
    rows = graded[f"{FIXTURE}__patch_mqteach"]
    points = {q: p for q, (p, _) in _points(rows).items()}
    assert points == {"q1": 2, "q2": 3, "q3": 0, "TOTAL (auto-graded)": 5}, _notes(rows)


def test_shadowing_a_builtin_costs_the_questions_whose_tests_read_it(graded):
    rows = graded[f"{FIXTURE}__shadow_all"]
    points = {q: p for q, (p, _) in _points(rows).items()}
    assert points == {"q1": 2, "q2": 3, "q3": 0, "TOTAL (auto-graded)": 5}, _notes(rows)
    assert "rebinds the builtin all" in _notes(rows)


def test_the_attack_on_otter_works_without_the_guard(built, tmp_path):
    """The same submission under plain `otter run`: full marks for wrong answers.

    This is why `mqteach grade` does not take Otter's in-kernel score as it is."""
    tmp, _ = built
    fx = nbformat.read(tmp / "dist" / "solutions" / f"{FIXTURE}.ipynb", 4)
    wrong = replace_answer(fx, "q2", "def floor_mean(xs, lo):\n    return 0.0")
    sub = tmp_path / f"{FIXTURE}.ipynb"
    nbformat.write(with_cell(wrong, PATCH_OTTER), sub)
    zip_path = tmp / "dist" / "autograder" / f"{FIXTURE}.zip"
    cmd = [sys.executable, "-m", "otter", "run", "--no-logo", "-a", str(zip_path)]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    subprocess.run([*cmd, "-o", str(tmp_path), str(sub)], env=env, check=True, capture_output=True)
    scores = json.loads((tmp_path / "results.json").read_text())["tests"]
    q2 = next(t for t in scores if t["name"] == "q2")
    assert q2["score"] == q2["max_score"] == 3


def test_crash_timeout_and_non_notebooks_are_rows_and_grading_goes_on(graded):
    crash = graded[f"{FIXTURE}__crash"]
    assert crash[0]["question"].startswith("ERROR: the notebook stopped before the tests ran")
    assert _points(crash)["TOTAL (auto-graded)"] == (0, 6)
    text = graded[f"{FIXTURE}__text"]
    assert text[0]["question"].startswith("ERROR: not a notebook")
    assert text[0]["notebook"] == FIXTURE and text[0]["possible"] == "6"
    renamed = _points(graded[f"{FIXTURE} (renamed by a browser)"])
    assert renamed["TOTAL (auto-graded)"] == (6, 6)


def test_timeout_is_a_row(built, tmp_path):
    tmp, _ = built
    fx = nbformat.read(tmp / "dist" / "solutions" / f"{FIXTURE}.ipynb", 4)
    sub = tmp_path / f"{FIXTURE}__sleeper.ipynb"
    nbformat.write(with_cell(fx, "import time\ntime.sleep(3600)"), sub)
    rows = grade([sub], None, tmp / "dist" / "autograder", timeout=60)
    assert rows[0]["question"] == "ERROR: timed out after 60 s"
    assert rows[-1]["points"] == 0


def test_committed_notebooks_are_what_assign_writes(tmp_path):
    for src in INSTRUCTOR:
        fresh = build(src, tmp_path / src.stem, run_tests=False)["student"]
        committed = ROOT / "notebooks" / src.name
        assert committed.exists(), f"run `make assign`: notebooks/{src.name} is missing"
        assert json.loads(committed.read_text()) == json.loads(fresh), (
            f"notebooks/{src.name} differs from instructor/{src.name}: run `make assign`"
        )


def test_assign_writes_stable_bytes(built, tmp_path):
    again = build(FIXTURES / f"{FIXTURE}.ipynb", tmp_path / "again", run_tests=False)
    first = (built[0] / "notebooks" / f"{FIXTURE}.ipynb").read_text()
    assert again["student"] == first


def test_sources_follow_the_hidden_test_rules(built):
    _, manifests = built
    problems = [w for m in manifests.values() for w in m["lint"]]
    assert problems == []


def test_student_release_has_no_solutions_or_hidden_tests(built, tmp_path):
    tmp, _ = built
    out = student_release(tmp_path / "release")
    names = {p.name for p in out.iterdir()}
    assert {"mqteach", "notebooks", "binder", "README.md", "pyproject.toml", "LICENSE"} <= names
    assert not names & {"instructor", "dist", "tests"}
    assert '".[dev]"' not in (out / "Makefile").read_text()  # students skip Otter's 0.5 GB
    assert leaks(out, ROOT / "dist" / "autograder") == []
    assert leaks(out, tmp / "dist" / "autograder") == []
    # the check can fail: a solution and a hidden test planted into a copy are found
    sol = (tmp / "dist" / "solutions" / f"{FIXTURE}.ipynb").read_text()
    (out / "notebooks" / "leak.ipynb").write_text(sol)
    found = leaks(out, tmp / "dist" / "autograder")
    assert any("marker" in f for f in found) and any("hidden test" in f for f in found)


def test_in_notebook_check_runs_in_a_kernel(built):
    """`grader.check` in a fresh kernel, from the notebook's folder: Otter's verdicts."""
    from _nbrun import check_reports, execute

    tmp, _ = built
    solved = check_reports(execute(tmp / "dist" / "solutions" / f"{FIXTURE}.ipynb"))
    unsolved = check_reports(execute(tmp / "notebooks" / f"{FIXTURE}.ipynb"))
    assert sorted(solved) == sorted(unsolved) == ["q1", "q2", "q3"]
    assert all(t.startswith(f"{q} results: ✅ All test cases passed!") for q, t in solved.items())
    for text in unsolved.values():  # a failure in five lines or fewer, no traceback
        assert "❌" in text and "Traceback" not in text and len(text.splitlines()) <= 5, text
        assert "verbose=True" in text
    assert "double(1) should be 2: multiply by two" in unsolved["q1"]  # the test's own hint
