"""Every notebook runs top to bottom in a fresh kernel; exercises are really graded:
the committed (student) version scores below full marks, the solutions score full."""

from __future__ import annotations

import json

import pytest
from _nbrun import ROOT, answer_tags, execute, solutions_for

from mqteach.exercises import exercises_of

NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_committed_stripped(path):
    nb = json.loads(path.read_text())
    for i, cell in enumerate(nb["cells"]):
        if cell["cell_type"] == "code":
            assert cell.get("outputs") == [], f"{path.name} cell {i} has stored outputs"
            assert cell.get("execution_count") is None, (
                f"{path.name} cell {i} has an execution count"
            )


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_runs_and_grades(path):
    bank = exercises_of(path.stem) if path.stem != "00_index" else {}
    _, scores = execute(path)
    if not bank:
        return
    total = sum(e.points for e in bank.values())
    earned, possible = scores[path.stem]
    assert possible == total
    assert earned < total, "the student version must not already earn full marks"
    nb_tags = answer_tags(__import__("nbformat").read(path, as_version=4))
    assert set(nb_tags) == set(bank), "every exercise needs exactly one tagged answer cell"
    assert set(solutions_for(path.stem)) == set(bank), (
        "every exercise needs a solution in tests/solutions"
    )
    _, solved = execute(path, solved=True)
    assert solved[path.stem] == (total, total), f"solutions earn {solved[path.stem]}"
