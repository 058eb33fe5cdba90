"""The course's Binder links, made from the GitHub repository a clone was made from.

Binder (mybinder.org) builds a GitHub repository's ``binder/`` folder and opens a path in
it: ``https://mybinder.org/v2/gh/OWNER/REPO/REF?labpath=...``. The links are not written
into the README by hand, since every fork has its own: ``mqteach binder-links`` (or
``make binder-links``) reads ``git remote get-url origin`` and prints the two links of
this clone, the course in JupyterLab and the demo dashboard in Voila, and ``make student``
writes them into the release's README (:func:`fill_readme`).

    >>> github_repo("git@github.com:someone/mqteach.git")
    ('someone', 'mqteach')
    >>> links("someone", "mqteach")["course"]
    'https://mybinder.org/v2/gh/someone/mqteach/HEAD?labpath=notebooks/00_index.ipynb'
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

COURSE_PATH = "labpath=notebooks/00_index.ipynb"
DEMO_PATH = "urlpath=voila/render/notebooks/demo.ipynb"
BADGE = "https://mybinder.org/badge_logo.svg"
# The block of the README that make student fills with the release's own links.
BEGIN, END = "<!-- binder-links -->", "<!-- /binder-links -->"

_NAME = r"[A-Za-z0-9_.-]+"
# https://github.com/O/R(.git), ssh://git@github.com(:22)/O/R(.git), git@github.com:O/R(.git),
# git://github.com/O/R; a trailing slash and a user name in https URLs are allowed.
_GITHUB = re.compile(
    rf"^(?:(?:https?|git|ssh)://(?:[^@/]+@)?github\.com(?::\d+)?/|[^@/\s]+@github\.com:)"
    rf"(?P<owner>{_NAME})/(?P<repo>{_NAME}?)(?:\.git)?/?$"
)
FORMS = (
    "https://github.com/OWNER/REPO(.git), git@github.com:OWNER/REPO(.git) "
    "or ssh://git@github.com/OWNER/REPO(.git)"
)


def github_repo(url: str) -> tuple[str, str]:
    """``(owner, repo)`` of a GitHub remote URL (https or ssh); a ValueError naming the
    URL and the accepted forms for anything else (GitLab, a local path, ...)."""
    if not isinstance(url, str):
        raise TypeError(f"url must be a str, got {type(url).__name__}")
    found = _GITHUB.match(url.strip())
    if found is None or found["repo"] in (".", "..", ".git"):
        raise ValueError(
            f"the remote {url.strip()!r} is not a GitHub repository; Binder's links need one "
            f"of {FORMS} (push the course to GitHub, then `git remote add origin URL`)"
        )
    return found["owner"], found["repo"]


def remote_url(where: str | Path = ".", remote: str = "origin") -> str:
    """The URL of ``remote`` in the git checkout at ``where`` (``git remote get-url``);
    a ValueError saying what is missing (no git, not a checkout, no such remote)."""
    try:
        done = subprocess.run(
            ["git", "-C", str(where), "remote", "get-url", remote],
            capture_output=True,
            text=True,
            timeout=30,
        )
    except FileNotFoundError:
        raise ValueError("git is not installed: Binder's links come from the git remote") from None
    if done.returncode != 0:
        why = done.stderr.strip().splitlines()[-1] if done.stderr.strip() else "git failed"
        raise ValueError(
            f"no git remote {remote!r} in {str(where)!r} ({why}); Binder's links come from "
            f"the GitHub repository this clone was made from: `git remote add {remote} URL` "
            f"with URL one of {FORMS}"
        )
    return done.stdout.strip()


def links(owner: str, repo: str, ref: str = "HEAD") -> dict[str, str]:
    """The Binder links of ``owner/repo`` at ``ref`` (a branch, tag or commit): the
    course (``course``, notebook 00 in JupyterLab) and the demo dashboard (``demo``,
    in Voila)."""
    for name, value in (("owner", owner), ("repo", repo), ("ref", ref)):
        if not isinstance(value, str) or not re.fullmatch(r"[A-Za-z0-9_./-]+", value):
            raise ValueError(
                f"{name} must be a GitHub name (letters, digits, '_', '.', '-', '/'), got {value!r}"
            )
    base = f"https://mybinder.org/v2/gh/{owner}/{repo}/{ref}"
    return {"course": f"{base}?{COURSE_PATH}", "demo": f"{base}?{DEMO_PATH}"}


def links_of_clone(where: str | Path = ".", remote: str = "origin", ref: str = "HEAD"):
    """:func:`links` of the GitHub repository behind ``remote`` of the clone at ``where``."""
    return links(*github_repo(remote_url(where, remote)), ref=ref)


def markdown(found: dict[str, str]) -> str:
    """The README's lines for the links: a badge and the two links."""
    return (
        f"[![Binder]({BADGE})]({found['course']})\n\n"
        f"- the course, in JupyterLab: <{found['course']}>\n"
        f"- the demo dashboard, in Voila: <{found['demo']}>\n"
    )


def fill_readme(text: str, found: dict[str, str]) -> str:
    """``text`` with the block between :data:`BEGIN` and :data:`END` replaced by
    :func:`markdown` of ``found``; a ValueError if the block is missing."""
    start, stop = text.find(BEGIN), text.find(END)
    if start < 0 or stop < start:
        raise ValueError(f"the README has no {BEGIN} ... {END} block for the Binder links")
    return text[: start + len(BEGIN)] + "\n" + markdown(found) + text[stop:]


# The ``mqteach binder-links`` subcommand (see mqteach.cli).
def add_arguments(parser) -> None:
    parser.add_argument(
        "--remote", default="origin", help="the git remote to read (default: origin)"
    )
    parser.add_argument(
        "--ref", default="HEAD", help="branch, tag or commit Binder builds (default: HEAD)"
    )
    parser.add_argument("--dir", default=".", help="the clone (default: the current directory)")
    parser.add_argument(
        "--markdown", action="store_true", help="print the README's markdown (badge and links)"
    )


def run(args) -> int:
    found = links_of_clone(args.dir, args.remote, args.ref)
    if args.markdown:
        print(markdown(found), end="")
    else:
        print(f"course (JupyterLab): {found['course']}")
        print(f"demo (Voila):        {found['demo']}")
    return 0


def main(argv=None) -> int:
    """``make binder-links``: this module alone, loaded from its file by any Python 3.10+
    (it needs only the standard library, so nothing has to be installed first)."""
    import argparse
    import sys

    parser = argparse.ArgumentParser(
        prog="mqteach binder-links",
        description="print the Binder links (course, demo) of this clone's GitHub remote",
    )
    add_arguments(parser)
    args = parser.parse_args(argv)
    try:
        return run(args)
    except ValueError as exc:
        print(f"mqteach binder-links: error: {exc}", file=sys.stderr)
        return 1
