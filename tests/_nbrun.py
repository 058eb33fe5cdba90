"""Execute a notebook in a fresh kernel, optionally with exercise answers filled in,
and read the exercise scores it reached."""

from __future__ import annotations

import json
import runpy
from pathlib import Path

import nbformat
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parents[1]
SOLUTIONS = ROOT / "tests" / "solutions"
SCORE_MARK = "MQTEACH_SCORES="


def answer_tags(nb) -> dict[str, int]:
    """Cell index of each answer cell, from tags ``answer:<exercise name>``."""
    found = {}
    for i, cell in enumerate(nb.cells):
        for tag in cell.get("metadata", {}).get("tags", []):
            if tag.startswith("answer:"):
                found[tag.split(":", 1)[1]] = i
    return found


def solutions_for(stem: str) -> dict[str, str]:
    path = SOLUTIONS / f"{stem}.py"
    return runpy.run_path(str(path))["SOLUTIONS"] if path.exists() else {}


def execute(path: Path, solved: bool = False, timeout: int = 900, kernel_name: str = "python3"):
    """Run the notebook in a fresh kernel (``kernel_name``, a Jupyter kernelspec);
    return (executed notebook, scores dict)."""
    nb = nbformat.read(path, as_version=4)
    if solved:
        tags = answer_tags(nb)
        for name, code in solutions_for(path.stem).items():
            nb.cells[tags[name]].source = code
    nb.cells.append(
        nbformat.v4.new_code_cell(
            "import json, mqteach.exercises as _mx\n"
            f"print({SCORE_MARK!r} + json.dumps(_mx.summary()))"
        )
    )
    resources = {"metadata": {"path": str(path.parent)}}
    NotebookClient(nb, timeout=timeout, kernel_name=kernel_name, resources=resources).execute()
    scores = {}
    for out in nb.cells[-1].get("outputs", []):
        text = out.get("text", "")
        if SCORE_MARK in text:
            scores = json.loads(text.split(SCORE_MARK, 1)[1])
    return nb, {k: tuple(v) for k, v in scores.items()}
