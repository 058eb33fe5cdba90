"""Issue 27 items 5-7: public checks that say what they judged, grader.export(), a private course.

- A check never says "passed" for what it did not judge: a blank answer is "not answered
  yet" (never a traceback), a `# SELF-STUDY` check judges a choice or number answer in the
  repository's notebooks and is removed from a course's release, where the question says
  "format OK: your instructor's tests grade this answer".
- `grader.export()` runs the checks, warns of unsaved work and unanswered questions and
  writes NN_name-submission.ipynb.
- A course secret reseeds every hidden test's cases (the same secret the same cases),
  reaches the judge through the zip's manifest only, and `make student`'s release holds
  no trace of it, of the course's folder or of a solution.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import nbformat
import numpy as np
import pytest
from _grading import FIXTURE, FIXTURES, assigned

from mqteach.grading import Notebook, export
from mqteach.grading.assign import ROOT, assign, sources
from mqteach.grading.assignment import Assignment, draw, load_assignment, load_tests
from mqteach.grading.blocks import hidden_cells
from mqteach.grading.course import (
    SECRET_ENV,
    answer_names,
    cases_key,
    course_version,
    generator,
    public_test_flags,
    read_secret,
    self_study_cases,
)
from mqteach.grading.release import leaks, student_release
from mqteach.grading.result import FORM_OK, UNANSWERED
from mqteach.grading.score import verdict
from mqteach.grading.spec import Test as HiddenTest
from mqteach.grading.spec import array, close

pytestmark = [pytest.mark.xdist_group("grading")]

NOTEBOOKS = {
    p.stem[:2]: p
    for p in sorted((ROOT / "notebooks").glob("0[1-8]_*.ipynb"))
    if not p.stem.endswith("-submission")  # what a run's grader.export() writes
}
INSTRUCTOR = {p.stem[:2]: p for p in sources(ROOT / "instructor") if p.stem[:2] in NOTEBOOKS}
# the eleven choice or number questions of issue 27 (07 q4 became q7 when 07 was rewritten),
# and those written since (07 q5, 08 q3)
CHOICES = [
    ("01", "q7"),
    ("02", "q7"),
    ("03", "q11"),
    ("04", "q1"),
    ("04", "q9"),
    ("05", "q9"),
    ("05", "q10"),
    ("06", "q4"),
    ("06", "q8"),
    ("07", "q3"),
    ("07", "q5"),
    ("07", "q7"),
    ("08", "q3"),  # and notebook 08's conceptual one
]


def _spec(name, *cases, **extra):
    cases = [c if isinstance(c, dict) else {"code": c} for c in cases]
    suite = {"cases": cases, "scored": True, "setup": "", "teardown": "", "type": "doctest"}
    return {"name": name, "points": 1, "suites": [suite], **extra}


def _grader(tmp_path, tests: dict, name="90_x.ipynb", cells=()) -> Notebook:
    nb = {
        "cells": list(cells),
        "metadata": {"otter": {"OK_FORMAT": True, "assignment_name": "x", "tests": tests}},
        "nbformat": 4,
        "nbformat_minor": 5,
    }
    path = tmp_path / name
    path.write_text(json.dumps(nb))
    return Notebook(path)


def _read_tests(source: Path) -> dict[str, list[HiddenTest]]:
    nb = nbformat.read(source, 4)
    return {
        q: [t for code in codes for t in load_tests(code, f"{source.stem} {q}")]
        for q, codes in hidden_cells(nb).items()
    }


def _solution_env(source: Path, question: str) -> dict:
    """The namespace a question's solution cell defines (run here, with numpy as np)."""
    nb = nbformat.read(source, 4)
    env = {"np": np}
    on, q = False, None
    for cell in nb.cells:
        text = cell.source.strip()
        if cell.cell_type == "raw" and text.startswith("# BEGIN QUESTION"):
            q = re.search(r"name:\s*(\S+)", text).group(1)
        elif cell.cell_type == "raw" and text.startswith("# BEGIN SOLUTION"):
            on = q == question
        elif cell.cell_type == "raw" and text.startswith("# END SOLUTION"):
            on = False
        elif on and cell.cell_type == "code":
            exec(cell.source, env)  # the instructor's own solution
    return env


# ----- what a check says ---------------------------------------------------------------


def test_a_blank_answer_is_not_answered_yet_never_a_traceback(tmp_path):
    tests = {
        "q1": _spec("q1", ">>> assert q1_answer in ('a', 'b'), 'a or b'\n", answers=["q1_answer"]),
        "q2": _spec(
            "q2",
            ">>> x = f(2)\n>>> assert np.ndim(x) == 0 and float(x) == 4.0, 'twice'\n",
            answers=["f"],
        ),
        "q3": _spec("q3", ">>> assert g(2) == 5, 'f(x) + 1'\n", answers=["g"]),
    }
    grader = _grader(tmp_path, tests)

    def f(x):
        """Twice x."""
        ...

    env = {"np": np, "f": f, "q1_answer": ...}
    exec("def g(x):\n    return f(x) + 1", env)  # as a notebook defines it: f is a global
    for q, why in (
        ("q1", "q1_answer is still ..."),
        ("q2", "f returns None: write its body in place of ..., or add the missing return"),
        ("q3", "it calls f of q2, which returns None"),
    ):
        result = grader.check(q, env)
        assert result.status == "unanswered" and not result.passed and result.score == 0
        assert repr(result) == f"{q} results: {UNANSWERED} ({why})"
        assert "Traceback" not in result.summary() and "Error" not in result.summary()
    assert env["f"] is f  # the answer functions are put back after the check
    env["q1_answer"] = None
    assert grader.check("q1", env).unanswered == "q1_answer is still None"
    del env["q1_answer"]
    assert "q1_answer is not defined" in grader.check("q1", env).unanswered
    env.update(q1_answer="b", f=lambda x: 2 * x)
    assert [grader.check(q, env).status for q in ("q1", "q2", "q3")] == ["passed"] * 3
    env["f"] = lambda x: 3 * x  # wrong, not blank
    assert grader.check("q2", env).status == "failed"


def test_a_self_study_check_judges_and_shows_only_its_hint_a_course_check_says_format_ok(
    tmp_path,
):
    form = ">>> assert q1_answer in ('a', 'b', 'c'), 'a, b or c'\n"
    judge = {"code": ">>> assert q1_answer == 'b', 'think of the target'\n", "self_study": True}
    tests = {"q1": _spec("q1", form, judge, answers=["q1_answer"])}
    grader = _grader(tmp_path, tests)
    wrong = grader.check("q1", {"q1_answer": "a"})
    text = repr(wrong)
    assert wrong.status == "failed" and "wrong answer: think of the target" in text
    assert (
        "'b'" not in text and "== " not in text and "verbose" not in text
    )  # the code is the answer
    assert "'b'" not in wrong.summary()
    assert grader.check("q1", {"q1_answer": "b"}).status == "passed"

    nb = json.loads(grader.path.read_text())
    course = course_version(nb)
    assert self_study_cases(nb) == ["q1"] and self_study_cases(course) == []
    spec = course["metadata"]["otter"]["tests"]["q1"]
    assert spec["form_only"] is True and len(spec["suites"][0]["cases"]) == 1
    (tmp_path / "course").mkdir()
    path = tmp_path / "course" / "90_x.ipynb"
    path.write_text(json.dumps(course))
    in_course = Notebook(path)
    for answer in ("a", "b"):  # right or wrong: never "passed"
        result = in_course.check("q1", {"q1_answer": answer})
        assert result.status == "format-ok" and repr(result) == f"q1 results: ✅ {FORM_OK}"
        assert "passed" not in repr(result)
    assert in_course.check("q1", {"q1_answer": "z"}).status == "failed"
    assert in_course.check("q1", {"q1_answer": ...}).status == "unanswered"


@pytest.mark.parametrize("nb, question", CHOICES, ids=[f"{n}-{q}" for n, q in CHOICES])
def test_every_choice_and_number_question_is_judged_in_self_study_and_form_only_in_a_course(
    tmp_path, nb, question
):
    (test,) = _read_tests(INSTRUCTOR[nb])[question]
    variable, answer = test.read, test.answer
    student = json.loads(NOTEBOOKS[nb].read_text())
    spec = student["metadata"]["otter"]["tests"][question]
    assert spec["answers"] == [variable]
    marks = [bool(c.get("self_study")) for c in spec["suites"][0]["cases"]]
    assert True in marks and False in marks, "a self-study check beside a form check"
    grader = Notebook(NOTEBOOKS[nb])
    if isinstance(answer, str):
        options = re.findall(r"'([^']+)'", _options(test))
        assert answer in options and len(options) >= 3
        wrong = next(o for o in options if o != answer)
    else:
        wrong = answer * 1.5 + 1
    right = grader.check(question, {variable: answer})
    assert right.status == "passed" and "All test cases passed!" in repr(right)
    bad = grader.check(question, {variable: wrong})
    assert bad.status == "failed" and "wrong answer" in repr(bad)
    assert repr(answer) not in repr(bad) and f"== {answer}" not in repr(bad)
    assert grader.check(question, {variable: ...}).status == "unanswered"
    path = tmp_path / NOTEBOOKS[nb].name
    path.write_text(json.dumps(course_version(student)))
    course = Notebook(path)
    for given in (answer, wrong):
        assert (
            repr(course.check(question, {variable: given})) == f"{question} results: ✅ {FORM_OK}"
        )


def _options(test) -> str:
    """The choice validator's message, which names the options it accepts."""
    try:
        test.output({}, "not an option")
    except Exception as err:
        return str(err)
    return ""


@pytest.mark.parametrize(
    "nb, question", [("01", "q5"), ("05", "q1"), ("06", "q2"), ("06", "q5"), ("03", "q9")]
)
def test_the_blank_student_answer_is_not_answered_yet(nb, question):
    """The student version's own answer cell, run: a function whose body is `...`."""
    student = nbformat.read(NOTEBOOKS[nb], 4)
    names = json.loads(NOTEBOOKS[nb].read_text())["metadata"]["otter"]["tests"][question]
    env = {"np": np}
    for cell in student.cells:
        if "otter_answer_cell" in cell.metadata.get("tags", []) and cell.cell_type == "code":
            if any(f"def {n}(" in cell.source for n in names["answers"]):
                exec(cell.source, env)
    result = Notebook(NOTEBOOKS[nb]).check(question, env)
    assert result.status == "unanswered", repr(result)
    assert "returns None" in repr(result) and "error" not in repr(result)


def test_01_q5_public_case_tells_strict_from_non_strict_stopping():
    env = _solution_env(INSTRUCTOR["01"], "q5")
    grader = Notebook(NOTEBOOKS["01"])
    assert grader.check("q5", env).status == "passed"
    source = nbformat.read(INSTRUCTOR["01"], 4)
    code = next(c.source for c in source.cells if "def solve_by_value_iteration" in c.source)
    assert "if change < tol:" in code
    exec(code.replace("if change < tol:", "if change <= tol:"), env)
    result = grader.check("q5", env)
    assert result.status == "failed" and "expected 4, got 3" in repr(result)


def test_03_q9_public_case_tells_sarsa_from_q_learning():
    env = _solution_env(INSTRUCTOR["03"], "q9")
    grader = Notebook(NOTEBOOKS["03"])
    assert grader.check("q9", env).status == "passed"

    def q_learning_episode(Q, step, start, weights, alpha, gamma, epsilon, rng, max_steps=1000):
        Q, w, s = np.array(Q, dtype=float), np.asarray(weights, dtype=float), start
        for t in range(1, max_steps + 1):
            greedy = int(np.argmax(Q[s] @ w))
            a = int(rng.integers(Q.shape[1])) if rng.random() < epsilon else greedy
            reward, s_next, terminal = step(s, a)
            target = np.asarray(reward, dtype=float)
            if not terminal:
                target = target + gamma * Q[s_next, int(np.argmax(Q[s_next] @ w))]
            Q[s, a] += alpha * (target - Q[s, a])
            if terminal:
                return Q, t
            s = s_next
        return Q, max_steps

    env["sarsa_episode"] = q_learning_episode
    result = grader.check("q9", env)
    assert result.status == "failed" and "Sarsa's target is Q(s', a')" in repr(result)


def test_03_q2_hidden_test_wants_the_value_error_on_negative_fitness():
    tests = _read_tests(INSTRUCTOR["03"])["q2"]
    (raising,) = [t for t in tests if t.raises]
    assert raising.raises == ("ValueError",) and raising.call == "roulette_shares"
    a = Assignment("03", Path("x.zip"), [{"name": "q2", "points": 2}], {"q2": [raising]})
    cases = draw(a)
    assert len(cases) == 62 and all(c.want is None for c in cases)
    solution = _solution_env(INSTRUCTOR["03"], "q2")["roulette_shares"]
    for c in cases:  # every case has a negative fitness: the solution raises on each
        assert (c.args["q"] @ c.args["w"]).min() < 0
        with pytest.raises(ValueError):
            solution(**c.args)
    case = cases[0]
    assert verdict(raising, case, {"error": "ValueError: fitness must be >= 0"}) is None
    assert verdict(raising, case, {"value": np.array([0.5, 0.5])}) == (
        "ValueError expected, returned a value"
    )
    assert verdict(raising, case, {"error": "TypeError: bad"}) == (
        "ValueError expected, raised TypeError: bad"
    )


def test_raises_is_checked_when_a_test_is_written():
    with pytest.raises(ValueError, match="no expected= or check="):
        HiddenTest(
            call="f", cases=lambda g: [], raises=("ValueError",), expected=abs, output=array()
        )
    with pytest.raises(TypeError, match="tuple of class names"):
        HiddenTest(call="f", cases=lambda g: [], raises="ValueError", output=array())
    with pytest.raises(ValueError, match="raises= needs call="):
        HiddenTest(read="x", raises=("ValueError",), output=array(), compare=close())


def test_public_test_flags_and_answer_names_come_from_the_source():
    source = nbformat.read(INSTRUCTOR["01"], 4)
    assert public_test_flags(source)["q7"] == [False, True]
    assert public_test_flags(source)["q1"] == [False]
    assert answer_names(source)["q1"] == ["drift_outcomes"]
    assert answer_names(source)["q7"] == ["q7_answer"]
    assert "q8" not in answer_names(source)  # a written question defines nothing


# ----- grader.export() -------------------------------------------------------------------


def _fixture_student(tmp_path) -> Path:
    path = tmp_path / f"{FIXTURE}.ipynb"
    shutil.copy(assigned() / "notebooks" / f"{FIXTURE}.ipynb", path)
    return path


@pytest.mark.slow
def test_export_writes_the_submission_with_a_summary_and_warns(tmp_path, monkeypatch):
    monkeypatch.delenv(export.EXPORT_DIR, raising=False)
    path = _fixture_student(tmp_path)
    grader = Notebook(path)
    env = {"np": np, "double": lambda x: 2 * x, "floor_mean": lambda xs, lo: 0.0}
    env["roll"] = lambda rng, n: None
    env["ANSWER_Q4"] = ...
    monkeypatch.setattr(export, "_last_run", [path.stat().st_mtime - 10])  # saved since
    report = grader.export(env)
    out = tmp_path / f"{FIXTURE}-submission.ipynb"
    assert report.written == out and out.exists()
    written = json.loads(out.read_text())
    original = json.loads(path.read_text())
    assert written["cells"] == original["cells"]  # the saved notebook, as saved
    summary = written["metadata"]["mqteach_export"]
    assert summary["checks"] == {
        "q1": "passed",
        "q2": "failed",
        "q3": "unanswered",
        "q4": "unanswered",
    }
    assert summary["warnings"] == ["not answered yet: q3, q4, q5"]  # q5: the written answer
    text = repr(report)
    assert f"Wrote {FIXTURE}-submission.ipynb: hand in this file." in text
    assert "public checks passed: q1" in text and "public checks failed: q2" in text
    assert "not saved" not in text

    monkeypatch.setattr(export, "_last_run", [time.time() + 5])  # ran after the last save
    late = grader.export(env, out_dir=tmp_path / "elsewhere")
    assert late.written == tmp_path / "elsewhere" / f"{FIXTURE}-submission.ipynb"
    (unsaved, _) = late.warnings
    assert "is older than the last cell you ran" in unsaved and "Save the notebook" in unsaved


def test_export_writes_nothing_while_graded(tmp_path, monkeypatch):
    path = tmp_path / "90_x.ipynb"
    path.write_text(json.dumps({"cells": [], "metadata": {}, "nbformat": 4, "nbformat_minor": 5}))
    monkeypatch.setenv("MQTEACH_GRADING", "1")
    report = Notebook(path).export({})
    assert report.note == "nothing written: this notebook is being graded"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["90_x.ipynb"]


def test_every_notebook_ends_with_the_export_cell():
    for path in NOTEBOOKS.values():
        nb = nbformat.read(path, 4)
        code = [c for c in nb.cells if c.cell_type == "code"]
        assert code[-1].source == "grader.export()", path.name
        assert "Hand in" in nb.cells[-2].source and f"{path.stem}-submission.ipynb" in (
            nb.cells[-2].source
        )


@pytest.mark.slow
def test_export_in_a_kernel_warns_of_the_unsaved_notebook(tmp_path, monkeypatch):
    """In a real kernel (as in JupyterLab, no Otter): nbclient never saves the file, so the
    kernel's last run is newer than the file and export says so."""
    from _nbrun import execute

    out_dir = tmp_path / "out"
    monkeypatch.setenv(export.EXPORT_DIR, str(out_dir))
    path = _fixture_student(tmp_path)
    nb = nbformat.read(path, 4)
    nb.cells.append(nbformat.v4.new_code_cell("grader.export()"))
    nbformat.write(nb, path)
    time.sleep(1.1)  # the file's mtime is before every cell the kernel runs
    ran = execute(path, timeout=300)
    text = "".join(o.get("data", {}).get("text/plain", "") for o in ran.cells[-1].outputs)
    assert f"Wrote {FIXTURE}-submission.ipynb" in text
    assert "is older than the last cell you ran" in text
    assert "not answered yet: q1, q2, q3, q4, q5" in text
    assert (out_dir / f"{FIXTURE}-submission.ipynb").exists()
    assert not (tmp_path / f"{FIXTURE}-submission.ipynb").exists()


# ----- a private course --------------------------------------------------------------------


def test_the_secret_is_read_from_a_file_or_the_environment(tmp_path, monkeypatch):
    monkeypatch.delenv(SECRET_ENV, raising=False)
    assert read_secret() is None
    monkeypatch.setenv(SECRET_ENV, "x" * 20)
    assert read_secret() == b"x" * 20
    f = tmp_path / "secret"
    f.write_text("y" * 32 + "\n")
    assert read_secret(f) == b"y" * 32  # the file wins over the environment
    f.write_text("short\n")
    with pytest.raises(ValueError, match=r"--secret-file .*at least 16 characters, got 5"):
        read_secret(f)
    with pytest.raises(ValueError, match="cannot be read"):
        read_secret(tmp_path / "missing")
    monkeypatch.setenv(SECRET_ENV, "tiny")
    with pytest.raises(ValueError, match=f"{SECRET_ENV}: the course secret must be at least"):
        read_secret()


def test_the_key_and_the_generator():
    key = cases_key(b"s" * 16, "01_the_mdp")
    assert re.fullmatch(r"[0-9a-f]{64}", key)
    assert key == cases_key(b"s" * 16, "01_the_mdp") != cases_key(b"s" * 16, "02_vector_td")
    assert key != cases_key(b"t" * 16, "01_the_mdp")
    # without a key: today's generator, so existing grades stay
    assert generator(None, "q1", 0, 7).random(3).tolist() == (
        np.random.default_rng(7).random(3).tolist()
    )
    draws = {
        (k, q, t, s): generator(k, q, t, s).random()
        for k in (key, cases_key(b"t" * 16, "01_the_mdp"))
        for q in ("q1", "q2")
        for t in (0, 1)
        for s in (0, 7)
    }
    assert len(set(draws.values())) == len(draws)  # every part of the seed matters
    assert generator(key, "q1", 0, 7).random() == draws[(key, "q1", 0, 7)]


@pytest.fixture(scope="module")
def course(tmp_path_factory):
    """A course outside the repository: the fixture with a self-study check on q4, assigned
    with a secret; and the same folder assigned without one (the public seeds)."""
    tmp = tmp_path_factory.mktemp("course")
    folder = tmp / "private-course-folder"
    folder.mkdir()
    nb = nbformat.read(FIXTURES / f"{FIXTURE}.ipynb", 4)
    at = next(i for i, c in enumerate(nb.cells) if "ANSWER_Q4 in" in c.source) + 1
    check = '# SELF-STUDY\nassert ANSWER_Q4 == "b", "which letter is the second?"'
    nb.cells.insert(at, nbformat.v4.new_code_cell(check))
    nbformat.write(nb, folder / f"{FIXTURE}.ipynb")
    secret = "course-secret-" + "7f3a9c21d4e8b605"
    (tmp / "secret.txt").write_text(secret + "\n")
    root = tmp / "root"
    code = subprocess.run(
        [sys.executable, "-m", "mqteach.grading", "assign", "--source", str(folder)]
        + ["--secret-file", str(tmp / "secret.txt")]
        + ["--notebooks", str(root / "notebooks"), "--dist", str(root / "dist")],
        capture_output=True,
        text=True,
        env={k: v for k, v in os.environ.items() if k != SECRET_ENV},
        timeout=1800,
    )
    assert code.returncode == 0, code.stdout + code.stderr  # and the solution got full marks
    public = tmp / "public"
    assign(folder, public / "notebooks", public / "dist")
    return {"folder": folder, "secret": secret, "root": root, "public": public}


@pytest.mark.slow
def test_the_secret_draws_other_cases_the_same_every_time(course, tmp_path):
    zp = course["root"] / "dist" / "autograder" / f"{FIXTURE}.zip"
    with zipfile.ZipFile(zp) as zf:
        manifest = json.loads(zf.read("manifest.json"))
        blob = b"".join(zf.read(n) for n in zf.namelist())
    key = cases_key(course["secret"].encode(), FIXTURE)
    assert manifest["cases_key"] == key and course["secret"].encode() not in blob
    secret_cases = load_assignment(zp).cases()
    public_cases = load_assignment(course["public"] / "dist" / "autograder" / f"{FIXTURE}.zip")
    public_cases = public_cases.cases()
    fixture_cases = load_assignment(assigned() / "dist" / "autograder" / f"{FIXTURE}.zip")
    # without a secret: today's cases, exactly
    assert [(c.id, repr(c.args), repr(c.want)) for c in public_cases] == [
        (c.id, repr(c.args), repr(c.want)) for c in fixture_cases.cases()
    ]
    assert [c.id for c in secret_cases] == [c.id for c in public_cases]
    differ = [c.id for c, p in zip(secret_cases, public_cases) if repr(c.args) != repr(p.args)]
    boundaries = {"q1": 7, "q2": 2, "q3": 2, "q4": 1}  # the cases the tests write out
    drawn = [c.id for c in public_cases if int(c.id.split(".")[2]) >= boundaries[c.question]]
    assert differ == drawn and len(drawn) == 110  # every drawn case, no written-out one
    again = load_assignment(zp).cases()  # a fresh load: the same secret, the same cases
    assert [repr(c.args) for c in again] == [repr(c.args) for c in secret_cases]
    assert [repr(c.want) for c in again] == [repr(c.want) for c in secret_cases]


@pytest.mark.slow
def test_a_course_release_holds_no_trace_of_the_secret_the_folder_or_a_solution(course, tmp_path):
    secret_student = json.loads((course["root"] / "notebooks" / f"{FIXTURE}.ipynb").read_text())
    assert self_study_cases(secret_student) == []  # with a secret: the course version
    q4 = secret_student["metadata"]["otter"]["tests"]["q4"]
    assert q4["form_only"] is True
    # make student on the public assignment (whose notebooks keep the self-study check)
    root = course["public"]
    assert self_study_cases(json.loads((root / "notebooks" / f"{FIXTURE}.ipynb").read_text()))
    shutil.copy(
        course["root"] / "dist" / "autograder" / f"{FIXTURE}.zip",
        root / "dist" / "autograder" / f"{FIXTURE}.zip",
    )
    out = student_release(tmp_path / "release", root=root)
    assert leaks(out, root / "dist" / "autograder") == []
    released = json.loads((out / "notebooks" / f"{FIXTURE}.ipynb").read_text())
    assert (
        self_study_cases(released) == []
        and released["metadata"]["otter"]["tests"]["q4"]["form_only"]
    )
    key = cases_key(course["secret"].encode(), FIXTURE)
    solution = (root / "dist" / "solutions" / f"{FIXTURE}.ipynb").read_text()
    answers = ['ANSWER_Q4 = \\"b\\"', "return 2 * x", "rng.integers(1, 7, size=n)"]
    answers += ["np.maximum(np.asarray(xs, dtype=float), lo)"]
    assert all(a in solution for a in answers)  # the needles are really the solution's
    self_study = "ANSWER_Q4 == 'b'"  # how Otter stores the self-study check
    assert self_study in (root / "notebooks" / f"{FIXTURE}.ipynb").read_text()
    needles = [course["secret"], key, str(course["folder"]), course["folder"].name, self_study]
    needles += [a.replace("\\", "") for a in answers] + answers
    for path in out.rglob("*"):
        if path.is_file():
            text = path.read_bytes().decode("utf-8", "replace")
            for needle in needles:
                assert needle not in text, f"{path.relative_to(out)} holds {needle!r}"
    # and the release's leak check refuses a notebook that still has the self-study check
    again = (root / "notebooks" / f"{FIXTURE}.ipynb").read_text()
    (out / "notebooks" / "again.ipynb").write_text(again)
    assert any("self-study check" in f for f in leaks(out, root / "dist" / "autograder"))


def test_assign_refuses_a_bad_secret(tmp_path):
    (tmp_path / "secret").write_text("short")
    code = subprocess.run(
        [sys.executable, "-m", "mqteach.grading", "assign"]
        + ["--secret-file", str(tmp_path / "secret")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert code.returncode == 2
    assert "the course secret must be at least 16 characters, got 5" in code.stderr


def test_a_manifest_key_that_is_not_one_is_a_problem(tmp_path):
    zp = assigned() / "dist" / "autograder" / f"{FIXTURE}.zip"
    with zipfile.ZipFile(zp) as zf:
        files = {n: zf.read(n) for n in zf.namelist()}
    manifest = json.loads(files["manifest.json"])
    manifest["cases_key"] = "not-a-key"
    files["manifest.json"] = json.dumps(manifest).encode()
    bad = tmp_path / f"{FIXTURE}.zip"
    with zipfile.ZipFile(bad, "w") as zf:
        for n, data in files.items():
            zf.writestr(n, data)
    problems = load_assignment(bad, manifest_path=tmp_path / "none.json").problems
    assert problems == ["cases_key must be 64 lowercase hex digits, got 'not-a-key'"]


@pytest.mark.slow
def test_the_repositorys_release_has_form_only_checks_for_the_eleven_questions(tmp_path):
    out = student_release(tmp_path / "release")
    for nb, question in CHOICES:
        committed = json.loads(NOTEBOOKS[nb].read_text())["metadata"]["otter"]["tests"]
        (revealing,) = [
            c["code"] for c in committed[question]["suites"][0]["cases"] if c.get("self_study")
        ]
        released = json.loads((out / "notebooks" / NOTEBOOKS[nb].name).read_text())
        spec = released["metadata"]["otter"]["tests"][question]
        assert spec["form_only"] is True and self_study_cases(released) == []
        text = (out / "notebooks" / NOTEBOOKS[nb].name).read_text()
        for line in revealing.splitlines():  # e.g. >>> assert q7_answer == 'b', '...'
            assert json.dumps(line)[1:-1] not in text, f"{nb} {question}: {line}"
