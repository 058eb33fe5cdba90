"""A lab, not a lecture (issue 18): every notebook's graded questions come where their idea
is taught, so no more than ``MAX_WORDS`` words of prose stand between the start of a
notebook, or one auto-graded question, and the next (the prose after the last one too).

Counted on the assignment sources (instructor/NN_*.ipynb): the words of the markdown cells
outside the question blocks; a question with tests (not ``manual: true``) ends a stretch.
"""

from __future__ import annotations

import json
import re

import pytest
from conftest import ROOT

MAX_WORDS = 900
SOURCES = sorted((ROOT / "instructor").glob("[0-9][0-9]_*.ipynb"))


def stretches(path) -> list[tuple[str, int]]:
    """(what ends the stretch, words of prose in it), in the notebook's order."""
    out, words, inside, manual = [], 0, False, False
    for cell in json.loads(path.read_text(encoding="utf-8"))["cells"]:
        src = "".join(cell["source"])
        if cell["cell_type"] == "raw" and src.startswith("# BEGIN QUESTION"):
            inside, manual = True, bool(re.search(r"^manual:\s*true", src, re.M))
            name = re.search(r"^name:\s*(\S+)", src, re.M).group(1)
            if not manual:
                out.append((name, words))
                words = 0
        elif cell["cell_type"] == "raw" and src.startswith("# END QUESTION"):
            inside = False
        elif cell["cell_type"] == "markdown" and not inside:
            words += len(src.split())
    out.append(("the end", words))
    return out


def test_stretches_count_words(tmp_path):
    nb = {
        "cells": [
            {"cell_type": "markdown", "source": ["one two three"]},
            {"cell_type": "raw", "source": ["# BEGIN QUESTION\nname: q1\npoints: 1"]},
            {"cell_type": "markdown", "source": ["the prompt is not prose between questions"]},
            {"cell_type": "raw", "source": ["# END QUESTION"]},
            {"cell_type": "markdown", "source": ["four five"]},
            {"cell_type": "raw", "source": ["# BEGIN QUESTION\nname: q2\npoints: 2\nmanual: true"]},
            {"cell_type": "raw", "source": ["# END QUESTION"]},
            {"cell_type": "markdown", "source": ["six"]},
        ]
    }
    path = tmp_path / "stretch.ipynb"
    path.write_text(json.dumps(nb))
    assert stretches(path) == [("q1", 3), ("the end", 3)]  # a written question ends nothing


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: p.stem)
def test_questions_come_where_the_idea_is_taught(path):
    long = [(end, n) for end, n in stretches(path) if n > MAX_WORDS]
    assert not long, f"{path.name}: more than {MAX_WORDS} words of prose before {long}"
