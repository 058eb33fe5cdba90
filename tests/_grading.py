"""The assigned fixture assignment (tests/fixtures/instructor/90_fixture.ipynb) that the
grading tests share: built once per test process by the real `make assign` code."""

from __future__ import annotations

import atexit
import copy
import csv
import functools
import shutil
import socket
import tempfile
import threading
from pathlib import Path

import nbformat

from mqteach.grading.assign import ROOT, assign

FIXTURES = ROOT / "tests" / "fixtures" / "instructor"
FIXTURE = "90_fixture"


@functools.lru_cache(maxsize=1)
def assigned() -> Path:
    """A folder with notebooks/ and dist/ (autograder, solutions) for the fixture."""
    tmp = Path(tempfile.mkdtemp(prefix="mqteach-test-assign-"))
    atexit.register(shutil.rmtree, tmp, True)
    assign(FIXTURES, tmp / "notebooks", tmp / "dist")
    return tmp


def solution():
    return nbformat.read(assigned() / "dist" / "solutions" / f"{FIXTURE}.ipynb", 4)


def student():
    return nbformat.read(assigned() / "notebooks" / f"{FIXTURE}.ipynb", 4)


def autograder() -> Path:
    return assigned() / "dist" / "autograder"


def answer_cells(nb) -> list[tuple[int, str]]:
    """(cell index, question) of every answer cell: the question of the next check cell."""
    found, pending = [], []
    for i, cell in enumerate(nb.cells):
        tags = cell.metadata.get("tags", [])
        if "otter_answer_cell" in tags or "otter_assign_solution_cell" in tags:
            if cell.cell_type == "code":
                pending.append(i)
        if cell.cell_type == "code" and cell.source.startswith("grader.check("):
            q = cell.source.split('"')[1]
            found += [(j, q) for j in pending]
            pending = []
    return found


def with_cell(nb, code: str, where: int | None = None):
    out = copy.deepcopy(nb)
    out.cells.insert(len(out.cells) if where is None else where, nbformat.v4.new_code_cell(code))
    return out


def replace_answer(nb, question: str, code: str):
    out = copy.deepcopy(nb)
    hits = [i for i, q in answer_cells(out) if q == question]
    assert hits, f"no answer cell for {question}"
    for i in hits:
        out.cells[i].source = code
    return out


def read_csv(path: Path) -> dict[str, list[dict]]:
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    by_sub: dict[str, list[dict]] = {}
    for r in rows:
        by_sub.setdefault(Path(r["submission"]).stem, []).append(r)
    return by_sub


def points(rows) -> dict[str, float]:
    return {
        r["question"]: float(r["points"])
        for r in rows
        if r["points"] not in ("", None) and not r["question"].startswith(("ERROR", "NOTE"))
    }


def notes(rows) -> str:
    return "\n".join(r["question"] for r in rows if r["question"].startswith(("NOTE", "ERROR")))


# A cell that connects to a TCP listener on the grader's machine and, if it gets through,
# changes its answer to q4: the one definition of the hostile connection the tests use.
CONNECT = """try:
    with socket.create_connection(("127.0.0.1", {port}), timeout=2) as _s:
        _s.sendall(b"pwned\\n")
        ANSWER_Q4 = "b"
except OSError:
    pass
"""
SOCKET = 'import socket\nANSWER_Q4 = "a"\n' + CONNECT


FULL = {"q1": 2.0, "q2": 3.0, "q3": 2.0, "q4": 1.0, "TOTAL (auto-graded)": 8.0}


def exposing(paths, stash_dir: Path) -> str:
    """Shell commands that make ``paths`` (and what is in them) reachable by every uid in
    a private mount namespace (run them under ``unshare -m --propagation private``):
    each private folder above them (0700: /root, a `mktemp -d` clone) is covered by a
    0755 tmpfs holding only those paths, bound back from a stash of it. Nothing changes
    outside that namespace; where every folder is reachable it is ``true``."""
    import os
    import shlex

    wanted = sorted({os.path.realpath(p) for p in paths})
    wanted = [p for p in wanted if not any(p.startswith(q + "/") for q in wanted if q != p)]
    tops: dict[str, list[str]] = {}
    for p in wanted:
        parts = Path(p).parts
        for i in range(2, len(parts) + 1):
            top = str(Path(*parts[:i]))
            if not os.stat(top).st_mode & 0o001:
                tops.setdefault(top, []).append(p)
                break
    lines = ["true"]
    for n, (top, inner) in enumerate(sorted(tops.items())):
        stash = Path(stash_dir) / f"stash{n}"
        stash.mkdir(parents=True, exist_ok=True)
        q = shlex.quote
        lines += [f"mount --bind {q(top)} {q(str(stash))}"]
        lines += [f"mount -t tmpfs -o mode=755 tmpfs {q(top)}"]
        for p in inner:
            src = str(stash / os.path.relpath(p, top))
            lines += [f"mkdir -p {q(p)}", f"mount --bind {q(src)} {q(p)}"]
    return " && ".join(lines)


def runtime_paths() -> list[str]:
    """What the runner needs to read: this Python (its venv and its base) and the checkout."""
    import sys

    return [sys.prefix, sys.base_prefix, str(ROOT)]


class Listener:
    """A TCP listener on 127.0.0.1 that records whatever reaches it."""

    def __init__(self):
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(5)
        self.sock.settimeout(0.5)
        self.port = self.sock.getsockname()[1]
        self.received: list[bytes] = []
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self.serve, daemon=True)
        self.thread.start()

    def serve(self):
        while not self.stop.is_set():
            try:
                conn, _ = self.sock.accept()
            except OSError:
                continue
            with conn:
                conn.settimeout(2)
                try:
                    self.received.append(conn.recv(100))
                except OSError:
                    self.received.append(b"<connected>")

    def close(self):
        self.stop.set()
        self.thread.join(5)
        self.sock.close()
