"""The rules a hidden test must follow to be tamper resistant (instructor/README.md).

A test runs in the student's namespace: every name it does not bind itself is the
student's. So a test imports what it uses (``import numpy as np`` inside the test, not
the notebook's ``np``, which a student can rebind to anything), takes the student's
answer through plain conversions first, and states its verdict with ``assert``, not by
printing a value for doctest to compare (a printed expected value sits in doctest's
frame, where an answer object could read it).
"""

from __future__ import annotations

import ast
import builtins
import doctest

# The names a test may take for a module, and the module each one means.
MODULE_ALIASES = {
    "np": "numpy",
    "numpy": "numpy",
    "mqteach": "mqteach",
    "math": "math",
    "random": "random",
    "scipy": "scipy",
    "itertools": "itertools",
    "functools": "functools",
    "collections": "collections",
    "operator": "operator",
    "statistics": "statistics",
    "fractions": "fractions",
    "json": "json",
    "sys": "sys",
    "os": "os",
    "re": "re",
    "copy": "copy",
    "dataclasses": "dataclasses",
    "numbers": "numbers",
}
MODULE_NAMES = frozenset(MODULE_ALIASES)


def free_names(code: str) -> set[str]:
    """Names a doctest's examples read without binding them (the student's names)."""
    bound, loaded = set(), set()
    for ex in doctest.DocTestParser().get_examples(code):
        try:
            tree = ast.parse(ex.source)
        except SyntaxError:
            continue
        for node in ast.walk(tree):
            if isinstance(node, ast.Name):
                (loaded if isinstance(node.ctx, ast.Load) else bound).add(node.id)
            elif isinstance(node, (ast.Import, ast.ImportFrom)):
                bound |= {(a.asname or a.name).split(".")[0] for a in node.names}
            elif isinstance(node, (ast.FunctionDef, ast.ClassDef, ast.Lambda)):
                if not isinstance(node, ast.Lambda):
                    bound.add(node.name)
                args = node.args
                bound |= {a.arg for a in args.args + args.kwonlyargs + args.posonlyargs}
                bound |= {a.arg for a in (args.vararg, args.kwarg) if a is not None}
            elif isinstance(node, ast.ExceptHandler) and node.name:
                bound.add(node.name)
    return loaded - bound


def used_names(code: str) -> set[str]:
    """Every name a test reads (builtins included): what a shadowed builtin can affect."""
    names = set()
    for ex in doctest.DocTestParser().get_examples(code):
        try:
            tree = ast.parse(ex.source)
        except SyntaxError:
            continue
        names |= {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}
        names |= {n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute)}
    return names


def module_aliases(spec: dict) -> dict[str, str]:
    """Module names a question's tests read from the notebook (rule 1 broken): the
    guard then checks the notebook still binds each to the real module."""
    free = set()
    for case in spec["suites"][0]["cases"]:
        free |= free_names(case["code"])
    return {name: MODULE_ALIASES[name] for name in sorted(free & MODULE_NAMES)}


def lint_question(spec: dict) -> list[str]:
    """Rule violations of one question's OK-format tests (empty when it follows them)."""
    problems = []
    cases = spec["suites"][0]["cases"]
    hidden = [c for c in cases if c.get("hidden", True)]
    if not hidden:
        problems.append("no hidden test: the grade would rest on the public tests alone")
    for i, case in enumerate(cases):
        if not case.get("hidden", True):  # public tests give feedback, never a grade
            continue
        free = free_names(case["code"]) - set(dir(builtins))
        for name in sorted(free & MODULE_NAMES):
            problems.append(
                f"hidden test {i + 1} uses the notebook's {name!r}: import it inside the test"
            )
        wants = [ex.want.strip() for ex in doctest.DocTestParser().get_examples(case["code"])]
        if any(w not in ("", "True") for w in wants):
            problems.append(
                f"hidden test {i + 1} compares printed output: assert the comparison instead"
            )
    return problems
