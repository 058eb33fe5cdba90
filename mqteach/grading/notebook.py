"""In-notebook feedback: ``grader.check("q1")`` runs a question's *public* tests.

``otter assign`` stores the public tests of every question, in Otter's OK format, in
the student notebook's own metadata (``nb.metadata["otter"]["tests"]``; the hidden
tests are only in the autograder zip). This module reads them from there and runs
them the way Otter's ``Notebook.check`` does (``otter/test_files/ok_test.py``: one
doctest per test case, run in the caller's globals, a case passes when its doctest
has no failure), so a student needs numpy and the standard library, not Otter's
half-gigabyte install. ``tests/test_grading.py`` checks that the verdicts, the
points and the messages are Otter's own for the same tests.

It is feedback, not a grade: a student can patch it or its verdicts at will. Grades
come only from ``mqteach grade`` (hidden tests in a fresh kernel). Under Otter's
grading run (``otter run``, Gradescope, ``mqteach grade``) ``check`` does nothing
and says so: Otter then runs every test itself at the end of the notebook.
"""

from __future__ import annotations

import doctest
import io
import json
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager, redirect_stderr, redirect_stdout
from dataclasses import dataclass, field
from pathlib import Path
from textwrap import dedent, indent

_PASS, _FAIL = "✅ Test case passed", "❌ Test case failed\n"


def grading_mode() -> bool:
    """Whether this notebook is being graded: ``MQTEACH_GRADING=1``, which the sandboxed
    runner of ``mqteach grade`` sets (:mod:`mqteach.grading.runner`), or Otter's grading
    mode. The student can fake either: it only silences feedback, it grants nothing."""
    if os.environ.get("MQTEACH_GRADING") == "1":
        return True
    otter_nb = sys.modules.get("otter.check.notebook")
    return bool(getattr(getattr(otter_nb, "Notebook", None), "_grading_mode", False))


@contextmanager
def _hide_display() -> Iterator[None]:
    """Otter's ``hide_outputs``: no rich display (plots) while a test runs."""
    try:
        from IPython import get_ipython
    except ImportError:  # plain Python: nothing to hide
        yield
        return
    ipy = get_ipython()
    if ipy is None:
        yield
        return
    old = ipy.display_formatter.formatters
    ipy.display_formatter.formatters = {}
    try:
        yield
    finally:
        ipy.display_formatter.formatters = old


def run_doctest(name: str, source: str, env: dict) -> tuple[bool, str]:
    """Otter's ``run_doctest``: (passed, doctest's verbose report if it failed)."""
    examples = doctest.DocTestParser().parse(source, name)
    test = doctest.DocTest(
        [e for e in examples if isinstance(e, doctest.Example)], env, name, None, None, source
    )
    runner = doctest.DocTestRunner(verbose=True)
    report = io.StringIO()
    with redirect_stdout(report), redirect_stderr(report), _hide_display():
        runner.run(test, clear_globs=False)
    with open(os.devnull, "w") as null, redirect_stderr(null), redirect_stdout(null):
        result = runner.summarize(verbose=True)
    return (True, "") if result.failed == 0 else (False, report.getvalue())


@dataclass
class Case:
    name: str
    code: str
    points: float
    passed: bool | None = None
    message: str = ""
    failure_message: str | None = None
    success_message: str | None = None


def _resolve_points(total, cases: list[dict]) -> list[float]:
    """Otter's ``TestFile.resolve_test_file_points`` (same rules, same numbers)."""
    given = [c.get("points") for c in cases]
    if isinstance(total, list):
        if len(total) != len(cases):
            raise ValueError(f"points lists {len(total)} values for {len(cases)} test cases")
        given, total = list(total), None
    elif total is not None and not isinstance(total, (int, float)):
        raise TypeError(f"points must be a number or a list, got {type(total).__name__}")
    fixed = sum(p for p in given if p is not None)
    n_free = sum(p is None for p in given)
    if total is not None:
        if fixed > total:
            raise ValueError("more points in the test cases than the question's points")
        per_free = (total - fixed) / n_free if n_free else 0.0
    elif fixed == 0 and all(p in (0, None) for p in given):
        per_free = 1 / n_free if n_free else 0.0
    else:
        per_free = 0.0
    return [p if p is not None else per_free for p in given]


@dataclass
class Result:
    """The verdict on one question; shown as Otter shows its ``TestFile``."""

    question: str
    cases: list[Case] = field(default_factory=list)
    all_or_nothing: bool = False
    note: str | None = None  # set when nothing was run (grading mode, no tests found)

    @property
    def passed(self) -> bool:
        return self.note is None and all(c.passed for c in self.cases)

    @property
    def possible(self) -> float:
        return sum(c.points for c in self.cases)

    @property
    def score(self) -> float:
        if self.note is not None:
            return 0.0
        if self.all_or_nothing:
            return self.possible if self.passed else 0.0
        return sum(c.points for c in self.cases if c.passed)

    def summary(self) -> str:
        """Otter's ``TestFile.summary()`` text."""
        if self.note is not None:
            return f"{self.question}: {self.note}"
        if self.passed:
            text = f"{self.question} results: All test cases passed!"
            for c in self.cases:
                if c.success_message is not None:
                    text += f"\n{c.name} message: {c.success_message}"
            return text
        parts = []
        for c in self.cases:
            part = ""
            if c.passed and c.success_message is not None:
                part += f"{c.name} message: {c.success_message}\n\n"
            if not c.passed and c.failure_message is not None:
                part += f"{c.name} message: {c.failure_message}\n\n"
            part += f"{c.name} result:\n{indent(c.message.strip(), '    ')}\n\n"
            parts.append(part.strip())
        return f"{self.question} results:\n" + indent("\n\n".join(parts), "    ")

    def __repr__(self) -> str:
        return self.summary()

    def _repr_html_(self) -> str:
        from html import escape

        colour = "green" if self.passed else "red"
        return f"<pre style='color: {colour};'>{escape(self.summary())}</pre>"


class Results(list):
    """The verdicts of ``check_all``: shown one question after the other."""

    def __repr__(self) -> str:
        return "\n\n".join(r.summary() for r in self)

    def _repr_html_(self) -> str:
        return "".join(r._repr_html_() for r in self)


class Notebook:
    """The in-notebook grader of one student notebook (its public tests only).

    ``grader = Notebook("01_the_mdp.ipynb")`` (a path relative to the working
    directory, which is the notebook's folder in Jupyter); ``grader.check("q1")``
    runs question q1's public tests in the caller's globals and returns a verdict
    that displays as Otter's; ``grader.check_all()`` checks every question.
    """

    def __init__(self, nb_path: str | os.PathLike = None):
        self.path = None if nb_path is None else Path(nb_path)
        self.tests: dict[str, dict] = {}
        self.problem: str | None = None
        if grading_mode():
            return
        self._load()

    def _load(self) -> None:
        if self.path is None:
            found = sorted(Path.cwd().glob("*.ipynb"))
            if len(found) != 1:
                self.problem = "name the notebook: Notebook('NN_name.ipynb')"
                return
            self.path = found[0]
        try:
            meta = json.loads(self.path.read_text(encoding="utf-8")).get("metadata", {})
        except (OSError, ValueError) as err:
            self.problem = (
                f"cannot read the tests from {self.path} ({type(err).__name__}): keep this "
                "notebook's file name and run it from its own folder"
            )
            return
        otter = meta.get("otter", {})
        if not otter.get("OK_FORMAT", False):
            self.problem = f"{self.path} holds no tests in Otter's OK format"
            return
        self.tests = dict(otter.get("tests") or {})

    @property
    def questions(self) -> list[str]:
        """The questions that have public tests, in the notebook's order."""
        return list(self.tests)

    def check(self, question: str, global_env: dict | None = None) -> Result:
        """Run ``question``'s public tests in ``global_env`` (default: the caller's globals)."""
        if grading_mode():
            return Result(question, note="graded by the autograder at the end of the notebook")
        if self.problem is not None:
            return Result(question, note=self.problem)
        if question not in self.tests:
            raise ValueError(f"question must be one of {self.questions}, got {question!r}")
        if global_env is None:
            global_env = sys._getframe(1).f_globals
        return self._run(self.tests[question], global_env)

    def check_all(self, global_env: dict | None = None) -> Results:
        """Check every question against the caller's globals (names must not collide)."""
        if grading_mode() or self.problem is not None:
            return Results([self.check("all", global_env)])
        if global_env is None:
            global_env = sys._getframe(1).f_globals
        return Results(self.check(q, global_env) for q in self.questions)

    @staticmethod
    def _run(spec: dict, env: dict) -> Result:
        suites = spec["suites"]
        if len(suites) != 1 or suites[0].get("type", "doctest") != "doctest":
            raise ValueError(f"{spec['name']}: only one doctest suite is supported")
        raw = suites[0]["cases"]
        points = _resolve_points(spec.get("points"), raw)
        result = Result(spec["name"], all_or_nothing=spec.get("all_or_nothing", False))
        for i, (case, pts) in enumerate(zip(raw, points)):
            c = Case(
                name=case.get("name", f"{spec['name']} - {i + 1}"),
                code=dedent(case["code"]),
                points=pts,
                failure_message=case.get("failure_message"),
                success_message=case.get("success_message"),
            )
            ok, report = run_doctest(f"{spec['name']} {i}", c.code, env)
            c.passed, c.message = ok, (_PASS if ok else _FAIL + report)
            result.cases.append(c)
        return result
