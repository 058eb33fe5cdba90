"""Graded assignments: the in-notebook checker and the instructor's tools.

``from mqteach.grading import Notebook`` is all a student notebook needs (numpy and
the standard library; no Otter). The instructor's side (``mqteach grade``,
``python -m mqteach.grading assign|student``) needs ``pip install mqteach[instructor]``
and lives in submodules imported only when used.
"""

from .notebook import Notebook, Result, grading_mode

__all__ = ["Notebook", "Result", "grading_mode"]
