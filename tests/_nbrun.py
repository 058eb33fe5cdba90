"""Execute a notebook top to bottom in a fresh kernel, in its own folder (as Jupyter
does), and read what its ``grader.check`` cells reported.

Every test that runs a kernel goes through :func:`run`: the kernel talks over Unix
sockets in a folder of its own (``transport="ipc"``), not TCP. With TCP, jupyter_client
picks five free ports and closes them before the kernel binds them, so two kernels
started at once by ``pytest -n 2`` can pick the same port ("Address already in use",
"Kernel died before replying to kernel_info": a CI run lost that way)."""

from __future__ import annotations

import os
import re
import tempfile
from pathlib import Path

import nbformat
from jupyter_client.manager import KernelManager
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parents[1]
CHECK = re.compile(r"""^\s*grader\.check\(\s*["']([^"']+)["']\s*\)\s*$""")


def run(nb, folder: Path, timeout: int = 900, kernel_name: str = "python3", env=None):
    """Run the notebook node ``nb`` in place in a fresh kernel (``kernel_name``, a Jupyter
    kernelspec; ``env``, its environment) with ``folder`` as the working directory; raise
    on the first failing cell; return it executed."""
    with tempfile.TemporaryDirectory(prefix="mqteach-kernel-") as sockets:
        # An absolute socket path: the kernel runs in ``folder``, the client here.
        km = KernelManager(
            kernel_name=kernel_name, transport="ipc", ip=os.path.join(sockets, "kernel")
        )
        resources = {"metadata": {"path": str(folder)}}
        client = NotebookClient(nb, km=km, timeout=timeout, resources=resources)
        try:
            client.execute(**({} if env is None else {"env": env}))
        finally:
            # nbclient shuts down only a kernel whose manager it made itself: this one would
            # live until pytest's worker ended (and its joblib workers after it). now=True
            # kills the kernel's process group: the kernel and every child it started.
            if km.has_kernel:
                km.shutdown_kernel(now=True)
    return nb


def execute(path: Path, timeout: int = 900, kernel_name: str = "python3"):
    """Read the notebook at ``path`` and :func:`run` it in its own folder."""
    return run(nbformat.read(path, as_version=4), Path(path).parent, timeout, kernel_name)


def check_reports(nb) -> dict[str, str]:
    """Question -> the text its ``grader.check("q")`` cell displayed."""
    reports = {}
    for cell in nb.cells:
        m = CHECK.match(cell.source) if cell.cell_type == "code" else None
        if m:
            text = ""
            for out in cell.get("outputs", []):
                text += out.get("text", "") + out.get("data", {}).get("text/plain", "")
                if out.get("output_type") == "error":
                    text += f"ERROR {out.get('ename')}: {out.get('evalue')}"
            reports[m.group(1)] = text
    return reports
