"""Small timing helpers shared by the benchmarks."""

from __future__ import annotations

import subprocess
import sys
import time


def best_of(fn, repeat: int = 7, number: int = 1) -> float:
    """Best wall time of ``number`` calls of fn, over ``repeat`` tries, in seconds per call."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t0) / number)
    return best


def subprocess_time(code: str, repeat: int = 5) -> float:
    """Best wall time of a fresh ``python -c code``, in seconds."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], check=True)
        best = min(best, time.perf_counter() - t0)
    return best


def row(name: str, value: float, unit: str, target: float | None = None, reference=None) -> str:
    """One printed line: value, its ratio to the target, and to the reference if given."""
    parts = [f"{name:<46} {value:10.4g} {unit}"]
    if target is not None:
        parts.append(
            f"target {target:g} {unit} ({value / target:.2f}x of target: {'OK' if value <= target else 'MISSED'})"
        )
    if reference is not None:
        ref_name, ref_value = reference
        parts.append(f"{ref_value / value:.1f}x faster than {ref_name}")
    return "  ".join(parts)
