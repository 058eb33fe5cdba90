"""Control groups: one per job, bounding its memory (processes, tmpfs, memfd) and processes.

A process's ``RLIMIT_AS`` counts neither tmpfs pages nor ``memfd_create`` files, and
``RLIMIT_NPROC`` counts a uid's processes machine-wide; a control group counts the whole
job, whatever its uid, as isolate (CMS) and Docker do. :func:`available` finds what this
machine offers, once a process:

- cgroup v1 (``/sys/fs/cgroup/memory`` and ``/sys/fs/cgroup/pids``, writable by root): a
  job's groups are made under this process's own group of each hierarchy (so a limit
  the grader runs under holds its jobs too), ``memory.limit_in_bytes`` (and
  ``memory.memsw.limit_in_bytes``: no swap past it) and ``pids.max``;
- cgroup v2 (one hierarchy, ``cgroup.controllers`` at its root): under this process's
  own group when it may write there (root, or a subtree delegated to the user by
  systemd: ``systemd-run --user --scope -p Delegate=yes``), ``memory.max``,
  ``memory.swap.max`` = 0 and ``pids.max``. A v2 group with processes cannot enable
  controllers for its children, so the grader first moves itself into a leaf
  ``mqteach-grader-PID`` of it.

Otherwise :attr:`Available.reason` says why not (``mqteach grade`` prints it). A job's
process enters its groups before it executes anything else (:meth:`Groups.enter`: a
``sh`` that writes its pid, then ``exec``), :meth:`Groups.kill` ends every process in
them and :meth:`Groups.remove` deletes them.
"""

from __future__ import annotations

import functools
import itertools
import os
import signal
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path("/sys/fs/cgroup")
_names = itertools.count()


@dataclass
class Available:
    """What control groups this process can make for its jobs (:func:`available`)."""

    version: int | None  # 1, 2, or None (none usable)
    parents: dict[str, Path] = field(default_factory=dict)  # controller -> parent folder
    reason: str = ""

    def describe(self) -> str:
        if self.version is None:
            return f"no control group ({self.reason})"
        return f"a control group per job (cgroup v{self.version}: memory and pids)"


@dataclass
class Groups:
    """The control groups of one job (one folder per hierarchy; one on v2)."""

    version: int
    dirs: list[Path]

    def enter(self, cmd: list[str]) -> list[str]:
        """``cmd`` run from inside the groups (its pid written to each, then ``exec``)."""
        script = 'for f in "$@"; do [ "$f" = -- ] && break; echo $$ > "$f" || exit 125; done; '
        script += 'while [ "$1" != -- ]; do shift; done; shift; exec "$@"'
        procs = [str(d / "cgroup.procs") for d in self.dirs]
        return ["/bin/sh", "-c", script, "sh", *procs, "--", *cmd]

    def pids(self) -> set[int]:
        found: set[int] = set()
        for d in self.dirs:
            try:
                found |= {int(x) for x in (d / "cgroup.procs").read_text().split()}
            except (OSError, ValueError):
                pass
        return found

    def kill(self) -> None:
        """SIGKILL every process in the groups, until none is left (a few rounds at most)."""
        if self.version == 2 and (self.dirs[0] / "cgroup.kill").exists():
            try:
                (self.dirs[0] / "cgroup.kill").write_text("1")
            except OSError:
                pass
        for _ in range(50):
            pids = self.pids()
            if not pids:
                return
            for pid in pids:
                try:
                    os.kill(pid, signal.SIGKILL)
                except (ProcessLookupError, PermissionError):
                    pass
            time.sleep(0.01)

    def remove(self) -> None:
        """Delete the groups (after :meth:`kill`; a dying process may take a moment)."""
        for d in self.dirs:
            for attempt in range(100):
                try:
                    d.rmdir()
                    break
                except FileNotFoundError:
                    break
                except OSError:
                    if attempt % 10 == 9:
                        self.kill()
                    time.sleep(0.02)

    def peak_memory(self) -> int | None:
        """The most memory the job held (bytes), where the hierarchy keeps it."""
        for d in self.dirs:
            for name in ("memory.max_usage_in_bytes", "memory.peak"):
                try:
                    return int((d / name).read_text().split()[0])
                except (OSError, ValueError, IndexError):
                    continue
        return None


def _own(root: Path, controller: str | None) -> Path:
    """This process's group in the hierarchy of ``controller`` (None: the v2 one)."""
    try:
        lines = Path("/proc/self/cgroup").read_text().splitlines()
    except OSError:
        return root
    for line in lines:
        _, names, path = line.split(":", 2)
        if (controller is None and names == "") or controller in names.split(","):
            own = root / path.lstrip("/")
            return own if own.is_dir() else root
    return root


def _try(parent: Path, files: dict[str, str]) -> None:
    """Make a probe group under ``parent``, write ``files`` in it, remove it (or raise)."""
    probe = parent / f"mqteach-probe-{os.getpid()}-{next(_names)}"
    probe.mkdir()
    try:
        for name, value in files.items():
            (probe / name).write_text(value)
    finally:
        probe.rmdir()


def _v2(root: Path) -> Available:
    own = _own(root, None)
    wanted = {"memory", "pids"}
    offered = set((own / "cgroup.controllers").read_text().split())
    if not wanted <= offered:
        return Available(None, reason=f"{own} offers {sorted(offered)}, not memory and pids")
    control = own / "cgroup.subtree_control"
    if not wanted <= set(control.read_text().split()):
        try:
            control.write_text("+memory +pids")
        except OSError:  # processes in it (EBUSY): this one moves to a leaf first
            leaf = own / f"mqteach-grader-{os.getpid()}"
            leaf.mkdir(exist_ok=True)
            for pid in (own / "cgroup.procs").read_text().split():
                if int(pid) == os.getpid():
                    (leaf / "cgroup.procs").write_text(pid)
            control.write_text("+memory +pids")
    _try(own, {"memory.max": str(2**30), "pids.max": "64"})
    return Available(2, {"memory": own, "pids": own})


def _v1(root: Path) -> Available:
    parents = {c: _own(root / c, c) for c in ("memory", "pids")}
    _try(parents["memory"], {"memory.limit_in_bytes": str(2**30)})
    _try(parents["pids"], {"pids.max": "64"})
    return Available(1, parents)


@functools.cache
def available(root: Path = ROOT) -> Available:
    """What this machine offers (see the module docstring); measured once a process,
    which also removes the empty groups that graders no longer running left (:func:`sweep`)."""
    if os.environ.get("MQTEACH_CGROUPS") == "0":
        return Available(None, reason="MQTEACH_CGROUPS=0")
    try:
        if (root / "cgroup.controllers").exists():
            found = _v2(root)
        elif (root / "memory").is_dir() and (root / "pids").is_dir():
            found = _v1(root)
        else:
            return Available(None, reason=f"neither cgroup v2 nor v1 memory and pids under {root}")
    except OSError as err:
        return Available(None, reason=f"{type(err).__name__}: {err}")
    sweep(found)
    return found


def sweep(found: Available) -> list[Path]:
    """Remove the empty job groups ``mqteach-PID-N`` whose grader PID has ended (one killed
    before its clean-up ran leaves them behind); return them. A group with a process left
    in it, or whose PID runs, is not touched: it may be another grader's job."""
    removed = []
    for parent in set(found.parents.values()):
        for d in parent.glob("mqteach-*-*"):
            pid = d.name.split("-")[1]
            if not pid.isdigit() or _running(int(pid)):
                continue
            try:
                d.rmdir()  # the kernel refuses a group with processes (EBUSY)
            except OSError:
                continue
            removed.append(d)
    return removed


def _running(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def create(found: Available, memory: int, processes: int) -> Groups | None:
    """The groups of a new job with these limits, or None where there are none."""
    if found.version is None:
        return None
    name = f"mqteach-{os.getpid()}-{next(_names)}"
    if found.version == 2:
        d = found.parents["memory"] / name
        d.mkdir()
        groups = Groups(2, [d])
        try:
            (d / "memory.max").write_text(str(memory))
            if (d / "memory.swap.max").exists():
                (d / "memory.swap.max").write_text("0")
            (d / "pids.max").write_text(str(processes))
        except OSError:
            groups.remove()
            raise
        return groups
    mem, pids = found.parents["memory"] / name, found.parents["pids"] / name
    groups = Groups(1, [])
    try:
        mem.mkdir()
        groups.dirs.append(mem)
        (mem / "memory.limit_in_bytes").write_text(str(memory))
        if (mem / "memory.memsw.limit_in_bytes").exists():
            (mem / "memory.memsw.limit_in_bytes").write_text(str(memory))
        pids.mkdir()
        groups.dirs.append(pids)
        (pids / "pids.max").write_text(str(processes))
    except OSError:
        groups.remove()
        raise
    return groups
