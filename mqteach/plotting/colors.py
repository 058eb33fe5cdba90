"""One colour per method everywhere, and the map's fixed colours."""

from __future__ import annotations

import zlib

STRATEGY_COLORS = {
    "epsilon-greedy": "#1f77b4",  # blue
    "adaptive-epsilon": "#ff7f0e",  # orange
    "softmax": "#2ca02c",  # green
    "roulette": "#d62728",  # red
    "optimal": "#000000",  # black: the exact answer
    "A*": "#9467bd",  # purple
    "OMPL": "#8c564b",  # brown
    "replanning A*": "#e377c2",  # pink
    "learned": "#17becf",  # cyan
    "linear-q": "#bcbd22",  # olive: linear function approximation (notebook 07)
}
# Labels that name no strategy get one of these, chosen from the label's checksum
# so that a label keeps its colour across figures and sessions.
_EXTRA_COLORS = ("#7f7f7f", "#008080", "#800000", "#000075", "#f032e6", "#808000")
START_COLOR = "#2ca02c"
GOAL_COLOR = "#d4a017"
OBSTACLE_COLOR = "#222222"
WRONG_COLOR = "#d62728"
ARROW_COLOR = "#333333"
ARROW_LENGTH = 0.6  # in cells


def color_of(label: str) -> str:
    """The colour of a method's label: its entry in :data:`STRATEGY_COLORS`, else
    that of the longest strategy name the label starts with (case-insensitive),
    else a fixed colour derived from the label."""
    if label in STRATEGY_COLORS:
        return STRATEGY_COLORS[label]
    low = str(label).lower()
    matches = [k for k in STRATEGY_COLORS if low.startswith(k.lower())]
    if matches:
        return STRATEGY_COLORS[max(matches, key=len)]
    return _EXTRA_COLORS[zlib.crc32(str(label).encode()) % len(_EXTRA_COLORS)]


def colors_for(labels) -> dict[str, str]:
    """:func:`color_of` for several labels at once, kept apart: a label that is not
    itself a strategy name and would share a colour already used in this call gets
    the next free extra colour (in the order given). So "optimal, w = 0" keeps
    black and "optimal, w = 0.5" after it gets its own colour."""
    out: dict[str, str] = {}
    used = set()
    for label in labels:
        color = color_of(label)
        if label not in STRATEGY_COLORS and color in used:
            free = [c for c in _EXTRA_COLORS if c not in used]
            if free:
                start = _EXTRA_COLORS.index(color) if color in _EXTRA_COLORS else 0
                color = min(
                    free, key=lambda c: (_EXTRA_COLORS.index(c) - start) % len(_EXTRA_COLORS)
                )
        out[label] = color
        used.add(color)
    return out
