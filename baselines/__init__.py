"""Deprecated: the planners moved to :mod:`mqteach.baselines`.

This folder is not installed (pyproject excludes it); it lets old code run from a
checkout of the repository: ``import baselines`` and ``from baselines.astar import
astar`` give the very modules of ``mqteach.baselines`` (the same objects, so
``isinstance(plan, baselines.Plan)`` holds for a ``mqteach.baselines`` plan) with a
DeprecationWarning. Write ``from mqteach.baselines import Plan, astar`` instead.
"""

import sys
import warnings
from importlib import import_module
from importlib.abc import Loader, MetaPathFinder
from importlib.util import find_spec, spec_from_loader

import mqteach.baselines as _target
from mqteach.baselines import *  # noqa: F403
from mqteach.baselines import __all__  # noqa: F401

warnings.warn(
    "the top-level package 'baselines' is deprecated and is not installed with mqteach; "
    "import mqteach.baselines instead (from mqteach.baselines import Plan, astar)",
    DeprecationWarning,
    stacklevel=2,
)


class _Alias(MetaPathFinder, Loader):
    """Imports ``baselines.X`` as ``mqteach.baselines.X`` (the same module object)."""

    def find_spec(self, fullname, path=None, target=None):
        if not fullname.startswith(__name__ + "."):
            return None
        if find_spec(_target.__name__ + fullname[len(__name__) :]) is None:
            return None  # then the usual "No module named 'baselines.x'"
        return spec_from_loader(fullname, self)

    def create_module(self, spec):
        module = import_module(_target.__name__ + spec.name[len(__name__) :])
        spec.loader_state = module.__spec__
        return module

    def exec_module(self, module):
        # Already executed under its real name; the import system has just set
        # __spec__ to the alias's: give the module back its own.
        module.__spec__ = module.__spec__.loader_state


sys.meta_path.insert(0, _Alias())
