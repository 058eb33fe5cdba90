"""The demo dashboard in Voila: seconds from opening the page to the first live widget.

Target (issue 11): notebooks/demo.ipynb shows its first interactive widget within 5 s
of the request. Measured in headless Chromium (Debian's /usr/bin/chromium driven by
Playwright) against a Voila server started here, as a visitor sees it: the time from
``page.goto`` until the agent player's *step* button is on the page ("visible"), and
until a press of it has come back from the kernel, the printed transition replaced
("responds"). Each visit starts a fresh kernel (Voila runs the notebook per request);
the first visit also pays cold file caches. Also printed: the time until every widget
of the page is shown, how long the weights explorer takes to build when opened, and two
references measured in the same run: the floor (a notebook of one ipywidgets button in
the same Voila and browser: kernel start, page and widget manager, nothing of ours) and
the cells' own cost (the demo run by nbclient, no browser).

Run: ``python -m benchmarks.demo`` (``--visits N``, default 3). The notebook kernel
imports mqteach from PYTHONPATH if set, else from this checkout.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

from benchmarks._timing import row

ROOT = Path(__file__).resolve().parents[1]
DEMO = ROOT / "notebooks" / "demo.ipynb"
TARGET = 5.0  # seconds to the first interactive widget
CHROMIUM = "/usr/bin/chromium"
FIRST = ".mqteach-agent-player .mqteach-step"  # the first widget's first control
WIDGETS = (".mqteach-agent-player", ".mqteach-on-demand", ".mqteach-drift-side-by-side")
OPENED = ".mqteach-weights-explorer img.mqteach-plot"  # the first on-demand widget, built


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def voila_server(
    notebook: Path, extra_env: dict | None = None, python: str = sys.executable, args=()
):
    """A standalone Voila server on ``notebook`` (its own HOME; stopped by its PID).
    Yields the page's URL."""
    voila = shutil.which("voila", path=str(Path(python).parent))
    if voila is None:
        raise RuntimeError(f"voila is not installed beside {python}")
    home = Path(tempfile.mkdtemp(prefix="mqteach-voila-"))
    port = _free_port()
    env = {**os.environ, "HOME": str(home), "JUPYTER_CONFIG_DIR": str(home / ".jupyter")}
    env.setdefault("PYTHONPATH", str(ROOT))
    env.update(extra_env or {})
    log = home / "voila.log"
    cmd = [voila, str(notebook), "--no-browser", f"--port={port}", "--Voila.ip=127.0.0.1", *args]
    with open(log, "w") as out:
        proc = subprocess.Popen(
            cmd, cwd=notebook.parent, env=env, stdout=out, stderr=subprocess.STDOUT,
            start_new_session=True,
        )  # fmt: skip
    url = f"http://127.0.0.1:{port}/"
    try:
        _wait_listening(port, proc, log)
        yield url
    finally:
        with contextlib.suppress(ProcessLookupError):
            proc.terminate()
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=5)
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(proc.pid, signal.SIGKILL)  # kernels left behind by this server only
        shutil.rmtree(home, ignore_errors=True)


def _wait_listening(port: int, proc, log: Path, timeout: float = 90.0) -> None:
    """Wait until the server accepts connections (without requesting the page: a
    request would start a kernel and run the notebook)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"voila exited with {proc.returncode}:\n{log.read_text()[-3000:]}")
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/status", timeout=2):
                return
        except urllib.error.HTTPError:
            return  # it answers (a 403/404 is an answer)
        except OSError:
            time.sleep(0.2)
    raise RuntimeError(f"voila did not listen in {timeout} s:\n{log.read_text()[-3000:]}")


FLOOR = """import ipywidgets as w
button, text = w.Button(description="step"), w.HTML("no step yet")
button.add_class("mqteach-step")
text.add_class("mqteach-transition")
button.on_click(lambda _b: setattr(text, "value", text.value + "."))
box = w.VBox([button, text])
box.add_class("mqteach-agent-player")
box"""


def floor_notebook(folder: Path) -> Path:
    """A notebook of one button with the demo's selectors: what any Voila page costs."""
    import nbformat

    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(FLOOR)])
    nb.metadata["kernelspec"] = {
        "display_name": "Python 3",
        "language": "python",
        "name": "python3",
    }
    path = folder / "floor.ipynb"
    nbformat.write(nb, path)
    return path


def first_widget(page, t0: float, timeout_ms: int) -> tuple[float, float]:
    """(visible, responds): seconds from ``t0`` until the step button is on the page, and
    until a press of it has changed the printed transition (the kernel answered)."""
    page.locator(FIRST).wait_for(state="visible", timeout=timeout_ms)
    visible = time.perf_counter() - t0
    text = page.locator(".mqteach-transition").inner_text(timeout=timeout_ms)
    page.locator(FIRST).click()
    page.wait_for_function(
        "(old) => { const t = document.querySelector('.mqteach-transition');"
        " return t && t.textContent !== old; }",
        arg=text,
        timeout=timeout_ms,
    )
    return visible, time.perf_counter() - t0


def visit(browser, url: str, timeout_ms: int = 120_000, whole: bool = True) -> dict[str, float]:
    """Open the page once: seconds to the first widget and its first answer; with
    ``whole``, also to every widget and for the first on-demand widget to open."""
    context = browser.new_context(viewport={"width": 1500, "height": 1000})
    page = context.new_page()
    try:
        t0 = time.perf_counter()
        page.goto(url, wait_until="commit", timeout=timeout_ms)
        visible, responds = first_widget(page, t0, timeout_ms)
        if not whole:
            return {"visible": visible, "responds": responds}
        for sel in WIDGETS:
            page.locator(sel).first.wait_for(state="visible", timeout=timeout_ms)
        every = time.perf_counter() - t0
        t1 = time.perf_counter()
        page.locator(".mqteach-on-demand .mqteach-open").first.click()
        page.locator(OPENED).wait_for(state="visible", timeout=timeout_ms)
        opened = time.perf_counter() - t1
    finally:
        context.close()
    return {"visible": visible, "responds": responds, "every": every, "opened": opened}


def kernel_seconds(notebook: Path) -> float:
    """The cells' own cost: the notebook run by nbclient (kernel start included)."""
    import nbclient
    import nbformat

    nb = nbformat.read(notebook, as_version=4)
    t0 = time.perf_counter()
    nbclient.NotebookClient(
        nb, timeout=300, resources={"metadata": {"path": str(DEMO.parent)}}
    ).execute()
    return time.perf_counter() - t0


def measure(visits: int = 3, notebook: Path = DEMO, python: str = sys.executable, args=()):
    """``visits`` visits of the page (see :func:`visit`), one Voila server (``args`` its
    options); the demo is visited whole, any other notebook to its first widget."""
    from playwright.sync_api import sync_playwright

    results = []
    with voila_server(notebook, python=python, args=args) as url, sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path=CHROMIUM,
            args=["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"],
        )
        try:
            for _ in range(visits):
                results.append(visit(browser, url, whole=notebook == DEMO))
        finally:
            browser.close()
    return results


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--visits", type=int, default=3)
    parser.add_argument("voila_args", nargs="*", help="extra Voila options, after --")
    args = parser.parse_args(argv)
    if not Path(CHROMIUM).exists():  # not a failure of the demo: say so and stop
        print(
            f"skipped: {CHROMIUM} not found (apt-get install chromium; never `playwright install`)"
        )
        return
    with tempfile.TemporaryDirectory() as tmp:
        floor = measure(args.visits, floor_notebook(Path(tmp)), args=args.voila_args)
    results = measure(args.visits, args=args.voila_args)
    for i, r in enumerate(results, 1):
        print(
            f"visit {i}: first widget visible {r['visible']:.2f} s, responds {r['responds']:.2f} s,"
            f" every widget {r['every']:.2f} s; the weights explorer opens in {r['opened']:.2f} s"
        )
    best = min(r["responds"] for r in results)
    median = statistics.median(r["responds"] for r in results)
    print(row("demo in Voila: first widget responds (median)", median, "s", TARGET))
    print(row("demo in Voila: first widget responds (best)", best, "s", TARGET))
    print(
        row(
            "  first widget visible (median)", statistics.median(r["visible"] for r in results), "s"
        )
    )
    print(row("  every widget shown (median)", statistics.median(r["every"] for r in results), "s"))
    opened = statistics.median(r["opened"] for r in results)
    print(row("  press open -> weights explorer shown (median)", opened, "s"))
    base = statistics.median(r["responds"] for r in floor)
    print(row("  reference: one-button notebook responds (median)", base, "s"))
    print(row("  demo minus the one-button floor", median - base, "s"))
    print(row("  reference: the demo's cells run by nbclient", kernel_seconds(DEMO), "s"))


if __name__ == "__main__":
    main()
