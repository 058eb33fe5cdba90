"""The flat module paths of before the layers: ``mqteach.td`` is ``mqteach.learn.td``.

The library's modules lay side by side (``mqteach/td.py``) until they moved into their
layer (``model/``, ``exact/``, ``learn/``, ``study/``; docs/architecture.md). Every old
path stays importable and gives the SAME module object (``mqteach.td is
mqteach.learn.td``; no copy, no second class): a finder on ``sys.meta_path`` answers
only for the old names, and loads a module only when one of them is imported, so
``import mqteach`` pays for nothing. The paths the notebooks, the README and
``mqteach.__all__`` teach (:data:`TAUGHT`) are aliases for good; the others still work
but warn (DeprecationWarning) and name the new path.

The layers' packages load their modules on first attribute access too
(:func:`lazy_submodules`). This module imports nothing of mqteach (the bottom layer).
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import warnings

LAYER = {  # old flat module (or package) -> the layer it lives in now
    **dict.fromkeys(
        ["actions", "continuous", "drift", "gridworld", "maps", "momdp", "outcomes"], "model"
    ),
    **dict.fromkeys(["reach", "rewards", "sof", "toy_text"], "model"),
    **dict.fromkeys(["dp", "measures", "pareto", "paths"], "exact"),
    **dict.fromkeys(["agent", "config", "gymloop", "kernel", "learner", "schedules"], "learn"),
    **dict.fromkeys(["approx", "features"], "learn"),
    **dict.fromkeys(["selection", "splitmix", "strategies", "td"], "learn"),
    **dict.fromkeys(["claims", "experiment", "metrics", "reproduce", "summary"], "study"),
}
# Old paths the course teaches (notebooks, README, mqteach.__all__): no warning, ever.
TAUGHT = frozenset(
    [
        "agent",
        "approx",
        "claims",
        "config",
        "features",
        "continuous",
        "dp",
        "experiment",
        "kernel",
        "learner",
    ]
    + ["maps", "measures", "metrics", "pareto", "reach", "schedules", "selection", "sof"]
    + ["strategies", "summary", "td", "toy_text"]
)


def new_name(fullname: str) -> str | None:
    """The module's path in the layers (``mqteach.td`` -> ``mqteach.learn.td``,
    ``mqteach.maps.grids`` -> ``mqteach.model.maps.grids``), or None if not an old path."""
    if not fullname.startswith("mqteach."):
        return None
    parts = fullname.split(".")
    layer = LAYER.get(parts[1])
    return None if layer is None else ".".join(["mqteach", layer, *parts[1:]])


def _warn(old: str, new: str) -> None:
    if old.split(".")[1] not in TAUGHT:
        warnings.warn(
            f"{old} moved to {new} (the library's layers, docs/architecture.md); "
            f"import it from there",
            DeprecationWarning,
            stacklevel=3,
        )


class OldPaths(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Imports an old path as the module of its new path (the same object, put in
    ``sys.modules`` under both names)."""

    def find_spec(self, fullname, path=None, target=None):
        if new_name(fullname) is None:
            return None
        return importlib.util.spec_from_loader(fullname, self)

    def create_module(self, spec):
        return None  # a placeholder; exec_module puts the real module in its place

    def exec_module(self, module):
        old = module.__name__
        new = new_name(old)
        _warn(old, new)
        sys.modules[old] = importlib.import_module(new)  # what the import returns


def install() -> None:
    """Put the finder first on ``sys.meta_path`` (once): before the path finder, which
    would otherwise load ``mqteach.maps.grids`` a second time from the new folder."""
    if not any(isinstance(f, OldPaths) for f in sys.meta_path):
        sys.meta_path.insert(0, OldPaths())


def alias_loaded(names) -> None:
    """Register old names of modules already imported, whose old name is taken by
    something else on the package (``mqteach.sof`` is the function ``sof``: importing
    the module through the finder would rebind the package's attribute to the module)."""
    for name in names:
        sys.modules.setdefault(f"mqteach.{name}", sys.modules[new_name(f"mqteach.{name}")])


def lazy_submodules(package: str):
    """A module ``__getattr__`` for a layer's package: ``mqteach.study.metrics`` works
    after ``import mqteach`` alone, loading the module then (as ``mqteach.metrics`` does)."""

    def __getattr__(name):
        if not name.startswith("__") and importlib.util.find_spec(f"{package}.{name}"):
            return importlib.import_module(f"{package}.{name}")
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    return __getattr__
