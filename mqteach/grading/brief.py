"""A failing public check in three lines or fewer: its inputs, expected against got, the hint.

:class:`~.notebook.Notebook` shows a failure as the line that computed the failing case's
inputs, the two values of a failing ``assert got == want`` (or ``np.allclose(got, want)``)
evaluated again, and the ``assert``'s message. Public tests only ever run here, so showing
their values gives nothing hidden away. Standard library only (a student needs no Otter).
"""

from __future__ import annotations

import ast
import os
from contextlib import redirect_stderr, redirect_stdout

from .syntax import parse

_WIDTH = 100
_COMPARING = frozenset({"allclose", "isclose", "array_equal", "approx"})


def _short(text: str) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= _WIDTH else text[: _WIDTH - 3] + "..."


def _names(source: str) -> set[str]:
    try:
        return {n.id for n in ast.walk(parse(source)) if isinstance(n, ast.Name)}
    except SyntaxError:
        return set()


def _bound(source: str) -> set[str]:
    try:
        tree = parse(source)
    except SyntaxError:
        return set()
    return {
        n.id for n in ast.walk(tree) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store)
    }


def _compared(source: str, env: dict) -> tuple[str, str] | None:
    """(expected, got) of a failing ``assert got == want`` or ``assert np.allclose(got,
    want)`` line (the first such comparison in it that is false), evaluated again."""
    try:
        tree = parse(source.strip())
    except SyntaxError:
        return None
    if not tree.body or not isinstance(tree.body[0], ast.Assert):
        return None
    test = tree.body[0].test
    parts = test.values if isinstance(test, ast.BoolOp) and isinstance(test.op, ast.And) else [test]
    for part in parts:
        pair = None
        if isinstance(part, ast.Compare) and len(part.ops) == 1 and isinstance(part.ops[0], ast.Eq):
            pair = (part.left, part.comparators[0])
        elif isinstance(part, ast.Call) and len(part.args) >= 2:
            fn = (
                part.func.attr
                if isinstance(part.func, ast.Attribute)
                else getattr(part.func, "id", "")
            )
            if fn in _COMPARING:
                pair = (part.args[0], part.args[1])
        if pair is None:
            continue
        try:
            with open(os.devnull, "w") as null, redirect_stdout(null), redirect_stderr(null):
                if eval(compile(ast.Expression(part), "<check>", "eval"), env):  # noqa: S307
                    continue  # this comparison holds: another part failed
                got, want = (
                    eval(compile(ast.Expression(x), "<check>", "eval"), env)  # noqa: S307
                    for x in pair
                )
        except Exception:  # noqa: BLE001 - a value we cannot show: show none
            return None
        return _short(repr(want)), _short(repr(got))
    return None


def _assert_test(source: str) -> str:
    """``x == y`` of a line ``assert x == y, "hint"`` (the hint is shown on its own line)."""
    try:
        node = parse(source.strip()).body[0]
    except (SyntaxError, IndexError):
        return source
    return ast.unparse(node.test) if isinstance(node, ast.Assert) else source


def brief(failure) -> list[str]:
    """At most three lines on one failing test: its inputs, expected/got, the hint."""
    examples, example, error, env = failure  # env: the test's own globals (doctest's copy)
    if example is None:
        return []
    lines = []
    used = _names(example.source)
    before = examples[: examples.index(example)] if example in examples else []
    inputs = [e for e in before if _bound(e.source) & used and "(" in e.source]
    error = error or "the line printed something unexpected"
    if inputs:
        lines.append("case: " + _short(inputs[-1].source))
    elif error.startswith("AssertionError"):  # the assert holds its inputs: show its test
        lines.append("case: " + _short(_assert_test(example.source)))
    if error.startswith("AssertionError"):
        pair = _compared(example.source, env)
        if pair is not None:
            lines.append(f"expected {pair[0]}, got {pair[1]}")
        hint = error.partition(":")[2].strip()
        lines.append("hint: " + _short(hint) if hint else "failed: " + _short(example.source))
    else:
        lines.append(("failed: " + _short(example.source)) if not inputs else "")
        lines.append("error: " + _short(error))
    return [line for line in lines if line][:3]


def hint(failure) -> str:
    """The hint of a failing ``assert ..., "hint"`` (empty for any other failure)."""
    if failure is None or not (failure[2] or "").startswith("AssertionError"):
        return "" if failure is None or failure[2] is None else _short(failure[2])
    return _short(failure[2].partition(":")[2].strip())
