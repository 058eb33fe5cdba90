"""Every notebook runs top to bottom in a fresh kernel; committed notebooks hold no outputs.

Whether the exercises are really graded is tests/test_grading.py's business (hidden
tests, fresh kernels, the CSV). Here: the in-notebook checks of a generated student
notebook run (each prints a verdict, none raises) and do not already pass, and a
generated notebook has its source in instructor/ (notebooks/ is never edited by hand).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import pytest
from _nbrun import ROOT, check_reports, execute

NOTEBOOKS = sorted(  # not grader.export()'s NN_name-submission.ipynb, should one be there
    p for p in (ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb") if not p.stem.endswith("-submission")
)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_committed_stripped(path):
    nb = json.loads(path.read_text())
    for i, cell in enumerate(nb["cells"]):
        if cell["cell_type"] == "code":
            assert cell.get("outputs") == [], f"{path.name} cell {i} has stored outputs"
            assert cell.get("execution_count") is None, (
                f"{path.name} cell {i} has an execution count"
            )


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_generated_notebooks_have_a_source(path):
    meta = json.loads(path.read_text()).get("metadata", {})
    if "otter" in meta:
        assert (ROOT / "instructor" / path.name).exists(), (
            f"{path.name} is generated: edit instructor/{path.name} and run `make assign`"
        )


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_runs(path):
    nb = execute(path)
    reports = check_reports(nb)
    tests = nb.metadata.get("otter", {}).get("tests", {})
    questions = [q for q, t in tests.items() if t["suites"][0]["cases"]]
    assert sorted(reports) == sorted(questions), "every question with tests needs one check cell"
    for q, text in reports.items():
        assert f"{q} results" in text and "ERROR" not in text, f"{q}'s check said: {text!r}"
    if reports:
        assert not all("All test cases passed" in t for t in reports.values()), (
            "the student version already passes every check"
        )


def test_a_test_kernel_and_its_children_end_with_the_run():
    """nbclient shuts down only kernels whose manager it made: every test kernel lived until
    pytest's worker ended, and the two joblib workers of 06 and 07 (190 MB each) another
    5 minutes after it. ``_nbrun.run`` ends the kernel's process group when the run ends."""
    import nbformat
    from _nbrun import run

    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_code_cell(
            "import os, subprocess\nchild = subprocess.Popen(['sleep', '300'])\n"
            "print(os.getpid(), child.pid)"
        )
    ]
    run(nb, ROOT / "notebooks", timeout=120)
    pids = [int(p) for p in nb.cells[0].outputs[0]["text"].split()]
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and any(_alive(p) for p in pids):
        time.sleep(0.05)
    assert not any(_alive(p) for p in pids), pids


def _alive(pid: int) -> bool:
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    return "State:\tZ" not in status  # a zombie has ended


def test_every_test_kernel_talks_over_unix_sockets():
    """Kernels started side by side by ``pytest -n 2`` over TCP can pick the same port
    (a CI run failed on "Address already in use"): every test runs one through
    ``_nbrun.run``, whose kernel uses ``transport="ipc"``."""
    import nbformat
    from _nbrun import run

    others = [
        p.name
        for p in (ROOT / "tests").glob("*.py")
        if p.name != "_nbrun.py" and "Notebook" + "Client(" in p.read_text()
    ]
    assert others == [], f"start kernels with _nbrun.run, not NotebookClient: {others}"
    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_code_cell(
            "import json, os\nfrom ipykernel.connect import get_connection_info\n"
            "info = json.loads(get_connection_info())\nprint(info['transport'], os.getcwd())"
        )
    ]
    run(nb, ROOT / "notebooks", timeout=120)
    assert nb.cells[0].outputs[0]["text"].split() == ["ipc", str(ROOT / "notebooks")]
