"""A student's set-up, built as `make lab` builds it, in a fresh virtual environment from a
clean copy of the sources: the package and its runtime dependencies, none of the
developer tools, no warning, within the size budget, and JupyterLab answers HTTP."""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest
from test_package import _source_files

ROOT = Path(__file__).resolve().parents[1]
DEVELOPER_TOOLS = [
    "pytest",
    "pytest-xdist",
    "hypothesis",
    "ruff",
    "playwright",
    "otter-grader",
    "sphinx",
    "myst-nb",
    "furo",
    "voila",
]
STUDENT_NEEDS = ["mqteach", "jupyterlab", "ipywidgets", "numpy", "matplotlib", "numba"]
SIZE_BUDGET_MB = 700  # README, "Installing": the student's .venv with uv


def _clean_env() -> dict[str, str]:
    """The environment without this test run's own path settings (a student has none)."""
    return {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}


@pytest.fixture(scope="module")
def student_venv(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("student")
    src = tmp / "src"
    for name in _source_files():
        (src / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / name, src / name)
    venv = tmp / "venv"
    # The Makefile's student target, as `make lab` runs it before starting JupyterLab.
    done = subprocess.run(
        ["make", f"VENV={venv}", f"PYTHON={sys.executable}", f"{venv}/.lab-stamp"],
        cwd=src,
        env=_clean_env(),
        capture_output=True,
        text=True,
        timeout=900,
    )
    log = done.stdout + done.stderr
    if done.returncode != 0 and "Could not" in log and "uv unavailable" in log:
        pytest.skip(f"no package index reachable: {log[-400:]}")
    assert done.returncode == 0, log[-2000:]
    return venv, src, log


def _installed(venv: Path) -> dict[str, str]:
    code = (
        "import importlib.metadata as m, json\n"
        "print(json.dumps({d.metadata['Name'].lower().replace('_', '-'): d.version"
        " for d in m.distributions()}))"
    )
    out = subprocess.run(
        [str(venv / "bin" / "python"), "-c", code],
        capture_output=True,
        text=True,
        check=True,
        env=_clean_env(),
    )
    return json.loads(out.stdout)


@pytest.mark.slow
@pytest.mark.xdist_group("student_setup")
def test_the_student_set_up_has_no_developer_tool(student_venv):
    venv, _, log = student_venv
    installed = _installed(venv)
    assert not [t for t in DEVELOPER_TOOLS if t in installed], sorted(installed)
    assert all(n in installed for n in STUDENT_NEEDS), sorted(set(STUDENT_NEEDS) - set(installed))
    assert "uv" not in installed, "make lab leaves uv out of the student's venv"
    # a regular install, not an editable one pointing at the clone
    where = subprocess.run(
        [str(venv / "bin" / "python"), "-c", "import mqteach; print(mqteach.__file__)"],
        capture_output=True,
        text=True,
        check=True,
        cwd=venv,
        env=_clean_env(),
    ).stdout.strip()
    assert Path(where).is_relative_to(venv), where
    # no banner: neither setuptools' `!!` blocks nor any warning
    assert "!!" not in log and "warning" not in log.lower(), log[-2000:]


@pytest.mark.slow
@pytest.mark.xdist_group("student_setup")
def test_the_student_set_up_fits_its_size_budget(student_venv):
    venv, _, log = student_venv
    if "with uv" not in log:
        pytest.skip("installed with the pip fallback (its .venv is larger: README, Installing)")
    size = sum(f.stat().st_size for f in venv.rglob("*") if f.is_file() and not f.is_symlink())
    assert size / 2**20 <= SIZE_BUDGET_MB, f"the student's venv is {size / 2**20:.0f} MB"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.slow
@pytest.mark.xdist_group("student_setup")
def test_jupyterlab_starts_and_answers_in_the_student_set_up(student_venv):
    venv, src, _ = student_venv
    port = _free_port()
    cmd = [
        str(venv / "bin" / "jupyter"),
        "lab",
        "--no-browser",
        f"--port={port}",
        "--ServerApp.token=student-test",
        f"--ServerApp.root_dir={src / 'notebooks'}",
    ]
    if os.getuid() == 0:
        cmd.append("--allow-root")
    env = _clean_env()
    env["JUPYTER_CONFIG_DIR"] = str(venv / "jupyter-config")  # not the user's settings
    server = subprocess.Popen(
        cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
    )
    try:
        deadline, answer = time.monotonic() + 120, None
        while time.monotonic() < deadline and server.poll() is None:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/api", timeout=5) as r:
                    answer = json.loads(r.read())
                break
            except OSError:
                time.sleep(0.5)
        assert answer is not None, f"JupyterLab did not answer: {server.poll()=}"
        assert answer["version"].split(".")[0].isdigit()
        lab = f"http://127.0.0.1:{port}/lab?token=student-test"
        with urllib.request.urlopen(lab, timeout=30) as r:
            assert r.status == 200 and b"JupyterLab" in r.read()
    finally:
        server.terminate()
        try:
            server.wait(timeout=30)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait()


def test_make_lab_installs_the_package_without_extras_and_make_test_with_dev():
    def dry(target: str) -> str:
        done = subprocess.run(
            ["make", "-n", "-B", target, "VENV=/nonexistent/v"],
            cwd=ROOT,
            capture_output=True,
            text=True,
        )
        return done.stdout

    lab, test = dry("/nonexistent/v/.lab-stamp"), dry("/nonexistent/v/.dev-stamp")
    assert "uv pip install --quiet --python /nonexistent/v/bin/python ." in lab
    assert "pip install --quiet ." in lab and "[dev]" not in lab
    assert "mqteach needs Python >= 3.10" in lab and "python3-venv" in lab
    # the developer's venv is byte-compiled (Makefile: every test kernel reads bytecode)
    dev = 'uv pip install --quiet --compile-bytecode --python /nonexistent/v/bin/python -e ".[dev]"'
    assert dev in test and "--compile-bytecode" not in lab
    assert '-m pip install --quiet -e ".[dev]"' in test
