"""Objects the runner rebuilds from a judge's plain description (:class:`.spec.Build`).

``BUILDERS[kind](**args)`` returns the object handed to the student's function. A
built object that records how it was used has a ``log()`` method returning plain
values (numbers, lists, arrays); the runner sends that back beside the answer, and the
judge replays or checks it (it never trusts it: the runner is in the sandbox).

The runner imports this module inside the sandbox; the judge never calls a builder.
Add a kind by appending a function and its ``BUILDERS`` entry at the end of the file.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

BUILDERS: dict[str, Callable[..., Any]] = {}


def _rng(seed: int) -> np.random.Generator:
    return np.random.default_rng(int(seed))


def _momdp(P, R, terminal, start, objectives=None):
    from mqteach.momdp import MOMDP

    return MOMDP(
        np.asarray(P, dtype=float),
        np.asarray(R, dtype=float),
        np.asarray(terminal, dtype=bool),
        start if np.ndim(start) == 0 else np.asarray(start, dtype=float),
        objectives=objectives,
    )


BUILDERS["rng"] = _rng
BUILDERS["momdp"] = _momdp


# A map of mqteach.maps by name, as the MOMDP a notebook works on (a case on the
# 20 x 20 default map without sending its (S, A, S) arrays over the wire).
NAMED_MODELS = ("wei_ni_2019", "concave_front")


def _named_model(name: str):
    from mqteach import maps

    if name not in NAMED_MODELS:
        raise ValueError(f"name must be one of {list(NAMED_MODELS)}, got {name!r}")
    model = getattr(maps, name)()
    return model.to_mdp() if hasattr(model, "to_mdp") else model


BUILDERS["named_model"] = _named_model
