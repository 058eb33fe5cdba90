"""An assignment as the judge knows it: its zip's manifest, hidden tests and cases.

The zip is written by ``make assign`` (:func:`.assign.write_zip`): ``manifest.json``
(questions, points, which hidden test files belong to which question) and
``hidden/*.py``, the ``# HIDDEN`` cells of the instructor's source, each defining
``TEST`` (:mod:`.spec`). They are trusted instructor code, run here, in the judge.
:func:`load_assignment` reads it (or the folder it was unpacked in, on Gradescope) and
checks it against itself; :meth:`Assignment.cases` draws every hidden test's cases with
its seeded generator and computes their expected values, once per grading run.
"""

from __future__ import annotations

import copy
import json
import math
import threading
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

from . import plain
from .course import check_key, generator
from .spec import Test
from .syntax import parse

FORMAT = "mqteach-judge-1"


class JudgeError(RuntimeError):
    """An assignment the judge cannot use (a broken zip or hidden test)."""


def load_tests(code: str, label: str) -> list[Test]:
    """The ``TEST`` (one :class:`Test` or a list) a hidden test cell defines."""
    env: dict = {"__name__": f"mqteach_hidden_{label}"}
    try:
        exec(compile(code, label, "exec"), env)  # noqa: S102 - the instructor's own code
    except Exception as err:
        raise JudgeError(f"{label}: the hidden test raised {type(err).__name__}: {err}") from err
    test = env.get("TEST")
    tests = test if isinstance(test, list | tuple) else [test]
    if test is None or not tests or not all(isinstance(t, Test) for t in tests):
        raise JudgeError(
            f"{label}: a hidden test cell must define TEST = Test(...) (or a list of them), "
            "see instructor/README.md 'Tests'"
        )
    return list(tests)


def is_new_format(code: str) -> bool:
    """Whether a hidden cell is in the judge's format (it assigns ``TEST``)."""
    import ast

    try:
        tree = parse(code)
    except SyntaxError:
        return False
    return any(
        isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "TEST" for t in node.targets)
        for node in tree.body
    )


@dataclass
class Case:
    id: str
    question: str
    test: int
    args: dict | None  # None for a ``read`` test
    want: object = None


@dataclass
class Assignment:
    """What the judge knows of one assignment (from its zip)."""

    name: str
    zip: Path
    questions: list[dict]  # name, points, manual, auto, all_or_nothing (notebook order)
    tests: dict[str, list[Test]]
    problems: list[str] = field(default_factory=list)  # manifest disagreements
    cases_key: str | None = None  # from the course secret (.course): seeds every test's gen
    _cases: list[Case] | None = None
    _lock: threading.Lock = field(default_factory=threading.Lock)

    @property
    def auto(self) -> list[str]:
        return [q["name"] for q in self.questions if self.tests.get(q["name"])]

    def question(self, name: str) -> dict:
        return next(q for q in self.questions if q["name"] == name)

    def possible(self, name: str) -> float:
        return float(self.question(name)["points"])

    def cases(self) -> list[Case]:
        """Every case of every hidden test with its expected value (computed once)."""
        with self._lock:
            if self._cases is None:
                self._cases = draw(self)
            return self._cases


def draw(assignment: Assignment) -> list[Case]:
    out = []
    for q in assignment.auto:
        for ti, test in enumerate(assignment.tests[q]):
            if test.read is not None:
                out.append(Case(f"{q}.{ti}.0", q, ti, None, test.answer))
                continue
            gen = generator(assignment.cases_key, q, ti, test.seed)
            for ci, case in enumerate(test.cases(gen)):
                if not isinstance(case, dict):
                    raise JudgeError(f"{q} test {ti}: cases must yield dicts, got {type(case)}")
                plain.encode(case)  # refuses what cannot be sent
                want = None
                if test.expected is not None:
                    want = test.expected(**copy.deepcopy(case))
                out.append(Case(f"{q}.{ti}.{ci}", q, ti, case, want))
    return out


def load_assignment(zip_path: Path, manifest_path: Path | None = None) -> Assignment:
    """An assignment from its zip (and the ``NN_name.json`` beside it, which must agree)."""
    zip_path = Path(zip_path)
    try:
        if zip_path.is_dir():  # the zip unpacked (Gradescope's /autograder/source)
            manifest = json.loads((zip_path / "manifest.json").read_text())
        else:
            with zipfile.ZipFile(zip_path) as zf:
                manifest = json.loads(zf.read("manifest.json"))
        sources = hidden_sources(zip_path)
        if manifest.get("format") != FORMAT:
            raise JudgeError(f"{zip_path.name}: not a judge zip (format {FORMAT}); run make assign")
    except (KeyError, zipfile.BadZipFile, ValueError, OSError) as err:
        raise JudgeError(f"{zip_path.name}: not an autograder zip of make assign ({err})") from err
    tests: dict[str, list[Test]] = {}
    for q, files in manifest["hidden"].items():
        tests[q] = [
            t for f in files for t in load_tests(sources[f], f"{manifest['assignment']} {f}")
        ]
    questions = manifest["questions"]
    problems = []
    names = {q["name"] for q in questions}
    for q in tests:
        if q not in names:
            problems.append(f"the hidden tests grade {q}, which the manifest does not list")
    for q in questions:
        if q.get("auto") and not tests.get(q["name"]) and not q.get("old_format"):
            problems.append(
                f"the manifest says {q['name']} is auto-graded, no hidden test grades it"
            )
        if not isinstance(q.get("points"), int | float) or not 0 <= q["points"] < math.inf:
            problems.append(f"{q['name']}: points {q.get('points')!r}")
    key = manifest.get("cases_key")
    if check_key(key) is not None:
        problems.append(check_key(key))
        key = None
    beside = manifest_path or zip_path.with_suffix(".json")
    if beside.exists():
        other = json.loads(beside.read_text())
        if [(q["name"], q["points"]) for q in other["questions"]] != [
            (q["name"], q["points"]) for q in questions
        ]:
            problems.append(
                f"{beside.name} and the zip's manifest list different questions or points"
            )
    return Assignment(
        manifest["assignment"], zip_path.resolve(), questions, tests, problems, cases_key=key
    )


def hidden_sources(zip_path: Path) -> dict[str, str]:
    """The hidden test files of an assignment's zip (or of the folder it was unpacked in),
    by member name (``hidden/q1_1.py``)."""
    zip_path = Path(zip_path)
    if zip_path.is_dir():
        return {
            f"hidden/{p.name}": p.read_text() for p in sorted((zip_path / "hidden").glob("*.py"))
        }
    with zipfile.ZipFile(zip_path) as zf:
        return {n: zf.read(n).decode() for n in zf.namelist() if n.startswith("hidden/")}


def hidden_imports(assignments) -> list[str]:
    """The modules the hidden tests import that import here (the sandbox must have them)."""
    import ast
    import importlib.util

    found: set[str] = set()
    for a in assignments:
        try:
            trees = [parse(code) for code in hidden_sources(a.zip).values()]
        except (OSError, SyntaxError, UnicodeDecodeError, zipfile.BadZipFile):
            continue
        for tree in trees:
            for node in ast.walk(tree):
                if isinstance(node, ast.Import):
                    found |= {alias.name for alias in node.names}
                elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
                    found.add(node.module)
    ok = []
    for name in sorted(found):
        try:
            if importlib.util.find_spec(name) is not None:
                ok.append(name)
        except (ImportError, ValueError):
            pass
    return ok
