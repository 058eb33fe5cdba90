"""A student changes the seed: every notebook runs top to bottom for seeds other than 0
(the value of ``SEED`` in its ``parameters`` cell is overridden, papermill's way: a cell
injected after it), and each kernel's peak memory stays under the budget of docs/speed.md."""

from __future__ import annotations

import json
from pathlib import Path

import nbformat
import pytest
from _nbrun import run

ROOT = Path(__file__).resolve().parents[1]
# 00_index has no randomness (its first task is exact DP); the others seed all from SEED.
# (not the -submission.ipynb files a run's grader.export() writes beside them: git ignores them)
NOTEBOOKS = sorted(
    p for p in (ROOT / "notebooks").glob("0[1-9]_*.ipynb") if not p.stem.endswith("-submission")
)
SEEDS = (3, 8)  # two seeds other than the default 0, both in the promised range 0-9
MEMORY_BUDGET_MB = 600  # docs/speed.md: every notebook's kernel stays below this
MEMORY_MARK = "MQTEACH_PEAK_RSS_MB="
CPU_MARK = "MQTEACH_CPU_S="
END_MARK = "MQTEACH_END_S="  # the wall clock (time.time()) when the last cell ended


def parameters_cell(nb) -> int:
    for i, cell in enumerate(nb.cells):
        if "parameters" in cell.get("metadata", {}).get("tags", []):
            return i
    raise LookupError("no cell tagged 'parameters'")


def run_with(path: Path, stats: dict | None = None, **params):
    """Execute ``path`` in a fresh kernel with ``params`` overriding its parameters cell;
    return the kernel's peak resident memory in MB (``stats``, if given, also receives the
    kernel's CPU seconds, user + system, under "cpu_s", and the wall-clock time
    (``time.time()``) at which the notebook's last cell ended, under "end_s": the
    kernel's shutdown comes after it)."""
    nb = nbformat.read(path, as_version=4)
    i = parameters_cell(nb)
    injected = "\n".join(f"{k} = {v!r}" for k, v in params.items())
    cell = nbformat.v4.new_code_cell(injected)
    cell.metadata["tags"] = ["injected-parameters"]
    nb.cells.insert(i + 1, cell)
    # The kernel's own high-water mark: VmHWM belongs to the process image since its exec
    # (ru_maxrss would include what the forking pytest worker held). macOS has no /proc.
    nb.cells.append(
        nbformat.v4.new_code_cell(
            "import pathlib as _p, resource as _r, sys as _s\n"
            "_st = _p.Path('/proc/self/status')\n"
            "if _st.exists():\n"
            "    _mb = int(next(l for l in _st.read_text().splitlines()"
            " if l.startswith('VmHWM')).split()[1]) / 1024\n"
            "else:\n"
            "    _mb = _r.getrusage(_r.RUSAGE_SELF).ru_maxrss / 2**20\n"
            f"print({MEMORY_MARK!r} + str(_mb))\n"
            "_u = _r.getrusage(_r.RUSAGE_SELF)\n"
            f"print({CPU_MARK!r} + str(_u.ru_utime + _u.ru_stime))\n"
            f"import time as _t; print({END_MARK!r} + repr(_t.time()))"
        )
    )
    run(nb, path.parent)
    for out in nb.cells[-1].get("outputs", []):
        text = out.get("text", "")
        if MEMORY_MARK in text:
            if stats is not None and CPU_MARK in text:
                stats["cpu_s"] = float(text.split(CPU_MARK, 1)[1].split()[0])
            if stats is not None and END_MARK in text:
                stats["end_s"] = float(text.split(END_MARK, 1)[1].split()[0])
            return float(text.split(MEMORY_MARK, 1)[1].split()[0])
    raise AssertionError("the memory probe printed nothing")


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_declares_a_seed_parameter(path):
    nb = nbformat.read(path, as_version=4)
    source = nb.cells[parameters_cell(nb)].source
    assert "SEED = 0" in source, f"{path.name}: the parameters cell must start from SEED = 0"


@pytest.mark.slow
@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_runs_with_another_seed_within_memory(path, seed, record_property):
    peak = run_with(path, SEED=seed)
    record_property("peak_rss_mb", peak)
    print(json.dumps({"notebook": path.stem, "seed": seed, "peak_rss_mb": round(peak)}))
    assert peak < MEMORY_BUDGET_MB, f"{path.stem} seed {seed}: kernel peak {peak:.0f} MB"
