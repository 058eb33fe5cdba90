"""Binder links made from the clone's GitHub remote (``mqteach binder-links``), written
into the student release's README by ``make student``."""

from __future__ import annotations

import os
import subprocess

import pytest

from mqteach import binder
from mqteach.cli import main

ROOT = binder.Path(__file__).resolve().parents[1]
COURSE = "https://mybinder.org/v2/gh/ada/mq-course/HEAD?labpath=notebooks/00_index.ipynb"
DEMO = "https://mybinder.org/v2/gh/ada/mq-course/HEAD?urlpath=voila/render/notebooks/demo.ipynb"


@pytest.mark.parametrize(
    "url",
    [
        "https://github.com/ada/mq-course",
        "https://github.com/ada/mq-course.git",
        "https://github.com/ada/mq-course/",
        "https://ada@github.com/ada/mq-course.git",
        "http://github.com/ada/mq-course",
        "git@github.com:ada/mq-course.git",
        "git@github.com:ada/mq-course",
        "ssh://git@github.com/ada/mq-course.git",
        "ssh://git@github.com:22/ada/mq-course.git",
        "git://github.com/ada/mq-course.git",
        "  https://github.com/ada/mq-course.git\n",
    ],
)
def test_github_remotes_in_every_form(url):
    assert binder.github_repo(url) == ("ada", "mq-course")
    assert binder.links(*binder.github_repo(url)) == {"course": COURSE, "demo": DEMO}


def test_a_repository_name_with_dots_keeps_them():
    assert binder.github_repo("git@github.com:ada/mq.course.git") == ("ada", "mq.course")
    assert binder.github_repo("https://github.com/ada/.github") == ("ada", ".github")


@pytest.mark.parametrize(
    "url",
    [
        "https://gitlab.com/ada/mq-course.git",
        "git@gitlab.com:ada/mq-course.git",
        "/srv/git/mq-course",
        "../mq-course",
        "https://github.com/ada",
        "https://github.com/ada/mq-course/tree/main",
        "https://github.com.evil.org/ada/mq-course",
        "git@github.com:ada/.git",
        "",
    ],
)
def test_anything_else_is_refused_with_the_url_and_the_accepted_forms(url):
    with pytest.raises(ValueError) as err:
        binder.github_repo(url)
    assert repr(url.strip()) in str(err.value) and "git@github.com:OWNER/REPO" in str(err.value)


def test_links_refuse_a_bad_name_or_ref():
    assert binder.links("ada", "mq-course", ref="v1.0")["course"].startswith(
        "https://mybinder.org/v2/gh/ada/mq-course/v1.0?"
    )
    with pytest.raises(ValueError, match="ref must be a GitHub name.*'main branch'"):
        binder.links("ada", "mq-course", ref="main branch")
    with pytest.raises(ValueError, match="owner must be"):
        binder.links("", "mq-course")
    with pytest.raises(TypeError, match="url must be a str"):
        binder.github_repo(None)


def _clone(tmp_path, url=None):
    repo = tmp_path / "clone"
    subprocess.run(["git", "init", "-q", str(repo)], check=True)
    if url:
        subprocess.run(["git", "-C", str(repo), "remote", "add", "origin", url], check=True)
    return repo


def test_the_command_prints_the_links_of_the_clone(tmp_path, capsys):
    repo = _clone(tmp_path, "git@github.com:ada/mq-course.git")
    assert main(["binder-links", "--dir", str(repo)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out == [f"course (JupyterLab): {COURSE}", f"demo (Voila):        {DEMO}"]
    assert main(["binder-links", "--dir", str(repo), "--markdown"]) == 0
    md = capsys.readouterr().out
    assert f"[![Binder]({binder.BADGE})]({COURSE})" in md and f"<{DEMO}>" in md


def test_without_a_github_remote_the_command_says_what_to_do(tmp_path, capsys):
    repo = _clone(tmp_path)
    assert main(["binder-links", "--dir", str(repo)]) == 1
    err = capsys.readouterr().err
    assert "no git remote 'origin'" in err and "git remote add origin URL" in err
    assert "Traceback" not in err
    subprocess.run(["git", "-C", str(repo), "remote", "add", "origin", "/srv/x.git"], check=True)
    assert main(["binder-links", "--dir", str(repo)]) == 1
    assert "'/srv/x.git' is not a GitHub repository" in capsys.readouterr().err
    assert main(["binder-links", "--dir", str(tmp_path / "nowhere")]) == 1
    assert "no git remote 'origin'" in capsys.readouterr().err


def test_the_readme_has_the_block_the_release_fills():
    readme = (ROOT / "README.md").read_text()
    filled = binder.fill_readme(readme, binder.links("ada", "mq-course"))
    block = filled.split(binder.BEGIN)[1].split(binder.END)[0]
    assert block == "\n" + binder.markdown(binder.links("ada", "mq-course"))
    # everything outside the block is kept
    assert filled.split(binder.BEGIN)[0] == readme.split(binder.BEGIN)[0]
    assert filled.split(binder.END)[1] == readme.split(binder.END)[1]
    with pytest.raises(ValueError, match="no <!-- binder-links -->"):
        binder.fill_readme("# no block", binder.links("ada", "mq-course"))


def test_make_student_writes_the_links_into_the_release_readme(tmp_path, monkeypatch, capsys):
    from mqteach.grading.release import student_release

    monkeypatch.setattr(
        binder, "remote_url", lambda where=".", remote="origin": "git@github.com:ada/mq-course.git"
    )
    # A course tree of the files this is about (the whole repository's release is
    # tests/test_grading.py's).
    root = tmp_path / "course"
    (root / "docs").mkdir(parents=True)
    for name in ("README.md", "Makefile", "docs/glossary.md"):
        (root / name).write_text((ROOT / name).read_text())
    out = student_release(tmp_path / "release", root=root)
    readme = (out / "README.md").read_text()
    assert f"]({COURSE})" in readme and f"<{DEMO}>" in readme
    assert (out / "docs" / "glossary.md").exists()  # the README's and notebooks' links hold
    assert "Binder links for" in capsys.readouterr().err

    def no_remote(where=".", remote="origin"):
        raise ValueError("no git remote 'origin'")

    monkeypatch.setattr(binder, "remote_url", no_remote)
    readme = (student_release(tmp_path / "again", root=root) / "README.md").read_text()
    assert readme == (ROOT / "README.md").read_text()
    assert "keeps no Binder links: no git remote 'origin'" in capsys.readouterr().err


def test_make_binder_links_runs_before_anything_is_installed(tmp_path):
    """`make binder-links` loads mqteach/binder.py alone (no numpy, no venv), in the clone."""
    repo = _clone(tmp_path, "https://github.com/ada/mq-course.git")
    (repo / "mqteach").mkdir()
    (repo / "mqteach" / "binder.py").write_text((ROOT / "mqteach" / "binder.py").read_text())
    (repo / "Makefile").write_text((ROOT / "Makefile").read_text())
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    done = subprocess.run(
        ["make", "--no-print-directory", "binder-links", "PYTHON=python3", "VENV=/nonexistent/v"],
        cwd=repo,
        capture_output=True,
        text=True,
        env=env,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == [
        f"course (JupyterLab): {COURSE}",
        f"demo (Voila):        {DEMO}",
    ]
    subprocess.run(["git", "-C", str(repo), "remote", "remove", "origin"], check=True)
    done = subprocess.run(
        ["make", "binder-links", "PYTHON=python3"],
        cwd=repo,
        capture_output=True,
        text=True,
        env=env,
    )
    assert done.returncode != 0 and "no git remote 'origin'" in done.stderr
    assert "Traceback" not in done.stderr
