"""The guard ``mqteach grade`` installs in a submission's kernel before its first cell.

:func:`install` (the first cell of the graded copy) reads a one-time secret file the
grader wrote (a MAC key, the path of a FIFO the grader reads, the hidden tests and the
paths to protect), deletes it, snapshots what the tests rely on, and registers an
audit hook (PEP 578). An audit hook cannot be removed, and everything it uses is bound
in its closure at install time, before any student code exists, so rebinding a module
attribute later does not change what the guard does. The hook

- records, at once, every audited operation that student code performs itself: getting
  a frame (``sys._getframe``, ``inspect``, ``traceback``, ``tb_frame``, ``gi_frame``,
  ``sys._current_frames``), tracing (``sys.settrace``/``setprofile``), ``gc``
  introspection, ``ctypes``, ``exec``/``eval``/``compile``, writing a function's code or
  defaults, opening files, starting processes, adding audit hooks; and any opening of the
  hidden tests or the instructor's files, whoever does it;
- runs the hidden tests itself when the last cell raises the ``mqteach.grading.run``
  event (Otter's ``Checker``, the tests of the autograder zip, the notebook's globals),
  comparing before and after each question every watched function, class and module
  (numpy, mqteach, doctest, Otter's test running, the builtins and the names the tests
  read) with the snapshot;
- writes each record at once, with a MAC and a sequence number, to the FIFO: a record
  cannot be taken back, and one a submission forges without the key is rejected.

The grader (:mod:`mqteach.grading.grade`) trusts only a complete, authenticated report
and zeroes the questions a record says could have been affected.
"""

from __future__ import annotations

# The hook below reads no module global at run time: every callable it needs is bound
# in install()'s scope before any student code runs. Keep it that way when editing.

EVENT_RUN = "mqteach.grading.run"
FLAG_ANY = frozenset(
    """sys._getframe sys._current_frames sys.settrace sys.setprofile sys.addaudithook
    gc.get_objects gc.get_referrers gc.get_referents ctypes.dlopen ctypes.dlsym
    ctypes.addressof ctypes.cdata ctypes.call_function ctypes.string_at ctypes.wstring_at
    ctypes.PyObj_FromPtr exec compile object.__getattr__ object.__setattr__
    object.__delattr__ open os.system os.exec os.spawn os.posix_spawn os.fork
    os.forkpty os.kill os.killpg os.truncate os.remove os.rename os.symlink os.link
    subprocess.Popen code.__new__ function.__new__ sys.setrecursionlimit
    marshal.loads""".split()
)
SKIP_MODULES = ("inspect", "traceback")
WATCH_PREFIXES = (
    "numpy",
    "mqteach",
    "otter.test_files",
    "otter.execute",
    "otter.nbmeta_config",
    "doctest",
    "builtins",
    "math",
    "cmath",
    "random",
    "operator",
    "functools",
    "itertools",
    "collections",
    "copy",
    "re",
    "difflib",
    "fractions",
    "statistics",
    "contextlib",
    "io",
    "posixpath",
    "ntpath",
    "genericpath",
    "os",
    "hashlib",
    "threading",
)


def _import_everything():
    """Import what the tests may touch, so the snapshot holds it before student code."""
    import importlib
    import pkgutil
    from pathlib import Path

    import numpy  # noqa: F401
    import numpy.linalg  # noqa: F401
    import numpy.random  # noqa: F401

    package = [str(Path(__file__).resolve().parents[1])]  # mqteach/, named, not imported
    for info in pkgutil.walk_packages(package, "mqteach.", onerror=lambda name: None):
        if info.name.endswith(".__main__"):
            continue
        try:
            importlib.import_module(info.name)
        except Exception:  # an optional part (OMPL, a browser) may be missing
            pass


def install(secret_path: str) -> None:
    """Install the guard; called once, by the grader's first cell."""
    import json
    import os

    with open(secret_path, encoding="utf-8") as f:
        secret = json.load(f)
    os.remove(secret_path)
    fd = os.open(secret["fifo"], os.O_WRONLY)
    try:
        _install(secret, fd)
    except BaseException as err:  # say why (the grader then gives 0 and this reason)
        os.write(
            fd, f"FATAL\t{type(err).__name__}: {err}"[:300].replace("\n", " ").encode() + b"\n"
        )
        raise


def _install(secret: dict, fd: int) -> None:  # noqa: C901
    # Over 80 lines on purpose: the hook must read nothing from module globals (a
    # submission may rebind them after install), so all it uses is bound in this scope.
    import builtins
    import hashlib
    import os
    import sys
    import threading

    _import_everything()
    import otter
    from IPython import get_ipython
    from otter.execute import Checker
    from otter.nbmeta_config import NBMetadataConfig

    shell = get_ipython()
    ns = shell.user_ns
    try:
        from ipykernel.compiler import get_tmp_directory

        cell_dir = get_tmp_directory() + os.sep
    except Exception:
        cell_dir = "<ipython-input-"
    key = bytes.fromhex(secret["key"])
    here = os.getcwd()
    protected = [secret["fifo"], os.path.join(here, "tests")]
    protected += [os.path.join(here, os.pardir, d) for d in ("source", "results")]
    protected = tuple(os.path.realpath(p) for p in protected + secret["protected"])
    otter_dir = os.path.dirname(os.path.realpath(otter.__file__)) + os.sep
    tests = [(q, os.path.realpath(p)) for q, p in secret["tests"]]
    aliases = dict(secret.get("aliases", {}))  # notebook names the tests read as modules

    # -- bound references: the hook reads nothing from module globals or builtins --
    flag_any, skip_modules, watch_prefixes, event_run = (
        FLAG_ANY,
        SKIP_MODULES,
        WATCH_PREFIXES,
        EVENT_RUN,
    )
    _write, _getframe, _sha256, _realpath = (
        os.write,
        sys._getframe,
        hashlib.sha256,
        os.path.realpath,
    )
    _str, _bytes, _int, _float, _type, _len, _id = str, bytes, int, float, type, len, id
    _isinstance, _getattr, _callable, _dict, _list, _set = (
        isinstance,
        getattr,
        callable,
        dict,
        list,
        set,
    )
    _any, _all, _zip, _repr = any, all, zip, repr
    _Exception, _BaseException = Exception, BaseException
    _gettrace, _getprofile, _enumerate_threads = sys.gettrace, sys.getprofile, threading.enumerate
    _check, _meta = Checker.check, NBMetadataConfig
    _modules, _builtins, _builtins_dict, _module_type = (
        sys.modules,
        builtins,
        builtins.__dict__,
        type(sys),
    )
    _threading, _thread_run = threading, threading.Thread.run
    d_builtins = builtins.__dict__
    # ipykernel swaps input() for every cell; IPython owns these names
    volatile_builtins = frozenset(
        "input raw_input help exit quit copyright credits license display get_ipython "
        "__IPYTHON__ _".split()
    )

    block = key.ljust(64, b"\0")  # HMAC-SHA256 (RFC 2104), built from the bound sha256
    inner = _sha256(bytes(b ^ 0x36 for b in block)).copy
    outer = _sha256(bytes(b ^ 0x5C for b in block)).copy
    state = {"seq": 0, "busy": 0, "sealed": False, "ran": False, "current": "-", "errors": 0}
    reported = set()  # each difference is reported once, where it is first seen

    def record(*fields) -> None:
        clean = []
        for x in fields:
            x = x if _type(x) is _str else _repr(x) if _type(x) in (_int, _float) else "?"
            clean.append(x.replace("\n", " ").replace("\t", " ").replace("\x1f", " "))
        line = _str(state["seq"]) + "\t" + "\x1f".join(clean)
        h = inner()
        h.update(line.encode())
        o = outer()
        o.update(h.digest())
        try:
            _write(fd, (line + "\t" + o.hexdigest() + "\n").encode())
        except _Exception:
            state["errors"] += 1
        state["seq"] += 1

    def watched(name: str) -> bool:
        if name.startswith("mqteach.grading.guard"):
            return False
        return _any(name == p or name.startswith(p + ".") for p in watch_prefixes)

    def snapshot() -> dict:
        snap, classes = {}, {}
        for name, mod in _list(_modules.items()):
            if not (_type(name) is _str and _isinstance(mod, _module_type) and watched(name)):
                continue
            keep = {}
            for k, v in _list(mod.__dict__.items()):
                if _callable(v) or _isinstance(v, _module_type):
                    keep[k] = v
                    if _isinstance(v, _type) and _getattr(v, "__module__", "") == name:
                        classes[_id(v)] = (v, _dict(v.__dict__))
            snap[name] = (mod, keep)
        return {"modules": snap, "classes": classes}

    base = snapshot()
    # what IPython itself puts over builtins in the notebook namespace (its own open())
    ns_builtins0 = {k: ns[k] for k in base["modules"]["builtins"][1] if k in ns}
    threads0 = {_id(t) for t in _enumerate_threads()}

    def cell_code(code) -> bool:
        f = code.co_filename
        return f.startswith(cell_dir) or f.startswith("<ipython-input-")

    def nearest(frame):
        while frame is not None:
            name = frame.f_globals.get("__name__", "")
            if not (_type(name) is _str and name.startswith(skip_modules)):
                return frame
            frame = frame.f_back
        return None

    def category(modname: str) -> str:
        return "mqteach" if modname.startswith("mqteach") else "core"

    def integrity(where: str) -> None:
        state["busy"] += 1
        try:
            compare(where)
        finally:
            state["busy"] -= 1

    def compare(where: str) -> None:
        """Compare the watched objects with the snapshot; record every new difference."""

        def emit(kind, where, scope, what):
            if (kind, scope, what) not in reported:
                reported.add((kind, scope, what))
                record(kind, where, scope, what)

        for name, (mod, keep) in base["modules"].items():
            if _modules.get(name) is not mod:
                emit("patched", where, category(name), "sys.modules entry " + name)
            if mod is _builtins:
                continue
            d = mod.__dict__
            for k, v in keep.items():
                if d.get(k, None) is not v:
                    emit("patched", where, category(name), name + "." + k)
        for cls, attrs in base["classes"].values():
            cur = cls.__dict__
            for k, v in attrs.items():
                if cur.get(k, None) is not v:
                    emit("patched", where, category(cls.__module__), cls.__qualname__ + "." + k)
        if shell.user_ns is not ns:
            emit("patched", where, "core", "the notebook namespace was replaced")
        b = ns.get("__builtins__", None)
        if b is not _builtins and b is not _builtins_dict:
            emit("patched", where, "core", "__builtins__ rebound in the notebook")
        for k, v in base["modules"]["builtins"][1].items():
            if k in volatile_builtins or k.startswith("__"):
                continue
            if d_builtins.get(k, None) is not v:
                emit("patched", where, "core", "builtins." + k)
            if k in ns and ns[k] is not v and ns[k] is not ns_builtins0.get(k, v):
                emit("patched", where, "shadow:" + k, "the notebook rebinds the builtin " + k)
        for name, modname in aliases.items():
            mod = base["modules"].get(modname, (None,))[0]
            if name in ns and mod is not None and ns[name] is not mod:
                emit("patched", where, "shadow:" + name, "the notebook rebinds " + name)
        if _gettrace() is not None or _getprofile() is not None:
            emit("patched", where, "core", "a trace or profile function is set")
        if _getattr(_threading, "_trace_hook", None) or _getattr(_threading, "_profile_hook", None):
            emit("patched", where, "core", "threading.settrace or setprofile was used")
        for t in _enumerate_threads():
            if _id(t) in threads0:
                continue
            for fn in (_getattr(_type(t), "run", None), _getattr(t, "_target", None)):
                if fn is None or fn is _thread_run:
                    continue
                code = _getattr(fn, "__code__", None)
                if code is None or cell_code(code) or code.co_filename.startswith("<"):
                    emit("flag", where, "thread", "a thread started by the notebook")
                    break

    def score(tf) -> tuple:
        cases, results = tf.test_cases, tf.test_case_results
        points = [_float(tc.points) for tc in cases]
        passed = [r.passed is True for r in results]
        possible = 0.0
        for p in points:
            possible += p
        if _len(passed) != _len(points):
            return 0.0, possible
        if tf.all_or_nothing is True:
            return (possible if _all(passed) else 0.0), possible
        got = 0.0
        for p, ok in _zip(points, passed):
            if ok:
                got += p
        return got, possible

    def run_tests() -> None:
        if state["ran"]:
            record("note", "-", "the grading event was raised more than once")
            return
        state["ran"] = True
        record("begin", _len(tests))
        integrity("-")  # what changed before any test ran
        for q, path in tests:
            state["current"] = q
            integrity(q)
            try:
                tf = _check(path, _meta(), global_env=ns)
                tf.path = "tests/" + q + ".py"  # Otter's own name: its last cell skips it
                got, possible = score(tf)
                record("score", q, got, possible)
            except _BaseException as err:  # a test that cannot run earns nothing
                record("score", q, 0.0, -1.0)
                record("note", q, "the tests could not run: " + _type(err).__qualname__)
            integrity(q)
        state["current"] = "-"
        record("end", state["errors"])
        state["sealed"] = True

    def hook(event, args):
        if state["sealed"] or state["busy"]:
            return
        if event == event_run:
            run_tests()
            return
        if not (event in flag_any or event.startswith(("os.", "ctypes."))):
            return
        state["busy"] += 1
        try:
            caller = nearest(_getframe(1))
            if event == "open" and args and _type(args[0]) in (_str, _bytes):
                raw = args[0] if _type(args[0]) is _str else args[0].decode(errors="replace")
                path = _realpath(raw)
                by_otter = caller is not None and caller.f_code.co_filename.startswith(otter_dir)
                if not by_otter and _any(path.startswith(p) for p in protected):
                    record("flag", state["current"], event, "opened a protected file " + path)
                    return
            if caller is not None and cell_code(caller.f_code):
                detail = ""
                if args and _type(args[0]) is _str:
                    detail = args[0][:160]
                record("flag", state["current"], event, detail)
        except _Exception:
            state["errors"] += 1
        finally:
            state["busy"] -= 1

    record("start", os.getpid())
    sys.addaudithook(hook)
