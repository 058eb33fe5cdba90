"""Writing a command's results atomically: a failed run leaves the previous ones whole.

A run writes everything into a temporary sibling of its destination (same
directory, so the same file system) and renames it into place only once all of it
is written. A crash, an error or Ctrl-C before that leaves the destination exactly
as it was (the temporary is removed); readers never see a mix of new, truncated
and old files (a ``claims.json`` naming the old seed beside new figures).

* :func:`atomic_dir`: a directory of results. A new destination is one
  ``os.rename``. An existing one (checked beforehand to hold only this command's
  earlier outputs, :func:`mqteach.argtypes.output_dir`) is swapped: renamed aside,
  the new one renamed in, the old one deleted. Between the two renames the
  destination is briefly absent (POSIX has no atomic exchange of non-empty
  directories); it is never partly written.
* :func:`atomic_file`: one file, replaced with ``os.replace`` (atomic on POSIX and
  Windows). The temporary keeps the destination's suffix, so writers that choose
  the format by suffix (matplotlib) write the right one.

Ctrl-C and SIGTERM (which the ``mqteach`` command turns into the same
KeyboardInterrupt, :mod:`mqteach.cli`) never leave a temporary behind: creating a
temporary, swapping it in and removing it run with both signals held
(:func:`signals_deferred`), and the removal is in a ``finally`` entered before
the temporary exists.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import tempfile
import threading
from pathlib import Path

DEFERRED = (signal.SIGINT, signal.SIGTERM)


@contextlib.contextmanager
def signals_deferred():
    """Run the block with Ctrl-C and SIGTERM held: one arriving meanwhile is
    delivered when the block ends (so a few file operations that must not be torn
    apart, like creating a temporary and noting its name, finish first). Outside the
    main thread Python cannot change handlers, and signals run in the main thread
    anyway: the block just runs."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    previous = {s: signal.signal(s, lambda signum, frame: caught.append(signum)) for s in DEFERRED}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler if handler is not None else signal.SIG_DFL)
        for s in dict.fromkeys(caught):
            signal.raise_signal(s)  # delivered now, to the handler in force


@contextlib.contextmanager
def atomic_dir(path, owned=()):
    """``with atomic_dir(out) as tmp:`` write into ``tmp``; ``out`` then holds exactly
    what was written. ``owned``: the names ``out`` may already hold (refused otherwise,
    so that a swap never deletes a file this command did not write)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = None
    try:
        with signals_deferred():  # the temporary exists only once its name is known
            tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.tmp-", dir=path.parent))
        os.chmod(tmp, 0o777 & ~_umask())  # mkdtemp's 0o700 is for the temporary only
        yield tmp
        with signals_deferred():  # never a destination half swapped
            _move_into_place(tmp, path, owned)
    finally:
        if tmp is not None:
            with signals_deferred():
                shutil.rmtree(tmp, ignore_errors=True)


def _move_into_place(tmp: Path, path: Path, owned) -> None:
    """:func:`atomic_dir`'s last step: ``tmp`` becomes ``path`` (swapped with the
    previous results, which are then deleted)."""
    if path.is_dir():
        foreign = sorted(p.name for p in path.iterdir() if p.name not in set(owned))
        if foreign:
            raise FileExistsError(
                f"{str(path)!r} now holds files this command did not write "
                f"({', '.join(foreign[:3])}); the new results are not moved there"
            )
        old = Path(tempfile.mkdtemp(prefix=f".{path.name}.old-", dir=path.parent))
        os.rename(path, old / path.name)
        try:
            os.rename(tmp, path)
        except OSError:
            os.rename(old / path.name, path)  # put the previous results back
            raise
        finally:
            if path.exists():
                shutil.rmtree(old, ignore_errors=True)
    else:
        os.rename(tmp, path)


@contextlib.contextmanager
def atomic_file(path):
    """``with atomic_file(p) as tmp:`` write the file ``tmp``; it then replaces ``p``."""
    path = Path(path)
    tmp = None
    try:
        with signals_deferred():
            fd, name = tempfile.mkstemp(
                prefix=f".{path.stem}.tmp-", suffix=path.suffix, dir=path.parent
            )
            os.close(fd)
            tmp = Path(name)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp's 0o600 is for the temporary only
        yield tmp
        with signals_deferred():
            os.replace(tmp, path)
    finally:
        if tmp is not None:
            with signals_deferred():
                tmp.unlink(missing_ok=True)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


__all__ = ["atomic_dir", "atomic_file", "signals_deferred"]
