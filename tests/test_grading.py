"""CI proves the grading (issues 9 and 17): `make assign` builds the judge's zip and checks
its solution, `mqteach grade` grades in the sandbox and writes the CSV as it goes, the
wire format carries plain data only, and the Gradescope entry point grades the same.

Reading the CSV and results.json, never an exit code. The assignment is the fixture
tests/fixtures/instructor/90_fixture.ipynb (tests/fixtures/make_fixture.py): a function
on numbers, one on arrays, one on a Build("rng") judged by a replay (check=), a
conceptual read= question and a manual one.
"""

from __future__ import annotations

import copy
import json
import math
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import nbformat
import numpy as np
import pytest
from _grading import (
    CONNECT,
    FIXTURE,
    FIXTURES,
    FULL,
    Listener,
    assigned,
    autograder,
    exposing,
    notes,
    points,
    read_csv,
    replace_answer,
    runtime_paths,
    solution,
    student,
    with_cell,
)

from mqteach.grading import plain
from mqteach.grading.assign import ASSIGNMENT_CONFIG, ROOT, build, sources
from mqteach.grading.assignment import load_assignment
from mqteach.grading.grade import grade, load_assignments
from mqteach.grading.release import leaks, student_release
from mqteach.grading.reply import parse_reply
from mqteach.grading.sandbox import find
from mqteach.grading.spec import Build

INSTRUCTOR = sources(ROOT / "instructor")
pytestmark = [pytest.mark.xdist_group("grading")]


# ----- the wire format ------------------------------------------------------------------


def test_plain_round_trips_every_kind_of_value():
    value = {
        "n": 3,
        "x": -2.5,
        "big": 2**70,
        "nan": math.nan,
        "inf": -math.inf,
        "s": "é",
        "none": None,
        "flag": True,
        "items": [1, (2, 3.0)],
        "a": np.arange(12, dtype=np.int32).reshape(3, 4),
        "f": np.array([[0.5, np.nan], [np.inf, -0.0]]),
        "b": np.array([True, False]),
        "empty": np.zeros((0, 3)),
        "scalar": np.float32(1.5),
        "rng": Build("rng", {"seed": 7}),
    }
    text = plain.dumps(value)
    assert "NaN" not in text and "Infinity" not in text and "\n" not in text
    back = plain.loads(text)
    assert back["n"] == 3 and back["big"] == 2**70 and back["s"] == "é" and back["none"] is None
    assert math.isnan(back["nan"]) and back["inf"] == -math.inf
    assert back["items"] == [1, [2, 3.0]]
    assert back["a"].dtype == np.int32 and (back["a"] == value["a"]).all()
    assert back["f"].dtype == np.float64 and np.array_equal(back["f"], value["f"], equal_nan=True)
    assert back["b"].dtype == bool and back["b"].tolist() == [True, False]
    assert back["empty"].shape == (0, 3) and back["scalar"] == 1.5
    assert back["rng"] == Build("rng", {"seed": 7})


@pytest.mark.parametrize(
    "value, message",
    [
        (object(), "values of type object cannot be sent"),
        (np.array(["a"]), "arrays of <U1 cannot be sent"),
        (np.array([1 + 2j]), "complex128"),
        (np.array([None], dtype=object), "object"),
        ({1: 2}, "dict keys must be strings"),
        ({"__mq__": 1}, "reserved"),
        (lambda: 1, "values of type function cannot be sent"),
        ({1, 2}, "values of type set cannot be sent"),
    ],
)
def test_plain_refuses_what_is_not_plain(value, message):
    with pytest.raises(plain.PlainError, match=message):
        plain.dumps(value)


@pytest.mark.parametrize(
    "text, message",
    [
        ('{"x": NaN}', "not plain JSON"),
        ('{"__mq__": "pickle", "data": "gASV"}', "unknown tag"),
        ('{"__mq__": "ndarray", "dtype": "object", "shape": [1], "data": ""}', "bad array"),
        (
            '{"__mq__": "ndarray", "dtype": "float64", "shape": [2], "data": "AAAA"}',
            "bytes for shape",
        ),
        ('{"__mq__": "ndarray", "dtype": "float64", "shape": [-1], "data": ""}', "bad array shape"),
        ('{"__mq__": "float", "value": "1e400"}', "bad tagged float"),
        ("[" * 100 + "]" * 100, "nested deeper"),
        ("{not json", "not JSON"),
    ],
)
def test_plain_decoding_refuses_bad_documents(text, message):
    with pytest.raises(plain.PlainError, match=message):
        plain.loads(text)


def test_plain_decoding_is_bounded():
    with pytest.raises(plain.PlainError, match="characters"):
        plain.loads("[" + "0," * 100 + "0]", max_text=50)
    with pytest.raises(plain.PlainError, match="items"):
        plain.loads(json.dumps(list(range(1000))), max_items=999)
    huge = plain.dumps(np.zeros(1000))
    with pytest.raises(plain.PlainError, match="arrays are larger"):
        plain.loads(huge, max_array_bytes=7999)
    assert plain.loads(huge, max_array_bytes=8000).shape == (1000,)


def test_reply_lines_that_disagree_are_an_error():
    good = b'{"t":"ready"}\n{"t":"result","id":"q1.0.0","value":1}\n{"t":"done"}\n'
    results, cells, ready, done, problem = parse_reply(good)
    assert ready and done and problem is None and results["q1.0.0"]["value"] == 1
    twice = b'{"t":"result","id":"a","value":1}\n{"t":"result","id":"a","value":2}\n'
    assert "repeats the case a" in parse_reply(twice)[4]
    assert "not plain data" in parse_reply(b'{"t":"result","id":"a","value":NaN}\n')[4]
    assert "not one of the runner's" in parse_reply(b'{"t":"verdict","points":500}\n')[4]


# ----- make assign ----------------------------------------------------------------------


@pytest.mark.slow
def test_the_zip_holds_the_hidden_tests_and_the_manifest_never_a_solution():
    zp = autograder() / f"{FIXTURE}.zip"
    with zipfile.ZipFile(zp) as zf:
        names = sorted(zf.namelist())
        manifest = json.loads(zf.read("manifest.json"))
        assert 'call="roll"' in zf.read("hidden/q3_1.py").decode()
        assert zf.getinfo("run_autograder").external_attr >> 16 & 0o111
    assert names == [
        "hidden/q1_1.py",
        "hidden/q2_1.py",
        "hidden/q3_1.py",
        "hidden/q4_1.py",
        "manifest.json",
        "requirements.txt",
        "run_autograder",
        "setup.sh",
    ]
    qs = {q["name"]: (q["points"], q["auto"], q["all_or_nothing"]) for q in manifest["questions"]}
    assert qs == {
        "q1": (2, True, False),
        "q2": (3, True, False),
        "q3": (2, True, True),
        "q4": (1, True, False),
        "q5": (2, False, False),
    }
    a = load_assignment(zp)
    assert a.auto == ["q1", "q2", "q3", "q4"] and a.problems == []
    # the cases are drawn with each test's seed: the same every time
    ids = [c.id for c in a.cases()]
    assert len(ids) == 57 + 42 + 22 + 1 and ids[0] == "q1.0.0" and ids[-1] == "q4.0.0"
    assert [c.want for c in a.cases()[:3]] == [0.0, -0.0, 2.0]
    student_text = (assigned() / "notebooks" / f"{FIXTURE}.ipynb").read_text()
    assert "TEST =" not in student_text and "# HIDDEN" not in student_text


@pytest.mark.slow
def test_assign_reports_old_format_hidden_tests_and_leaves_them_ungraded(tmp_path):
    nb = nbformat.read(FIXTURES / f"{FIXTURE}.ipynb", 4)
    nb.cells[0].source = ASSIGNMENT_CONFIG.format(name="91_old")
    for cell in nb.cells:
        if cell.cell_type == "code" and 'call="double"' in cell.source:
            cell.source = "# HIDDEN\nimport numpy as np\nassert np.allclose(double(2.0), 4.0)"
    src = tmp_path / "src" / "91_old.ipynb"
    src.parent.mkdir()
    nbformat.write(nb, src)
    out = build(src, tmp_path / "out")
    (warning,) = out["manifest"]["lint"]
    assert warning.startswith("91_old q1: hidden test cell 1 is in the old format")
    q1 = out["manifest"]["questions"][0]
    assert q1["name"] == "q1" and not q1["auto"] and q1["old_format"]


@pytest.mark.slow
def test_assign_refuses_a_solution_the_judge_does_not_give_full_marks(tmp_path):
    nb = nbformat.read(FIXTURES / f"{FIXTURE}.ipynb", 4)
    nb.cells[0].source = ASSIGNMENT_CONFIG.format(name="92_bad")
    for cell in nb.cells:
        if cell.cell_type == "code" and "return 2 * x" in cell.source:
            cell.source = cell.source.replace("return 2 * x", "return 2 * x + 1e-3")
    src = tmp_path / "src" / "92_bad.ipynb"
    src.parent.mkdir()
    nbformat.write(nb, src)
    from mqteach.grading.assign import AssignError

    with pytest.raises(
        AssignError, match=r"the solution earns 0/2 on q1: case 0 of test 1: values"
    ):
        build(src, tmp_path / "out")


@pytest.mark.slow
def test_committed_notebooks_are_what_assign_writes(tmp_path):
    for src in INSTRUCTOR:
        fresh = build(src, tmp_path / src.stem, run_tests=False)["student"]
        committed = ROOT / "notebooks" / src.name
        assert committed.exists(), f"run `make assign`: notebooks/{src.name} is missing"
        assert json.loads(committed.read_text()) == json.loads(fresh), (
            f"notebooks/{src.name} differs from instructor/{src.name}: run `make assign`"
        )


@pytest.mark.slow
def test_assign_writes_stable_bytes(tmp_path):
    again = build(FIXTURES / f"{FIXTURE}.ipynb", tmp_path / "again", run_tests=False)
    assert again["student"] == (assigned() / "notebooks" / f"{FIXTURE}.ipynb").read_text()


@pytest.mark.slow
def test_student_release_has_no_solutions_or_hidden_tests(tmp_path):
    out = student_release(tmp_path / "release")
    names = {p.name for p in out.iterdir()}
    assert {"mqteach", "notebooks", "binder", "README.md", "pyproject.toml", "LICENSE"} <= names
    assert not names & {"instructor", "dist", "tests"}
    assert leaks(out, autograder()) == []
    sol = (assigned() / "dist" / "solutions" / f"{FIXTURE}.ipynb").read_text()
    (out / "notebooks" / "leak.ipynb").write_text(sol)
    hidden = (FIXTURES / f"{FIXTURE}.ipynb").read_text()
    (out / "notebooks" / "leak_hidden.ipynb").write_text(hidden)
    found = leaks(out, autograder())
    assert any("marker" in f for f in found) and any("hidden test" in f for f in found)


# ----- mqteach grade --------------------------------------------------------------------


def half_solved():
    """q1, q2 solved; q3, q4 left as in the student version."""
    out = copy.deepcopy(solution())
    for q, code in (("q3", "def roll(rng, n):\n    ..."), ("q4", "ANSWER_Q4 = ...")):
        out = replace_answer(out, q, code)
    return out


@pytest.fixture(scope="module")
def submissions(tmp_path_factory):
    subs = tmp_path_factory.mktemp("subs")
    nbformat.write(solution(), subs / f"{FIXTURE}__solution.ipynb")
    nbformat.write(student(), subs / f"{FIXTURE}__student.ipynb")
    nbformat.write(half_solved(), subs / f"{FIXTURE}__half.ipynb")
    q3_wrong = replace_answer(
        solution(), "q3", "def roll(rng, n):\n    return rng.integers(1, 6, n)"
    )
    nbformat.write(q3_wrong, subs / f"{FIXTURE}__q3wrong.ipynb")
    crash = with_cell(solution(), "import os\nos._exit(3)", where=2)
    nbformat.write(crash, subs / f"{FIXTURE}__crash.ipynb")
    nbformat.write(solution(), subs / f"{FIXTURE} (renamed by a browser).ipynb")
    (subs / f"{FIXTURE}__text.ipynb").write_text("this is not a notebook\n")
    unknown = copy.deepcopy(solution())
    unknown.metadata.setdefault("otter", {})["assignment_name"] = "77_unknown"
    nbformat.write(unknown, subs / "77_unknown.ipynb")
    return subs


@pytest.fixture(scope="module")
def graded(submissions, tmp_path_factory):
    out = tmp_path_factory.mktemp("csv") / "grades.csv"
    grade([submissions], out, autograder(), 300.0, jobs=1, progress=False)
    return out, read_csv(out)


@pytest.mark.slow
def test_csv_columns_and_full_marks_for_the_solution(graded):
    _, by = graded
    rows = by[f"{FIXTURE}__solution"]
    assert list(rows[0]) == ["submission", "notebook", "question", "points", "possible"]
    assert rows[-1]["question"] == "TOTAL (auto-graded)" and rows[-1]["possible"] == "8"
    assert {r["notebook"] for r in rows} == {FIXTURE}
    manual = [r for r in rows if r["question"] == "q5 (manual)"]
    assert manual and manual[0]["points"] == "" and manual[0]["possible"] == "2"
    assert points(rows) == FULL
    assert notes(rows) == ""


@pytest.mark.slow
def test_blank_half_and_wrong_submissions_earn_exactly_what_is_right(graded):
    _, by = graded
    assert points(by[f"{FIXTURE}__student"]) == dict.fromkeys(FULL, 0.0)
    assert points(by[f"{FIXTURE}__half"]) == {**FULL, "q3": 0, "q4": 0, "TOTAL (auto-graded)": 5}
    wrong = by[f"{FIXTURE}__q3wrong"]
    assert points(wrong) == {**FULL, "q3": 0, "TOTAL (auto-graded)": 6}
    assert "q3 lost points: case 2 of test 1: not the rolls of rng.integers" in notes(wrong)
    assert "hint: draw all n rolls with one call of rng.integers" in notes(wrong)


@pytest.mark.slow
def test_bad_submissions_are_one_error_row_each_and_grading_goes_on(graded):
    _, by = graded
    crash = by[f"{FIXTURE}__crash"]
    assert crash[0]["question"].startswith("ERROR: the notebook stopped the runner before")
    assert points(crash)["TOTAL (auto-graded)"] == 0 and crash[-1]["possible"] == "8"
    text = by[f"{FIXTURE}__text"]
    assert text[0]["question"].startswith("ERROR: not a notebook")
    assert text[0]["notebook"] == FIXTURE and text[0]["possible"] == "8"
    unknown = by["77_unknown"]
    assert unknown[0]["question"] == "ERROR: cannot tell the assignment (known: 90_fixture)"
    assert points(by[f"{FIXTURE} (renamed by a browser)"]) == FULL


@pytest.mark.slow
def test_same_csv_for_any_jobs_and_a_resumed_run_keeps_what_was_graded(
    graded, submissions, tmp_path
):
    first, _ = graded
    two = tmp_path / "two.csv"
    grade([submissions], two, autograder(), 300.0, jobs=2, progress=False)
    assert two.read_text() == first.read_text()
    # an interrupted run: the CSV holds the rows of two finished submissions (one of
    # them marked, to see it is not graded again) and the first row of a third
    lines = first.read_text().splitlines(keepends=True)
    done = [ln for ln in lines[1:] if "__half" in ln or "__solution" in ln]
    cut = next(ln for ln in lines[1:] if "__student" in ln)
    marked = [ln.replace(",8,8\n", ",999,8\n") for ln in done]
    partial = tmp_path / "partial.csv"
    partial.write_text(lines[0] + "".join(marked) + cut)
    grade([submissions], partial, autograder(), 300.0, jobs=1, resume=True, progress=False)
    again = partial.read_text()
    assert ",999,8\n" in again  # the finished submission was kept, not graded again
    assert again.replace(",999,8\n", ",8,8\n") == first.read_text()


def test_a_folder_with_no_notebooks_is_one_line(tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    (empty / "notes.txt").write_text("x")
    rows = grade([empty], None, autograder(), 10.0, sandbox=find(), progress=False)
    assert rows == []
    assert f"{empty}: a folder with no notebooks (*.ipynb)" in capsys.readouterr().err


def _cli(*args, **kw):
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
    }
    env.update(kw.pop("env", {}))
    return subprocess.run(
        [sys.executable, "-m", "mqteach", "grade", *args],
        capture_output=True,
        text=True,
        env=env,
        **kw,
    )


@pytest.mark.slow
def test_the_command_names_its_sandbox_and_refuses_without_one(tmp_path):
    sub = tmp_path / f"{FIXTURE}.ipynb"
    nbformat.write(solution(), sub)
    out = tmp_path / "g.csv"
    ok = _cli(str(sub), "--autograder", str(autograder()), "--out", str(out))
    assert ok.returncode == 0, ok.stderr
    assert "sandbox: bubblewrap" in ok.stderr and out.read_text().count("\n") == 7
    first = ok.stderr.splitlines()[0]  # the sandbox and how a job's memory is bounded
    assert first.startswith("mqteach grade: sandbox: bubblewrap") and "; memory: " in first
    bare = _cli(
        str(sub),
        "--autograder",
        str(autograder()),
        "--out",
        str(out),
        env={"MQTEACH_BWRAP": "/nonexistent/bwrap"},
    )
    assert bare.returncode == 2 and "no sandbox: install bubblewrap" in bare.stderr
    unsafe = _cli(
        str(sub),
        "--autograder",
        str(autograder()),
        "--out",
        str(out),
        "--no-sandbox",
        env={"MQTEACH_BWRAP": "/nonexistent/bwrap"},
    )
    assert unsafe.returncode == 0, unsafe.stderr
    assert (
        "WARNING: no sandbox: the submission's code runs as you, with your files" in unsafe.stderr
    )
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    if os.geteuid() != 0:  # root writes anywhere
        bad = _cli(str(sub), "--autograder", str(autograder()), "--out", str(ro / "g.csv"))
        assert bad.returncode == 2 and "cannot write" in bad.stderr
    missing = _cli(
        str(sub), "--autograder", str(autograder()), "--out", str(tmp_path / "no" / "g.csv")
    )
    assert missing.returncode == 2 and "does not exist" in missing.stderr


# ----- Gradescope -----------------------------------------------------------------------


@pytest.mark.slow
@pytest.mark.parametrize("submitted", ["solution", "student", "nothing"])
def test_the_zip_grades_on_a_gradescope_layout(tmp_path, submitted):
    root = tmp_path / "autograder"
    (root / "submission").mkdir(parents=True)
    with zipfile.ZipFile(autograder() / f"{FIXTURE}.zip") as zf:
        zf.extractall(root / "source")
    (root / "source" / "run_autograder").chmod(0o755)
    if submitted != "nothing":
        nb = solution() if submitted == "solution" else student()
        nbformat.write(nb, root / "submission" / "my work.ipynb")
    env = {
        **os.environ,
        "MQTEACH_GRADESCOPE_ROOT": str(root),
        "MQTEACH_PYTHON": sys.executable,
        "PYTHONPATH": str(ROOT),
    }
    proc = subprocess.run(
        ["bash", str(root / "source" / "run_autograder")],
        cwd=root,
        env=env,
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    result = json.loads((root / "results" / "results.json").read_text())
    tests = {t["name"]: t for t in result["tests"]}
    assert tests["Notes for the instructor"]["visibility"] == "hidden"
    assert "sandbox: bubblewrap" in tests["Notes for the instructor"]["output"]
    if submitted == "solution":
        assert result["score"] == 8
        assert [(t["name"], t["score"], t["max_score"]) for t in result["tests"][:4]] == [
            ("q1", 2, 2),
            ("q2", 3, 3),
            ("q3", 2, 2),
            ("q4", 1, 1),
        ]
        assert all(t["visibility"] == "visible" for t in result["tests"][:4])
    elif submitted == "student":
        assert result["score"] == 0
        assert "the answer has the wrong form" in tests["q1"]["output"]
    else:
        assert result["score"] == 0 and "no notebook (.ipynb) was submitted" in result["output"]
    if os.geteuid() == 0:
        assert (root / "source").stat().st_mode & 0o777 == 0o700


READ_SOURCE = (
    """import pathlib, socket
(pathlib.Path.home() / "notes.txt").write_text("a HOME of the job's own")
ANSWER_Q4 = "a"
try:
    if "q4" in pathlib.Path({manifest!r}).read_text():
        ANSWER_Q4 = "b"
except OSError:
    pass
"""
    + CONNECT
    + """import subprocess, sys
_p = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(600)", {canary!r}],
                      start_new_session=True)
"""
)


def _gradescope_root(tmp_path, nb) -> Path:
    root = tmp_path / "autograder"
    (root / "submission").mkdir(parents=True)
    with zipfile.ZipFile(autograder() / f"{FIXTURE}.zip") as zf:
        zf.extractall(root / "source")
    nbformat.write(nb, root / "submission" / "work.ipynb")
    return root


def _dropped(root: Path, expose: str, **env) -> subprocess.CompletedProcess:
    """run_autograder in the dropped-uid mode, in a private mount namespace where
    ``expose`` (commands of _grading.exposing) has made what it lists readable."""
    env = {
        **os.environ,
        "MQTEACH_GRADESCOPE_ROOT": str(root),
        "MQTEACH_PYTHON": sys.executable,
        "MQTEACH_GRADESCOPE_SANDBOX": "dropped",
        "PYTHONPATH": str(ROOT),
        **env,
    }
    script = f"{expose} && exec bash {str(root / 'source' / 'run_autograder')!r}"
    return subprocess.run(
        ["unshare", "-m", "--propagation", "private", "bash", "-c", script],
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )


@pytest.mark.slow
@pytest.mark.skipif(
    os.geteuid() != 0, reason="dropping to another uid needs root (Gradescope runs as root)"
)
def test_without_namespaces_the_runner_is_an_unprivileged_user(tmp_path):
    """Gradescope's containers allow no user namespaces: the runner runs as a uid of the
    job's own, with a HOME of its own, no network (seccomp) and no view of the judge's
    files; its detached process dies with it.

    The Python install, the venv and the checkout may sit in private folders (/root, a
    clone in `mktemp -d`: 0700), so the test first makes them readable to every uid in a
    private mount namespace of its own (_grading.exposing); nothing else is."""
    import psutil

    canary = f"mqteach-dropped-canary-{os.getpid()}"
    listener = Listener()
    root = tmp_path / "autograder"
    manifest = str(root / "source" / "manifest.json")
    code = READ_SOURCE.format(manifest=manifest, canary=canary, port=listener.port)
    root = _gradescope_root(tmp_path, replace_answer(solution(), "q4", code))
    proc = _dropped(root, exposing(runtime_paths(), tmp_path / "stash"))
    listener.close()
    alive = [
        p
        for p in psutil.process_iter(["uids", "cmdline"])
        if canary in " ".join(p.info["cmdline"] or [])
    ]
    for p in alive:
        p.kill()
    assert proc.returncode == 0, proc.stderr
    result = json.loads((root / "results" / "results.json").read_text())
    tests = {t["name"]: (t["score"], t["max_score"]) for t in result["tests"]}
    notes_ = next(t["output"] for t in result["tests"] if t["name"] == "Notes for the instructor")
    assert "setpriv to a uid of the job's own" in notes_
    assert "sockets other than AF_UNIX refused by seccomp" in notes_
    assert "the notebook's cell" not in notes_  # its HOME was there to write in
    assert tests["q4"] == (0, 1), notes_  # the manifest and the network were out of reach
    assert listener.received == []
    assert result["score"] == 7 and tests["q1"] == (2, 2)
    assert alive == []  # its detached process was killed with it


@pytest.mark.slow
@pytest.mark.skipif(os.geteuid() != 0, reason="dropping to another uid needs root")
def test_a_venv_the_jobs_uid_cannot_read_stops_the_grader_not_the_student(tmp_path):
    """The venv in a private folder (0700, as a clone under /root or `mktemp -d`): the
    autograder stops with the path and the fix, and writes no student's result."""
    private = tmp_path / "private"
    (private / "venv").mkdir(parents=True)
    private.chmod(0o700)
    python = private / "venv" / "bin" / Path(sys.executable).name
    root = _gradescope_root(tmp_path, solution())
    bind = f"mount --bind {sys.prefix!r} {str(private / 'venv')!r}"
    proc = _dropped(root, bind, MQTEACH_PYTHON=str(python))
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert not (root / "results" / "results.json").exists()
    assert f"cannot run the grader's Python {python}" in proc.stderr, proc.stderr
    assert "Permission denied" in proc.stderr
    assert "--python PATH" in proc.stderr and "where the sandbox's user can read" in proc.stderr


def test_load_assignments_skips_a_zip_that_is_not_the_judges(tmp_path, capsys):
    with zipfile.ZipFile(tmp_path / "93_otter.zip", "w") as zf:
        zf.writestr("tests/q1.py", "test = {}")
    assert load_assignments(tmp_path) == {}
    assert "not an autograder zip of make assign" in capsys.readouterr().err


@pytest.mark.slow
def test_in_notebook_check_runs_in_a_kernel():
    """`grader.check` in a fresh kernel, from the notebook's folder: Otter's verdicts."""
    from _nbrun import check_reports, execute

    solved = check_reports(execute(assigned() / "dist" / "solutions" / f"{FIXTURE}.ipynb"))
    unsolved = check_reports(execute(assigned() / "notebooks" / f"{FIXTURE}.ipynb"))
    assert sorted(solved) == sorted(unsolved) == ["q1", "q2", "q3", "q4"]
    assert all(t.startswith(f"{q} results: ") for q, t in solved.items())
    assert all(t.startswith(f"{q} results: ✅ All test cases passed!") for q, t in solved.items())
    # the blank student version: every question "not answered yet", one line, no traceback
    assert unsolved == {
        "q1": "q1 results: not answered yet (double returns None: write its body in place "
        "of ..., or add the missing return)",
        "q2": "q2 results: not answered yet (floor_mean returns None: write its body in "
        "place of ..., or add the missing return)",
        "q3": "q3 results: not answered yet (roll returns None: write its body in place of "
        "..., or add the missing return)",
        "q4": "q4 results: not answered yet (ANSWER_Q4 is still ...)",
    }
    wrong = replace_answer(student(), "q1", "def double(x):\n    return 3 * x")
    path = assigned() / "notebooks" / "wrong_q1.ipynb"  # beside it: Notebook reads 90_fixture
    nbformat.write(wrong, path)
    text = check_reports(execute(path))["q1"]  # a failure in five lines or fewer
    assert "❌" in text and "Traceback" not in text and len(text.splitlines()) <= 5, text
    assert "verbose=True" in text and "double(1) should be 2: multiply by two" in text


@pytest.mark.slow
def test_grading_a_copy_of_the_zip_elsewhere_needs_only_the_zip(tmp_path):
    """The judge reads the zip alone; a manifest beside it that disagrees is an ERROR."""
    if not (autograder() / f"{FIXTURE}.zip").exists():  # pragma: no cover
        pytest.skip("fixture not built")
    shutil.copy(autograder() / f"{FIXTURE}.zip", tmp_path / f"{FIXTURE}.zip")
    manifest = json.loads((autograder() / f"{FIXTURE}.json").read_text())
    manifest["questions"][1]["points"] = 500
    (tmp_path / f"{FIXTURE}.json").write_text(json.dumps(manifest))
    sub = tmp_path / f"{FIXTURE}.ipynb"
    nbformat.write(solution(), sub)
    rows = grade([sub], None, tmp_path, 60.0, sandbox=find(), progress=False)
    assert rows[0]["question"].startswith("ERROR: 90_fixture.json and the zip's manifest list")
    assert rows[-1]["points"] == 0


UNPARSED = "a, b = x\nfor i, j in y:\n    pass\nc = (1, 2)\nif (n := 3):\n    pass\n(a, b), c = d"


@pytest.mark.parametrize("version", ["3.10", "3.13"])
def test_otter_unparses_tuples_as_python_3_11_on_every_version(version):
    """Otter writes the public tests with ast.unparse; 3.10 wrote `(_P, _R) = ...`, so
    `make assign` wrote other student notebooks there (mqteach/grading/unparse.py)."""
    import glob

    found = sorted(glob.glob(f"/root/.pyenv/versions/{version}*/bin/python{version}"))
    python = found[-1] if found else shutil.which(f"python{version}")
    if python is None:
        pytest.skip(f"no Python {version} here")
    code = (
        "import ast, importlib.util as u, sys\n"
        f"s = u.spec_from_file_location('unparse', {str(ROOT / 'mqteach/grading/unparse.py')!r})\n"
        "m = u.module_from_spec(s); s.loader.exec_module(m); m.patch()\n"
        "print(ast.unparse(ast.parse(sys.argv[1])))"
    )
    out = subprocess.run([python, "-c", code, UNPARSED], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == UNPARSED
