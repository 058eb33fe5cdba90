"""The sandbox holds per job on any machine (issue 26): memory bounded whole (memfd
included) by a control group of the job's own, processes capped per job rather than per
shared uid, two graders side by side giving the CSVs each gives alone, no network in the
dropped-uid mode (seccomp), a HOME of the job's own in every mode, and a runner that
cannot set up stopping the grader (with its traceback), never scored as the student's.
"""

from __future__ import annotations

import errno
import glob
import json
import os
import shlex
import subprocess
import sys
import textwrap
from pathlib import Path

import nbformat
import pytest
from _grading import FIXTURE, Listener, autograder, exposing, runtime_paths, solution, with_cell

from mqteach.grading import cgroups
from mqteach.grading.assignment import load_assignment
from mqteach.grading.grade import grade
from mqteach.grading.judge import judge
from mqteach.grading.limits import UIDS, Limits, take_uid
from mqteach.grading.sandbox import Bubblewrap, Dropped, NoSandbox, SetupError, find

pytestmark = [pytest.mark.xdist_group("grading")]
ROOT_ONLY = pytest.mark.skipif(os.geteuid() != 0, reason="dropping to another uid needs root")
MB = 2**20


def _python_c(box, code: str, limits: Limits | None = None):
    return box.run({}, ["-c", textwrap.dedent(code)], limits or Limits(wall=120.0, cpu=120))


# ----- memory: a control group per job ---------------------------------------------------

MEMFD = """
import os
held = 0
for i in range(6):
    fd = os.memfd_create(f"m{i}")
    for _ in range(250):
        os.write(fd, b"x" * 2**20)
    held += 250
    print(held, flush=True)
"""


@pytest.mark.skipif(cgroups.available().version is None, reason=cgroups.available().reason)
def test_memfd_past_memory_is_stopped_and_the_jobs_groups_are_removed():
    """RLIMIT_AS does not count memfd pages: six of 250 MB under --memory 0.5 grew the
    host's shared memory to 1.5 GB. The job's memory group stops it at 512 MB."""
    box = find()
    assert box is not None
    found = cgroups.available()
    run = _python_c(box, MEMFD, Limits(memory=512 * MB, wall=120.0, cpu=120))
    held = [int(x) for x in run.stdout.split()]
    assert held and max(held) <= 500, (held, run.stderr)  # 250 MB twice fit, never three
    assert run.returncode != 0  # the kernel's OOM killer ended it
    ours = f"mqteach-{os.getpid()}-"
    left = [p for d in found.parents.values() for p in glob.glob(str(d / f"{ours}*"))]
    assert left == []


@pytest.mark.skipif(cgroups.available().version is None, reason=cgroups.available().reason)
def test_a_killed_graders_empty_groups_are_removed_and_no_other_group_is(tmp_path):
    """A grader killed before its clean-up leaves its job groups behind; the next grader
    removes the empty ones of PIDs that have ended, and neither a running grader's group
    nor a group with a process in it."""
    found = cgroups.available()
    ended = subprocess.Popen(["true"])
    ended.wait()
    parent = found.parents["pids"]
    stale, live, busy = (
        parent / f"mqteach-{ended.pid}-0",
        parent / f"mqteach-{os.getpid()}-999",
        parent / f"mqteach-{ended.pid}-1",
    )
    sleeper = None
    try:
        for d in (stale, live, busy):
            d.mkdir()
        sleeper = subprocess.Popen(["sleep", "60"])
        (busy / "cgroup.procs").write_text(str(sleeper.pid))
        removed = cgroups.sweep(found)
        assert stale in removed and not stale.exists()
        assert live.exists() and busy.exists() and live not in removed and busy not in removed
    finally:
        if sleeper is not None:
            sleeper.kill()
            sleeper.wait()
        cgroups.Groups(1, [stale, live, busy]).remove()


def _fake_v2(tmp_path, controllers="cpu memory pids", control=""):
    """A folder laid out as a cgroup v2 root (the files the grader reads and writes)."""
    tmp_path.mkdir(exist_ok=True)
    (tmp_path / "cgroup.controllers").write_text(controllers + "\n")
    (tmp_path / "cgroup.subtree_control").write_text(control)
    (tmp_path / "cgroup.procs").write_text(f"1\n{os.getpid()}\n")
    return tmp_path


def test_cgroup_v2_limits_are_written_where_the_kernel_reads_them(tmp_path, monkeypatch):
    """This machine has cgroup v1 (memory and pids are bound to v1; its v2 mount offers
    hugetlb only), so the kernel side of v2 is not exercised here: the file protocol is,
    on a folder laid out as a v2 root. The controllers are enabled for the children once,
    memory.max / memory.swap.max / pids.max are a job's own, and a root whose processes
    make the kernel refuse the subtree_control write (EBUSY) first gets this process
    moved to a leaf of its own."""
    monkeypatch.setattr(cgroups.Path, "read_text", _proc_self_cgroup_v2(cgroups.Path.read_text))
    real_rmdir = cgroups.Path.rmdir

    def rmdir(self):  # in cgroupfs a group's interface files go with it
        if tmp_path in self.parents:
            for f in self.iterdir():
                if f.is_file():
                    f.unlink()
        real_rmdir(self)

    monkeypatch.setattr(cgroups.Path, "rmdir", rmdir)
    root = _fake_v2(tmp_path)
    found = cgroups.available.__wrapped__(root)
    assert found.version == 2 and found.parents == {"memory": root, "pids": root}
    assert found.describe() == "a control group per job (cgroup v2: memory and pids)"
    assert (root / "cgroup.subtree_control").read_text() == "+memory +pids"
    groups = cgroups.create(found, memory=300 * MB, processes=48)
    (job,) = groups.dirs
    assert job.parent == root and job.name.startswith(f"mqteach-{os.getpid()}-")
    assert (job / "memory.max").read_text() == str(300 * MB)
    assert (job / "pids.max").read_text() == "48"
    cmd = groups.enter(["python", "-c", "pass"])
    assert cmd[:3] == ["/bin/sh", "-c", cmd[2]] and cmd[4:] == [
        str(job / "cgroup.procs"),
        "--",
        "python",
        "-c",
        "pass",
    ]
    groups.remove()
    assert not job.exists()

    # processes in the root: the kernel refuses the write until this process has moved
    busy = _fake_v2(tmp_path / "busy")
    refusals = []
    real_write = cgroups.Path.write_text

    def write_text(self, data, *args, **kwargs):
        if self.name == "cgroup.subtree_control" and not refusals:
            refusals.append(self)
            raise OSError(errno.EBUSY, "Device or resource busy")
        return real_write(self, data, *args, **kwargs)

    monkeypatch.setattr(cgroups.Path, "write_text", write_text)
    found = cgroups.available.__wrapped__(busy)
    assert found.version == 2 and refusals == [busy / "cgroup.subtree_control"]
    leaf = busy / f"mqteach-grader-{os.getpid()}"
    assert (leaf / "cgroup.procs").read_text() == str(os.getpid())

    # a root that does not offer both controllers: no groups, and the reason says why
    bare = _fake_v2(tmp_path / "bare", controllers="cpu hugetlb")
    found = cgroups.available.__wrapped__(bare)
    assert found.version is None
    assert found.reason == f"{bare} offers ['cpu', 'hugetlb'], not memory and pids"
    assert cgroups.create(found, memory=MB, processes=8) is None


def _proc_self_cgroup_v2(read_text):
    """/proc/self/cgroup read as a v2-only machine's: this process in the root group."""

    def patched(self, *args, **kwargs):
        if str(self) == "/proc/self/cgroup":
            return "0::/\n"
        return read_text(self, *args, **kwargs)

    return patched


def test_without_control_groups_the_tmpfs_mounts_are_inside_memory(monkeypatch):
    """Where no control group can be had: tmpfs mounts of a sixteenth of --memory, the
    address space the rest, and the first line says what stays unbounded."""
    monkeypatch.setenv("MQTEACH_CGROUPS", "0")
    cgroups.available.cache_clear()
    try:
        limits = Limits(memory=2 * 2**30)
        inner = limits.without_groups()
        assert inner.tmpfs == 128 * MB and inner.memory == 2 * 2**30 - 3 * 128 * MB
        text = Bubblewrap("/usr/bin/bwrap").describe(limits)
        assert "memory: no control group (MQTEACH_CGROUPS=0)" in text
        assert "1.62 GB of address space a process and tmpfs mounts of 128 MB" in text
        assert "memfd files (up to 256 open x 256 MB)" in text and "not bounded" in text
    finally:
        cgroups.available.cache_clear()


def test_a_job_uid_is_no_accounts_and_held_by_one_job_alone():
    if os.geteuid() != 0:
        pytest.skip("the uid locks live in a root-only folder")
    accounts = {int(line.split(":")[2]) for line in Path("/etc/passwd").read_text().splitlines()}
    first, lock = take_uid()
    try:
        second, lock2 = take_uid()
        os.close(lock2)
        assert first in UIDS and second in UIDS and first != second
        assert first not in accounts and second not in accounts
    finally:
        os.close(lock)


# ----- two graders side by side -----------------------------------------------------------

THREADS = """import threading, time
_threads = [threading.Thread(target=time.sleep, args=(20,), daemon=True) for _ in range(40)]
for _t in _threads:
    _t.start()
time.sleep(15)  # 40 threads held for 15 s: the two graders' jobs overlap
"""
GRADE = """import sys
from pathlib import Path
from mqteach.grading.grade import grade
from mqteach.grading.sandbox import Dropped, find
box = Dropped() if sys.argv[1] == "dropped" else find()
grade([Path(sys.argv[2])], Path(sys.argv[3]), Path(sys.argv[4]), 120.0, sandbox=box,
      progress=False)
"""


def _modes():
    modes = ["bubblewrap"]
    if os.geteuid() == 0:
        modes.append("dropped")
    return modes


@pytest.mark.slow
@pytest.mark.parametrize("mode", _modes())
def test_two_graders_side_by_side_give_the_csvs_each_gives_alone(tmp_path, mode):
    """Each job has a uid (and groups) of its own: 40 threads a job fit its limit of 64
    whatever the other grader runs, and neither's clean-up kills the other's runner
    (uid 65534 for every job made one fail: 80 threads, or "killed (SIGKILL...)")."""
    sub = tmp_path / f"{FIXTURE}__threads.ipynb"
    nbformat.write(with_cell(solution(), THREADS, where=1), sub)
    expose = exposing(runtime_paths(), tmp_path / "stash") if mode == "dropped" else "true"

    def start(out: Path) -> subprocess.Popen:
        argv = [sys.executable, "-c", GRADE, mode, str(sub), str(out), str(autograder())]
        script = f"{expose} && exec {shlex.join(argv)}"
        return subprocess.Popen(
            ["unshare", "-m", "--propagation", "private", "bash", "-c", script]
            if mode == "dropped"
            else argv,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )

    alone = start(tmp_path / "alone.csv")
    assert alone.wait(600) == 0, alone.communicate()[1]
    pair = [start(tmp_path / f"side{i}.csv") for i in (1, 2)]
    for p in pair:
        assert p.wait(600) == 0, p.communicate()[1]
    want = (tmp_path / "alone.csv").read_text()
    assert ",TOTAL (auto-graded),8,8" in want and "the notebook's cell" not in want, want
    assert (tmp_path / "side1.csv").read_text() == want
    assert (tmp_path / "side2.csv").read_text() == want


# ----- no network in the dropped-uid mode -------------------------------------------------

SOCKETS = """
import errno, socket, subprocess, sys
from mqteach.grading.seccomp import deny_sockets
port = int(sys.argv[1])
deny_sockets()
out = {}
try:
    socket.create_connection(("127.0.0.1", port), timeout=2).sendall(b"through")
    out["tcp"] = "connected"
except OSError as err:
    out["tcp"] = err.errno
try:
    socket.socket(socket.AF_INET6, socket.SOCK_DGRAM)
    out["udp6"] = "made"
except OSError as err:
    out["udp6"] = err.errno
a, b = socket.socketpair()
a.sendall(b"x")
out["pair"] = b.recv(1).decode()
child = "import socket\\ntry:\\n socket.socket(); print('made')\\nexcept OSError as e: print(e.errno)"
out["child"] = subprocess.run([sys.executable, "-c", child], capture_output=True,
                              text=True).stdout.strip()
print(__import__("json").dumps(out))
"""


def test_the_seccomp_filter_refuses_every_socket_but_af_unix_in_children_too():
    listener = Listener()
    try:
        proc = subprocess.run(
            [sys.executable, "-c", SOCKETS, str(listener.port)],
            capture_output=True,
            text=True,
            timeout=120,
        )
    finally:
        listener.close()
    assert proc.returncode == 0, proc.stderr
    got = json.loads(proc.stdout)
    eacces = errno.EACCES
    assert got == {"tcp": eacces, "udp6": eacces, "pair": "x", "child": str(eacces)}
    assert listener.received == []


# ----- a HOME of the job's own, on the oldest Python too ---------------------------------

HOME = """
import os, pathlib
home = pathlib.Path("~").expanduser()  # Python 3.10 raises here without a HOME
(home / "x.txt").write_text("written")
print(home, os.getuid())
"""


def _oldest_python() -> str | None:
    found = sorted(glob.glob("/root/.pyenv/versions/3.10*/bin/python3.10"))
    return found[0] if found else None


@pytest.mark.parametrize("python", [sys.executable, _oldest_python()], ids=["this", "oldest"])
def test_the_runner_has_a_writable_home_of_its_own_in_every_mode(tmp_path, python):
    """A uid with no account has no home: its HOME is a folder of the job's, in every mode."""
    if python is None:
        pytest.skip("no Python 3.10 here (pyenv)")
    runs = {"none": _python_c(NoSandbox(python), HOME)}
    box = find(python)
    if box is not None:
        runs["bubblewrap"] = _python_c(box, HOME)
    if os.geteuid() == 0:  # the dropped-uid mode, with what it needs made readable
        code = (
            "import sys, json\nfrom mqteach.grading.sandbox import Dropped, Limits\n"
            f"r = Dropped({python!r}).run({{}}, ['-c', {HOME!r}], Limits(wall=120.0))\n"
            "print(json.dumps([r.returncode, r.stdout.decode(), r.stderr.decode()]))"
        )
        paths = runtime_paths() + [str(Path(python).resolve().parents[1])]
        script = f"{exposing(paths, tmp_path / 'stash')} && exec {shlex.join([sys.executable, '-c', code])}"
        proc = subprocess.run(
            ["unshare", "-m", "--propagation", "private", "bash", "-c", script],
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert proc.returncode == 0, proc.stderr
        code_, out, err = json.loads(proc.stdout)
        assert code_ == 0, err
        home, uid = out.split()
        assert home.startswith("/tmp") and home.endswith("/home") and int(uid) in UIDS
        assert not Path(home).exists()  # the job's folder went with it
    for mode, run in runs.items():
        assert run.returncode == 0, (mode, run.stderr.decode())
        home = run.stdout.decode().split()[0]
        assert Path(home).is_absolute(), mode


# ----- a runner that cannot set up is the grader's fault -----------------------------------


class BrokenIPython(NoSandbox):
    """A sandbox whose IPython fails to import (as parso's home lookup did on 3.10)."""

    def __init__(self, shadow: Path):
        super().__init__()
        self.shadow = shadow

    def host_env(self, cwd):
        env = super().host_env(cwd)
        env["PYTHONPATH"] = f"{self.shadow}{os.pathsep}{env['PYTHONPATH']}"
        return env


def test_a_runner_that_cannot_set_up_stops_the_grader_with_its_traceback(tmp_path):
    shadow = tmp_path / "shadow"
    (shadow / "IPython").mkdir(parents=True)
    (shadow / "IPython" / "__init__.py").write_text(
        "raise RuntimeError('Could not determine home directory.')\n"
    )
    box = BrokenIPython(shadow)
    sub = tmp_path / f"{FIXTURE}.ipynb"
    nbformat.write(solution(), sub)
    out = tmp_path / "grades.csv"
    with pytest.raises(SetupError) as err:
        grade([sub], out, autograder(), 60.0, sandbox=box, progress=False)
    assert "RuntimeError: Could not determine home directory." in str(err.value)
    assert f"cannot run the grader's Python {sys.executable}" in str(err.value)
    assert "--python PATH" in str(err.value)
    assert not out.exists()  # no student's row
    # past the check (a fault that comes later): the grader's error, with the traceback
    assignment = load_assignment(autograder() / f"{FIXTURE}.zip")
    verdict = judge(sub, assignment, box, Limits(wall=60.0, cpu=60))
    assert verdict.error.startswith("the grader failed: its runner stopped before the notebook")
    assert "not of the submission" in verdict.error and "notebook stopped" not in verdict.error
    assert any("RuntimeError: Could not determine home directory." in n for n in verdict.notes)
    assert any("Traceback (most recent call last)" in n for n in verdict.notes)


def test_an_exception_of_the_runner_after_start_reaches_the_judge(tmp_path):
    """runner.main's final os._exit no longer hides a traceback (exit code 1)."""
    nb = tmp_path / "submission.ipynb"
    nbformat.write(solution(), nb)
    request = tmp_path / "request.json"
    request.write_text('{"notebook": "submission.ipynb", "cell_timeout": 60}')  # no "calls"
    proc = subprocess.run(
        [sys.executable, "-m", "mqteach.grading.runner", str(request)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 1
    assert "mqteach runner: failed while running the notebook" in proc.stderr
    assert "KeyError: 'calls'" in proc.stderr
    assert json.loads(proc.stdout.splitlines()[0]) == {"t": "start"}


def test_dropped_names_its_mode():
    text = Dropped().describe(Limits())
    assert "setpriv to a uid of the job's own" in text
    assert "sockets other than AF_UNIX refused by seccomp" in text
