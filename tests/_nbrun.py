"""Execute a notebook top to bottom in a fresh kernel, in its own folder (as Jupyter
does), and read what its ``grader.check`` cells reported."""

from __future__ import annotations

import re
from pathlib import Path

import nbformat
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parents[1]
CHECK = re.compile(r"""^\s*grader\.check\(\s*["']([^"']+)["']\s*\)\s*$""")


def execute(path: Path, timeout: int = 900, kernel_name: str = "python3"):
    """Run the notebook in a fresh kernel (``kernel_name``, a Jupyter kernelspec) with its
    folder as the working directory; raise on the first failing cell; return it executed."""
    nb = nbformat.read(path, as_version=4)
    resources = {"metadata": {"path": str(Path(path).parent)}}
    NotebookClient(nb, timeout=timeout, kernel_name=kernel_name, resources=resources).execute()
    return nb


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
