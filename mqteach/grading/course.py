"""What a graded course changes: secret cases and public checks that give nothing away.

This repository's ``instructor/`` is public: its solutions, its hidden tests and their
seeds can be read by anyone, so a course that grades with them grades answers that can be
copied. A course keeps its own instructor folder outside the repository and a **course
secret** (docs/grading.md, "A private course"):

- *Secret cases.* ``make assign`` derives from the secret one key per assignment,
  ``HMAC-SHA256(secret, "mqteach-cases" + assignment)`` (:func:`cases_key`), and writes
  it into the autograder zip's manifest only (never into a student file; the secret
  itself is written nowhere). The judge then seeds every hidden test's ``gen`` from that
  key, the question, the test's index and its ``seed`` (:func:`generator`): the same
  secret gives the same cases, another secret other cases, and without a secret the
  generator is ``np.random.default_rng(seed)`` as before, so existing grades stay.
- *Self-study checks.* A public test cell whose first line is ``# SELF-STUDY`` judges
  the answer itself (a choice, a number): the repository's own notebooks keep it, for
  students who learn alone. :func:`course_version` (``make student``, and ``make
  assign`` with a secret) removes those checks and marks the question ``form_only``, so
  that its verdict says "format OK: your instructor's tests grade this answer".

``make assign`` also lists each question's answer names (``answers``: what its solution
cell defines) in the notebook's tests, so that the in-notebook check can tell an answer
left blank from a wrong one (:mod:`.notebook`).
"""

from __future__ import annotations

import ast
import copy
import hashlib
import hmac
import os
import re
from pathlib import Path

import numpy as np

from .blocks import question_cells
from .syntax import parse

SECRET_ENV = "MQTEACH_COURSE_SECRET"
SELF_STUDY = "# SELF-STUDY"
MIN_SECRET = 16
_KEY = re.compile(r"^[0-9a-f]{64}$")


def read_secret(secret_file: str | os.PathLike | None = None) -> bytes | None:
    """The course secret: the file's content (``--secret-file``), else the environment
    variable ``MQTEACH_COURSE_SECRET``, else None (the public seeds)."""
    if secret_file is not None:
        try:
            data = Path(secret_file).read_bytes().strip()
        except OSError as err:
            raise ValueError(f"--secret-file {str(secret_file)!r} cannot be read: {err}") from err
        where = f"--secret-file {str(secret_file)!r}"
    elif os.environ.get(SECRET_ENV):
        data, where = os.environ[SECRET_ENV].strip().encode(), SECRET_ENV
    else:
        return None
    if len(data) < MIN_SECRET:
        raise ValueError(
            f"{where}: the course secret must be at least {MIN_SECRET} characters, got "
            f"{len(data)} (e.g. python -c 'import secrets; print(secrets.token_hex(32))')"
        )
    return data


def cases_key(secret: bytes, assignment: str) -> str:
    """The assignment's key (64 hex digits) derived from the course secret."""
    msg = b"mqteach-cases\0" + assignment.encode()
    return hmac.new(secret, msg, hashlib.sha256).hexdigest()


def check_key(key) -> str | None:
    """None for a valid key (or none), else what is wrong with the manifest's value."""
    if key is None or (isinstance(key, str) and _KEY.match(key)):
        return None
    return f"cases_key must be 64 lowercase hex digits, got {key!r}"


def generator(key: str | None, question: str, test_index: int, seed: int) -> np.random.Generator:
    """The ``gen`` a hidden test's ``cases`` draws from: ``default_rng(seed)`` without a key."""
    if key is None:
        return np.random.default_rng(seed)
    words = [int(key[i : i + 8], 16) for i in range(0, len(key), 8)]
    q = int.from_bytes(hashlib.sha256(question.encode()).digest()[:4], "big")
    entropy = [*words, q, int(test_index), int(seed) % 2**64]
    return np.random.default_rng(np.random.SeedSequence(entropy))


# ----- the source's self-study checks and answer names ---------------------------------


def public_test_flags(source_nb) -> dict[str, list[bool]]:
    """For each question, one flag per public test cell (in order): is it ``# SELF-STUDY``?"""
    flags: dict[str, list[bool]] = {}
    for q, block, cell in question_cells(source_nb):
        text = cell.source.lstrip()
        if block == "TESTS" and cell.cell_type == "code" and not text.startswith("# HIDDEN"):
            flags.setdefault(q, []).append(text.startswith(SELF_STUDY))
    return flags


def answer_names(source_nb) -> dict[str, list[str]]:
    """For each question, the names its solution code cells define (functions, variables)."""
    names: dict[str, list[str]] = {}
    for q, block, cell in question_cells(source_nb):
        if block != "SOLUTION" or cell.cell_type != "code":
            continue
        try:
            tree = parse(cell.source)
        except SyntaxError:
            continue
        for node in tree.body:
            found = []
            if isinstance(node, ast.FunctionDef | ast.ClassDef):
                found = [node.name]
            elif isinstance(node, ast.Assign | ast.AnnAssign):
                targets = node.targets if isinstance(node, ast.Assign) else [node.target]
                found = [t.id for t in targets if isinstance(t, ast.Name)]
            for name in found:
                if name not in names.setdefault(q, []):
                    names[q].append(name)
    return names


class CourseError(ValueError):
    """A source whose public checks cannot be given to a course."""


def tag(
    nb: dict,
    flags: dict[str, list[bool]],
    answers: dict[str, list[str]],
    name: str,
    written: list[str] = (),
) -> dict:
    """The notebook (a dict, Otter's output) with its test cases marked ``self_study``, each
    question's ``answers`` listed and the ``written`` questions named, in order (for
    ``grader.export()``); refuses a question checked only by self-study cells (its course
    version would check nothing)."""
    nb = copy.deepcopy(nb)
    otter = nb.get("metadata", {}).get("otter", {})
    if written:
        otter["written"] = list(written)
    tests = otter.get("tests", {})
    for q, spec in tests.items():
        cases = spec["suites"][0]["cases"]
        marks = flags.get(q, [])
        if len(marks) != len(cases):
            raise CourseError(
                f"{name} {q}: {len(marks)} public test cells but Otter stored {len(cases)} cases"
            )
        if marks and all(marks):
            raise CourseError(
                f"{name} {q}: every public test is {SELF_STUDY}; add one that checks only the "
                "answer's form (a course's release keeps only that one)"
            )
        for case, mark in zip(cases, marks):
            if mark:
                case["self_study"] = True
        if answers.get(q):
            spec["answers"] = list(answers[q])
    return nb


def course_version(nb: dict) -> dict:
    """The notebook without its self-study checks; their questions marked ``form_only``."""
    nb = copy.deepcopy(nb)
    for spec in nb.get("metadata", {}).get("otter", {}).get("tests", {}).values():
        cases = spec["suites"][0]["cases"]
        kept = [c for c in cases if not c.get("self_study")]
        if len(kept) != len(cases):
            spec["suites"][0]["cases"] = kept
            spec["form_only"] = True
    return nb


def self_study_cases(nb: dict) -> list[str]:
    """The questions of a notebook that still hold a self-study check (a release must not)."""
    tests = nb.get("metadata", {}).get("otter", {}).get("tests", {})
    return [
        q for q, s in tests.items() if any(c.get("self_study") for c in s["suites"][0]["cases"])
    ]
