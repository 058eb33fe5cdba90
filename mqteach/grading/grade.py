"""``mqteach grade``: grade submissions with the hidden tests, one CSV row per question.

For every submission: read it (not a notebook: a row saying so), tell its assignment
(the notebook's ``otter.assignment_name`` metadata, else its file name), scan its code
(:mod:`mqteach.grading.scan`), then grade a copy in a fresh kernel with ``otter run``
and the assignment's autograder zip, with :mod:`mqteach.grading.guard` installed before
the first cell and the grading event raised after the last. The points are the guard's
authenticated report (Otter's results.json only as a cross-check: the lower of the two
counts); questions a finding could have affected get 0. A crash, a time-out or an
incomplete report gives 0 points and a row saying so, and grading goes on.
"""

from __future__ import annotations

import csv
import json
import os
import re
import secrets
import subprocess
import sys
import tempfile
import threading
from dataclasses import dataclass, field
from pathlib import Path

import nbformat

from .assign import ROOT, read_tests
from .lint import module_aliases, used_names
from .report import decide, parse_report
from .scan import scan_notebook

GUARD_CELL = (
    "# mqteach grade: the guard (mqteach/grading/guard.py), before any cell of the submission\n"
    "import mqteach.grading.guard as _mqteach_guard\n"
    "_mqteach_guard.install({secret!r})\n"
    "del _mqteach_guard"
)
RUN_CELL = (
    "# mqteach grade: the guard runs the hidden tests now\n"
    "import sys as _mqteach_sys\n"
    '_mqteach_sys.audit("mqteach.grading.run")'
)
FIELDS = ("submission", "notebook", "question", "points", "possible")


@dataclass
class Assignment:
    """What the grader knows of one assignment (from dist/autograder)."""

    name: str
    zip: Path
    questions: list[dict]  # name, points, manual, auto (the manifest, in notebook order)
    tests: dict[str, dict]  # question -> OK-format test (hidden included)

    @property
    def auto(self) -> list[str]:
        return [q["name"] for q in self.questions if q.get("auto") and q["name"] in self.tests]

    def possible(self, question: str) -> float:
        return float(next(q["points"] for q in self.questions if q["name"] == question))

    def names(self, question: str) -> set[str]:
        cases = self.tests[question]["suites"][0]["cases"]
        return set().union(*(used_names(c["code"]) for c in cases))


def load_assignments(autograder_dir: Path) -> dict[str, Assignment]:
    found = {}
    for zp in sorted(Path(autograder_dir).glob("[0-9][0-9]_*.zip")):
        manifest_path = zp.with_suffix(".json")
        tests = read_tests(zp)
        if manifest_path.exists():
            questions = json.loads(manifest_path.read_text())["questions"]
        else:  # a zip made elsewhere: the auto-graded questions only
            questions = [
                {"name": q, "points": t.get("points", 1), "manual": False, "auto": True}
                for q, t in tests.items()
            ]
        found[zp.stem] = Assignment(zp.stem, zp.resolve(), questions, tests)
    return found


@dataclass
class Outcome:
    """The grade of one submission."""

    submission: str
    notebook: str
    points: dict[str, float] = field(default_factory=dict)  # auto questions
    notes: list[str] = field(default_factory=list)
    error: str | None = None

    def rows(self, assignment: Assignment | None) -> list[dict]:
        base = {"submission": self.submission, "notebook": self.notebook}
        rows = []
        total, possible = 0.0, 0.0
        if self.error is not None:
            possible = sum(assignment.possible(q) for q in assignment.auto) if assignment else 0.0
            rows.append(
                {
                    **base,
                    "question": f"ERROR: {self.error}",
                    "points": 0,
                    "possible": _num(possible),
                }
            )
        elif assignment is not None:
            for q in assignment.questions:
                if q["name"] in assignment.auto:
                    got = self.points.get(q["name"], 0.0)
                    total, possible = total + got, possible + assignment.possible(q["name"])
                    rows.append(
                        {
                            **base,
                            "question": q["name"],
                            "points": _num(got),
                            "possible": _num(assignment.possible(q["name"])),
                        }
                    )
                else:
                    rows.append(
                        {
                            **base,
                            "question": f"{q['name']} (manual)",
                            "points": "",
                            "possible": _num(float(q["points"])),
                        }
                    )
        for note in self.notes:
            rows.append({**base, "question": f"NOTE: {note}", "points": "", "possible": ""})
        rows.append(
            {
                **base,
                "question": "TOTAL (auto-graded)",
                "points": _num(total),
                "possible": _num(possible),
            }
        )
        return rows


def _num(x: float):
    return int(x) if float(x).is_integer() else round(float(x), 6)


def expand(paths: list[str | Path]) -> list[Path]:
    """Files to grade: the named files, and every (non-hidden) file in a named folder."""
    out = []
    for p in map(Path, paths):
        if p.is_dir():
            out += sorted(f for f in p.iterdir() if f.is_file() and not f.name.startswith("."))
        else:
            out.append(p)
    return out


def identify(nb, path: Path, known: dict[str, Assignment]) -> str | None:
    """The assignment of a submission: its metadata, else its file name's NN_ prefix."""
    name = nb.get("metadata", {}).get("otter", {}).get("assignment_name")
    if name in known:
        return name
    for stem in sorted(known, key=len, reverse=True):
        if path.stem.startswith(stem):
            return stem
    prefix = re.match(r"(\d\d)_", path.name)
    matches = [s for s in known if prefix and s.startswith(prefix.group(1) + "_")]
    return matches[0] if len(matches) == 1 else None


def _graded_copy(nb, assignment: str, secret: str):
    """The submission as graded: Otter's check markers removed, the guard added."""
    nb = nbformat.from_dict(json.loads(json.dumps(nb)))
    for cell in nb.cells:
        cell.metadata.pop("otter", None)
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nb.metadata.setdefault("otter", {})["assignment_name"] = assignment
    nb.cells.insert(0, nbformat.v4.new_code_cell(GUARD_CELL.format(secret=secret)))
    nb.cells.append(nbformat.v4.new_code_cell(RUN_CELL))
    for cell in nb.cells:
        cell.pop("id", None)
    nb.nbformat_minor = 4
    return nb


def _kill_tree(proc: subprocess.Popen) -> None:
    try:
        import psutil

        parent = psutil.Process(proc.pid)
        for child in parent.children(recursive=True):
            child.kill()
    except Exception:
        pass
    proc.kill()


def _otter_scores(results_json: Path) -> dict[str, float]:
    try:
        tests = json.loads(results_json.read_text())["tests"]
    except (OSError, ValueError, KeyError):
        return {}
    return {t["name"]: float(t["score"]) for t in tests if t.get("score") is not None}


def run_guarded(nb, assignment: Assignment, timeout: float, protected: list[str]):
    """Execute the graded copy; return (records, problem, otter's scores)."""
    key = secrets.token_bytes(32)
    with tempfile.TemporaryDirectory(prefix="mqteach-grade-") as tmp:
        tmp = Path(tmp)
        fifo = tmp / "report.fifo"
        os.mkfifo(fifo, 0o600)
        secret = tmp / "secret.json"
        tests = [[q, f"tests/{q}.py"] for q in assignment.auto]
        aliases = {}
        for q in assignment.auto:
            aliases.update(module_aliases(assignment.tests[q]))
        secret.write_text(
            json.dumps(
                {
                    "key": key.hex(),
                    "fifo": str(fifo),
                    "tests": tests,
                    "protected": protected,
                    "aliases": aliases,
                }
            )
        )
        secret.chmod(0o600)
        copy = tmp / f"{assignment.name}.ipynb"
        nbformat.write(_graded_copy(nb, assignment.name, str(secret)), copy)
        out = tmp / "out"
        out.mkdir()
        chunks: list[bytes] = []

        def read():
            with open(fifo, "rb") as f:
                while block := f.read(65536):
                    chunks.append(block)

        reader = threading.Thread(target=read, daemon=True)
        reader.start()
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
        cmd = [
            sys.executable,
            "-m",
            "otter",
            "run",
            "--no-logo",
            "-a",
            str(assignment.zip),
            "-o",
            str(out),
            str(copy),
        ]
        proc = subprocess.Popen(
            cmd,
            cwd=tmp,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        problem = None
        try:
            proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            _kill_tree(proc)
            proc.communicate()
            problem = f"timed out after {timeout:g} s"
        if reader.is_alive():  # no writer ever came (or it hangs): end the read
            try:
                os.close(os.open(fifo, os.O_WRONLY | os.O_NONBLOCK))
            except OSError:
                pass
            reader.join(5)
        records, report_problem = parse_report(b"".join(chunks), key)
        return records, problem or report_problem, _otter_scores(out / "results.json")


def protected_paths() -> list[str]:
    """What no submission may read: the instructor's sources, solutions and hidden tests."""
    return [str(ROOT / d) for d in ("instructor", "dist", "tests") if (ROOT / d).exists()]


def grade_one(
    path: Path, known: dict[str, Assignment], timeout: float
) -> tuple[Outcome, Assignment | None]:
    label = str(path)
    try:
        nb = nbformat.read(path, as_version=4)
        nbformat.validate(nb)
    except Exception as err:
        name = identify({}, path, known)
        outcome = Outcome(label, name or "?", error=f"not a notebook ({type(err).__name__})")
        return outcome, known.get(name)
    name = identify(nb, path, known)
    if name is None:
        return Outcome(
            label, "?", error=f"cannot tell the assignment (known: {', '.join(known)})"
        ), None
    assignment = known[name]
    findings = scan_notebook(nb)
    protected = protected_paths() + [str(assignment.zip)]
    records, problem, otter = run_guarded(nb, assignment, timeout, protected)
    if problem is not None:
        return Outcome(label, name, error=problem), assignment
    points, notes = decide(assignment, records, findings)
    for q in assignment.auto:
        if q in otter and otter[q] < points.get(q, 0.0):
            notes.append(f"{q}: Otter's results.json says {otter[q]:g}, the lower count is kept")
            points[q] = otter[q]
    return Outcome(label, name, points, notes), assignment


def grade(
    paths, out: Path | None, autograder_dir: Path, timeout: float, jobs: int = 1
) -> list[dict]:
    """Grade every submission (``jobs`` at a time); write the CSV (when ``out``); return
    its rows, in the order of the submissions."""
    from concurrent.futures import ThreadPoolExecutor

    from tqdm.auto import tqdm

    known = load_assignments(autograder_dir)
    if not known:
        raise FileNotFoundError(f"no autograder zips in {autograder_dir}: run `make assign` first")
    files = expand(paths)
    with ThreadPoolExecutor(max_workers=max(1, int(jobs))) as pool:  # each one is a subprocess
        graded = pool.map(lambda f: grade_one(f, known, timeout), files)
        bar = tqdm(
            graded, total=len(files), desc="grading", unit="submission", disable=len(files) < 2
        )
        rows = [row for outcome, assignment in bar for row in outcome.rows(assignment)]
    if out is not None:
        from ..outputs import atomic_file

        with atomic_file(out) as tmp_path, open(tmp_path, "w", newline="", encoding="utf-8") as fh:
            w = csv.DictWriter(fh, fieldnames=FIELDS)
            w.writeheader()
            w.writerows(rows)
    return rows
