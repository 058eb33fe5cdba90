"""The static site (``make docs``): every notebook executed into a page with its figures,
the README as landing page, the reference pages of docs/ (the README's long reference and
the glossary) beside them, widgets as pictures with a note; any cell error fails it."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "docs"))
import build_site  # noqa: E402

from mqteach.widgets._common import STATIC_NOTE  # noqa: E402


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    pytest.importorskip("myst_nb", reason="the docs extra (sphinx, myst-nb, furo) is not installed")
    tmp = tmp_path_factory.mktemp("site")
    out = tmp / "html"
    done = subprocess.run(
        [
            sys.executable,
            str(ROOT / "docs" / "build_site.py"),
            "--out",
            str(out),
            "--src",
            str(tmp / "src"),
        ],
        capture_output=True,
        text=True,
    )
    if done.returncode != 0:
        # Sphinx's own lines (errors, warnings), not the kernels' start-up chatter.
        log = (done.stdout + done.stderr).splitlines()
        hits = [line for line in log if "ERROR" in line or "WARNING" in line or "Error" in line]
        pytest.fail("make docs failed:\n" + "\n".join((hits or log)[-60:]))
    return out


@pytest.mark.slow
@pytest.mark.xdist_group("docs")
def test_every_notebook_has_a_page_with_its_figures(site):
    pages = build_site.notebooks()
    assert len(pages) >= 7
    index = (site / "index.html").read_text()
    assert "Multi-objective Q-learning" in index
    for nb in pages:
        page = site / "notebooks" / f"{nb.stem}.html"
        assert page.exists(), f"no page for {nb.name}"
        html = page.read_text()
        assert f'href="notebooks/{nb.stem}.html"' in index, f"{nb.stem} not linked from the index"
        # Executed: figures are embedded images written by the build (00's first task too).
        figures = re.findall(
            r'<img[^>]+src="(?:\.\./)?_images/[^"]+"|<img[^>]+src="data:image/png', html
        )
        assert figures, f"{nb.stem}: no executed figure on its page"
        assert "Traceback" not in html, f"{nb.stem}: a traceback on its page"


@pytest.mark.slow
@pytest.mark.xdist_group("docs")
def test_widgets_are_pictures_with_a_note(site):
    for stem in ("03_exploration", "04_weights_and_tradeoffs"):
        html = (site / "notebooks" / f"{stem}.html").read_text()
        assert STATIC_NOTE in html, f"{stem}: a widget without its static picture and note"


@pytest.mark.slow
@pytest.mark.xdist_group("docs")
def test_every_reference_page_is_on_the_site_and_linked(site):
    pages = build_site.doc_pages()
    names = {p.stem for p in pages}
    assert {"glossary", "library", "gymnasium", "drift-world", "cli", "grading", "speed"} <= names
    index = (site / "index.html").read_text()
    for page in pages:
        html = site / "docs" / f"{page.stem}.html"
        assert html.exists(), f"no page for docs/{page.name}"
        assert f'href="docs/{page.stem}.html"' in index, (
            f"docs/{page.name} not linked from the index"
        )
    glossary = (site / "docs" / "glossary.html").read_text()
    assert "Glossary" in glossary and "convex coverage set" in glossary and "Sutton" in glossary
    # the notebooks' links to the glossary land on its page
    start = (site / "notebooks" / "00_index.html").read_text()
    assert 'href="../docs/glossary.html"' in start
    # the pictures of the README and of the pages are on the site
    assert re.search(r'<img[^>]+src="_images/plots_paths\.png"', index)
    assert re.search(
        r'<img[^>]+src="\.\./_images/drift_sweep\.png"',
        (site / "docs" / "drift-world.html").read_text(),
    )


def test_the_readme_links_every_reference_page():
    readme = (ROOT / "README.md").read_text()
    for page in sorted((ROOT / "docs").glob("*.md")):
        assert f"](docs/{page.name})" in readme, f"the README does not link docs/{page.name}"
