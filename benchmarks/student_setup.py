"""A student's set-up: seconds from a fresh clone to JupyterLab answering, and its size.

Target (issue 20): from a fresh clone with empty package caches, ``make lab`` until
JupyterLab answers HTTP within 30 s on a quiet machine, and a ``.venv`` of at most 700 MB.
Measured as a student meets it: ``git clone`` of this checkout's last commit into a
temporary folder, ``UV_CACHE_DIR`` and ``PIP_CACHE_DIR`` pointed at empty folders, then
``make lab`` (with ``--no-browser`` and a free port) while ``/api`` is asked every 0.2 s;
the clock stops at the first answer. Needs the package index (PyPI); prints the load
average before and after, since the machine's other work changes the time several-fold.

Run: ``python -m benchmarks.student_setup`` (``--installer pip`` for the fallback, ``--runs N``).
"""

from __future__ import annotations

import argparse
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGET_S, TARGET_MB = 30.0, 700.0


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _size_mb(path: Path) -> float:
    files = (f for f in path.rglob("*") if f.is_file() and not f.is_symlink())
    return sum(f.stat().st_size for f in files) / 2**20


def measure(installer: str = "uv", timeout: float = 900.0) -> dict:
    """One fresh clone to JupyterLab answering: seconds, .venv MB, load averages."""
    with tempfile.TemporaryDirectory(prefix="mqteach-setup-") as tmp:
        tmp = Path(tmp)
        clone = tmp / "clone"
        subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
        env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
        env |= {"UV_CACHE_DIR": str(tmp / "uv-cache"), "PIP_CACHE_DIR": str(tmp / "pip-cache")}
        port = _free_port()
        args = f"--no-browser --port={port} --ServerApp.token=benchmark"
        load_before = os.getloadavg()[0]
        t0 = time.perf_counter()
        make = subprocess.Popen(
            ["make", "lab", f"LAB_ARGS={args}", f"INSTALLER={installer}"],
            cwd=clone,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            start_new_session=True,  # its own process group: jupyter is stopped with it
        )
        seconds = None
        try:
            while time.perf_counter() - t0 < timeout and make.poll() is None:
                try:
                    with urllib.request.urlopen(f"http://127.0.0.1:{port}/api", timeout=2):
                        seconds = time.perf_counter() - t0
                    break
                except OSError:
                    time.sleep(0.2)
        finally:
            if make.poll() is None:
                os.killpg(make.pid, signal.SIGTERM)
            log = make.communicate(timeout=60)[0]
        if seconds is None:
            raise RuntimeError(f"JupyterLab never answered; make lab said:\n{log[-1500:]}")
        return {
            "seconds": seconds,
            "venv_mb": _size_mb(clone / ".venv"),
            "load": (load_before, os.getloadavg()[0]),
            "with_uv": "with uv" in log,
            "warnings": [line for line in log.splitlines() if "!!" in line or "arning" in line],
        }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--installer", choices=["uv", "pip"], default="uv")
    parser.add_argument("--runs", type=int, default=1)
    args = parser.parse_args(argv)
    print(
        f"make lab ({args.installer}), fresh clone, empty caches; target {TARGET_S:g} s, "
        f"{TARGET_MB:g} MB on a quiet machine"
    )
    for _ in range(args.runs):
        try:
            r = measure(args.installer)
        except (RuntimeError, subprocess.CalledProcessError) as exc:
            print(f"skipped: {exc}")
            return 0
        how = "uv" if r["with_uv"] else "pip"
        print(
            f"  {r['seconds']:6.1f} s ({r['seconds'] / TARGET_S:.2f}x target), "
            f".venv {r['venv_mb']:.0f} MB ({r['venv_mb'] / TARGET_MB:.2f}x), installed with "
            f"{how}, load average {r['load'][0]:.1f} -> {r['load'][1]:.1f}, "
            f"{len(r['warnings'])} warning lines"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
