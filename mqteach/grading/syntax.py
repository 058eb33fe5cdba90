"""The grader's one way to parse Python: :func:`parse`, ``ast.parse`` under a lock.

``mqteach grade --jobs N`` grades N submissions in threads of one process. On CPython
3.11, ``ast.parse`` keeps its recursion depth in the interpreter, not the thread: when a
garbage collection inside one thread's parse runs a finaliser and another thread parses
meanwhile, the first fails with ``SystemError: AST constructor recursion depth mismatch``
(gh-106905; measured on 3.11.7: a ``--jobs 2`` run of ``benchmarks.grading`` reported "the
grader failed" for a correct submission; 3.10, 3.12 and 3.13 do not fail). Parses are
milliseconds, so one lock costs nothing measurable.
"""

from __future__ import annotations

import ast
import threading

_LOCK = threading.Lock()


def parse(source: str) -> ast.Module:
    """``ast.parse(source)``, one thread at a time."""
    with _LOCK:
        return ast.parse(source)


__all__ = ["parse"]
