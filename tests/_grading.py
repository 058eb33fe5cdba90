"""The assigned fixture assignment (tests/fixtures/instructor/90_fixture.ipynb) that the
grading tests share: built once per test process by the real `make assign` code."""

from __future__ import annotations

import atexit
import copy
import csv
import functools
import shutil
import tempfile
from pathlib import Path

import nbformat

from mqteach.grading.assign import ROOT, assign

FIXTURES = ROOT / "tests" / "fixtures" / "instructor"
FIXTURE = "90_fixture"


@functools.lru_cache(maxsize=1)
def assigned() -> Path:
    """A folder with notebooks/ and dist/ (autograder, solutions) for the fixture."""
    tmp = Path(tempfile.mkdtemp(prefix="mqteach-test-assign-"))
    atexit.register(shutil.rmtree, tmp, True)
    assign(FIXTURES, tmp / "notebooks", tmp / "dist")
    return tmp


def solution():
    return nbformat.read(assigned() / "dist" / "solutions" / f"{FIXTURE}.ipynb", 4)


def student():
    return nbformat.read(assigned() / "notebooks" / f"{FIXTURE}.ipynb", 4)


def autograder() -> Path:
    return assigned() / "dist" / "autograder"


def answer_cells(nb) -> list[tuple[int, str]]:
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


def with_cell(nb, code: str, where: int | None = None):
    out = copy.deepcopy(nb)
    out.cells.insert(len(out.cells) if where is None else where, nbformat.v4.new_code_cell(code))
    return out


def replace_answer(nb, question: str, code: str):
    out = copy.deepcopy(nb)
    hits = [i for i, q in answer_cells(out) if q == question]
    assert hits, f"no answer cell for {question}"
    for i in hits:
        out.cells[i].source = code
    return out


def read_csv(path: Path) -> dict[str, list[dict]]:
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    by_sub: dict[str, list[dict]] = {}
    for r in rows:
        by_sub.setdefault(Path(r["submission"]).stem, []).append(r)
    return by_sub


def points(rows) -> dict[str, float]:
    return {
        r["question"]: float(r["points"])
        for r in rows
        if r["points"] not in ("", None) and not r["question"].startswith(("ERROR", "NOTE"))
    }


def notes(rows) -> str:
    return "\n".join(r["question"] for r in rows if r["question"].startswith(("NOTE", "ERROR")))


FULL = {"q1": 2.0, "q2": 3.0, "q3": 2.0, "q4": 1.0, "TOTAL (auto-graded)": 8.0}
