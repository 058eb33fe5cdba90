"""Self-study exercises, graded automatically in the notebook itself.

Each notebook's exercises live in a module of this package (``nb01`` for
``01_the_mdp`` ...). A checker computes the right answer with the library (never a
hard-coded number) and compares. In the notebook::

    from mqteach.exercises import Exercises
    ex = Exercises("01_the_mdp")
    answer = ...            # the student's answer replaces the ...
    ex.check("windy_steps", answer)
    ex.report()             # score so far

An unanswered exercise (still ``...``) scores 0 and says so; a wrong one scores 0
with a hint; neither raises, so a notebook always runs top to bottom.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from importlib import import_module

_REGISTRY: dict[str, dict[str, Exercise]] = {}
_SESSIONS: list[Exercises] = []
NOTEBOOK_MODULES = {
    "01_the_mdp": "nb01",
    "02_vector_td": "nb02",
    "03_exploration": "nb03",
    "04_weights_and_tradeoffs": "nb04",
    "05_reproducing_the_paper": "nb05",
    "06_drift_world": "nb06",
}


@dataclass(frozen=True)
class Exercise:
    notebook: str
    name: str
    points: int
    checker: Callable  # answer -> (ok, feedback)
    prompt: str


def exercise(notebook: str, name: str, points: int = 1):
    """Register ``fn(answer) -> (ok: bool, feedback: str)`` as an exercise."""

    def wrap(fn):
        _REGISTRY.setdefault(notebook, {})[name] = Exercise(
            notebook, name, points, fn, (fn.__doc__ or "").strip()
        )
        return fn

    return wrap


def exercises_of(notebook: str) -> dict[str, Exercise]:
    """All exercises registered for a notebook."""
    if notebook not in NOTEBOOK_MODULES:
        raise ValueError(f"notebook must be one of {sorted(NOTEBOOK_MODULES)}, got {notebook!r}")
    try:
        import_module(f"{__name__}.{NOTEBOOK_MODULES[notebook]}")
    except ModuleNotFoundError as err:
        if err.name != f"{__name__}.{NOTEBOOK_MODULES[notebook]}":
            raise
    return _REGISTRY.get(notebook, {})


class Exercises:
    """The grader of one notebook's exercises."""

    def __init__(self, notebook: str):
        self.notebook = notebook
        self.bank = exercises_of(notebook)
        self.results: dict[str, tuple[bool, str]] = {}
        _SESSIONS.append(self)

    def check(self, name: str, answer) -> bool:
        """Grade ``answer`` to exercise ``name``; print the verdict; return whether it is right."""
        if name not in self.bank:
            raise ValueError(
                f"name must be one of {sorted(self.bank)} for {self.notebook}, got {name!r}"
            )
        if answer is ...:
            ok, feedback = False, "not answered yet: replace the ... with your answer"
        else:
            try:
                ok, feedback = self.bank[name].checker(answer)
            except Exception as err:  # a malformed answer is feedback, not a crash
                ok, feedback = False, f"could not check this answer: {type(err).__name__}: {err}"
        self.results[name] = (bool(ok), feedback)
        print(f"{'✓' if ok else '✗'} {name}: {feedback}")
        return bool(ok)

    def score(self) -> tuple[int, int]:
        """(points earned, points possible) over all of this notebook's exercises."""
        earned = sum(self.bank[n].points for n, (ok, _) in self.results.items() if ok)
        return earned, sum(e.points for e in self.bank.values())

    def report(self) -> tuple[int, int]:
        earned, total = self.score()
        missing = sorted(set(self.bank) - set(self.results))
        print(
            f"{self.notebook}: {earned} / {total} points"
            + (f"; not checked: {missing}" if missing else "")
        )
        return earned, total


def summary() -> dict[str, tuple[int, int]]:
    """Scores of every grader created in this process (what the CI test reads)."""
    return {s.notebook: s.score() for s in _SESSIONS}


def close(value, expected, rtol: float = 1e-6, atol: float = 1e-9) -> bool:
    """Whether a numeric answer (scalar or array) matches, shape included."""
    import numpy as np

    value, expected = np.asarray(value, dtype=float), np.asarray(expected, dtype=float)
    return value.shape == expected.shape and bool(
        np.allclose(value, expected, rtol=rtol, atol=atol)
    )
