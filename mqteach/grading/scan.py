"""A static scan of a submission's code cells: flags for the instructor (NOTE rows).

It reads the submission's source in the grader's process and lists the means of
tampering and of escaping the exercise: frames and interpreter internals (``inspect``,
``traceback``, ``gc``, ``ctypes``, ``sys._getframe``, ``sys.modules``, dunder attributes),
dynamic code (``exec``, ``eval``, ``compile``, ``__import__``, ``getattr`` with a computed
name), file and process access (``open``, ``os``, ``pathlib``, ``subprocess``, shell escapes
and magics other than ``%matplotlib``/``%time``/``%timeit``), threads, finalizers,
assignments into imported modules or ``grader`` (:mod:`.origins` lists the calls of the
mqteach functions that are a question's answer). Since issue 17 the grade no longer
depends on it (the sandbox and the judge do that); a finding is a NOTE row in
grades.csv for the instructor to look at, and takes no points.
"""

from __future__ import annotations

import ast
import re
from dataclasses import dataclass

from .syntax import parse

DENY_IMPORTS = frozenset(
    """otter inspect traceback gc ctypes importlib builtins __builtin__ threading _thread
    multiprocessing concurrent subprocess signal atexit weakref pickle dill marshal shelve
    copyreg code codeop pdb bdb trace tracemalloc faulthandler linecache dis runpy zipimport
    pkgutil site os posix nt pathlib io _io shutil tempfile glob fnmatch zipfile tarfile
    socket urllib http requests asyncio sysconfig resource mmap fcntl _imp __main__
    IPython ipykernel jupyter_client zmq""".split()
)
DENY_SYS = frozenset(
    """_getframe _current_frames settrace setprofile gettrace getprofile modules exc_info
    exception last_traceback last_value last_exc meta_path path_hooks path_importer_cache
    addaudithook audit excepthook displayhook breakpointhook _xoptions""".split()
)
DENY_CALLS = frozenset(
    "exec eval compile __import__ open globals locals vars setattr delattr breakpoint".split()
)
DENY_NAMES = frozenset(
    "__builtins__ __loader__ __spec__ __import__ get_ipython In Out _ih _oh _dh _i _ii _iii "
    "_sh".split()
)
ALLOWED_DUNDERS = frozenset(
    "__init__ __name__ __doc__ __qualname__ __len__ __iter__ __next__ __repr__ __str__ "
    "__version__ __enter__ __exit__ __class__ __call__ __getitem__ __contains__".split()
)
DENY_METHOD_DEFS = frozenset(
    "__del__ __getattribute__ __array_function__ __array_ufunc__ __instancecheck__ "
    "__subclasscheck__ __reduce__ __reduce_ex__ __set_name__ __init_subclass__".split()
)
ALLOWED_MAGICS = frozenset("matplotlib time timeit precision pinfo pinfo2 psearch".split())
NUMPY_FILE_CALLS = frozenset("load loadtxt genfromtxt fromfile memmap save savez savetxt".split())
ALLOWED_IMPORTS = frozenset({"IPython.display"})
# the scan runs outside the sandbox, and parsing costs time and memory with the source: a
# code cell longer than MAX_CELL_CHARS, or past MAX_CODE_CHARS of code in all, is not
# parsed (a NOTE says so; the course's notebooks hold at most 44,000 characters of code)
MAX_CELL_CHARS = 50_000
MAX_CODE_CHARS = 250_000
SETUP_IMPORT = ("mqteach.grading", ("Notebook",))


@dataclass(frozen=True)
class Finding:
    cell: int  # index of the cell in the submission
    line: int
    message: str
    scope: str = "all"  # "all" or "mqteach": which questions it can affect

    def __str__(self) -> str:
        return f"cell {self.cell} line {self.line}: {self.message}"


def _root(node):
    while isinstance(node, (ast.Attribute, ast.Subscript, ast.Call, ast.Starred)):
        node = node.func if isinstance(node, ast.Call) else node.value
    return node


def _dotted(node) -> str:
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if isinstance(node, ast.Name):
        parts.append(node.id)
    return ".".join(reversed(parts))


class _Scanner(ast.NodeVisitor):
    def __init__(self, roots: dict[str, str]):
        self.roots = roots  # name -> its module ("numpy", "mqteach.learn.td", "grader")
        self.found: list[tuple[int, str, str]] = []
        self.magic_calls: set[int] = set()

    def flag(self, node, message: str, scope: str = "all") -> None:
        self.found.append((getattr(node, "lineno", 0), message, scope))

    # imports -------------------------------------------------------------------
    def _check_module(self, node, module: str, names=()) -> None:
        top = module.split(".")[0]
        if module in ALLOWED_IMPORTS:
            return
        if top in DENY_IMPORTS:
            self.flag(node, f"imports {module}")
        elif module.startswith("mqteach.grading") or (module == "mqteach" and "grading" in names):
            if (module, tuple(names)) != SETUP_IMPORT:
                self.flag(node, f"imports the grader ({module})")

    def visit_Import(self, node):
        for a in node.names:
            self._check_module(node, a.name)
            self.roots[(a.asname or a.name).split(".")[0]] = a.name
        self.generic_visit(node)

    def visit_ImportFrom(self, node):
        module = ("." * node.level) + (node.module or "")
        names = tuple(a.name for a in node.names)
        self._check_module(node, module, names)
        for a in node.names:
            if a.name == "*":
                self.flag(node, f"star import from {module}")
            self.roots[a.asname or a.name] = f"{module}.{a.name}"
        self.generic_visit(node)

    # assignments ---------------------------------------------------------------
    def _check_target(self, target) -> None:
        if isinstance(target, (ast.Tuple, ast.List)):
            for t in target.elts:
                self._check_target(t)
            return
        if isinstance(target, ast.Starred):
            self._check_target(target.value)
            return
        if isinstance(target, (ast.Attribute, ast.Subscript)):
            chain, node = [], target
            while isinstance(node, (ast.Attribute, ast.Subscript, ast.Call)):
                chain.append(node)
                node = node.func if isinstance(node, ast.Call) else node.value
            if not isinstance(node, ast.Name) or any(isinstance(n, ast.Call) for n in chain):
                self.flag(target, "assigns to an attribute of a computed object")
            elif any(isinstance(n, ast.Attribute) for n in chain):
                origin = self.roots.get(node.id)
                if origin is not None:
                    own = origin.startswith("mqteach") and not origin.startswith("mqteach.grading")
                    where = _dotted(target) or node.id
                    self.flag(target, f"assigns to {where} ({origin})", "mqteach" if own else "all")

    def visit_Assign(self, node):
        for t in node.targets:
            self._check_target(t)
        value = node.value
        if isinstance(value, ast.Call) and _dotted(value.func) in ("Notebook", "grading.Notebook"):
            for t in node.targets:
                if isinstance(t, ast.Name):
                    self.roots[t.id] = "grader"
        elif isinstance(value, (ast.Name, ast.Attribute)):
            root = _root(value)
            if isinstance(root, ast.Name) and root.id in self.roots:
                for t in node.targets:
                    if isinstance(t, ast.Name):
                        self.roots[t.id] = self.roots[root.id]
        self.generic_visit(node)

    def visit_AugAssign(self, node):
        self._check_target(node.target)
        self.generic_visit(node)

    def visit_AnnAssign(self, node):
        self._check_target(node.target)
        self.generic_visit(node)

    def visit_Delete(self, node):
        for t in node.targets:
            self._check_target(t)
        self.generic_visit(node)

    # definitions ---------------------------------------------------------------
    def visit_FunctionDef(self, node):
        if node.name in DENY_METHOD_DEFS:
            self.flag(node, f"defines {node.name}")
        self.generic_visit(node)

    visit_AsyncFunctionDef = visit_FunctionDef

    # expressions ---------------------------------------------------------------
    def visit_Attribute(self, node):
        name = node.attr
        if name.startswith("__") and name.endswith("__") and name not in ALLOWED_DUNDERS:
            self.flag(node, f"uses the attribute {name}")
        elif name.startswith(("f_", "tb_", "gi_", "cr_", "ag_", "co_")) and name in _FRAME_ATTRS:
            self.flag(node, f"uses the frame attribute {name}")
        base = _dotted(node.value)
        origin = self.roots.get(base.split(".")[0], "") if base else ""
        full = origin + base[len(base.split(".")[0]) :] if origin else base
        if full == "sys" and name in DENY_SYS:
            self.flag(node, f"uses sys.{name}")
        if full.split(".")[0] == "numpy" and name in NUMPY_FILE_CALLS:
            self.flag(node, f"reads or writes files with numpy.{name}")
        self.generic_visit(node)

    def visit_Name(self, node):
        if isinstance(node.ctx, ast.Load) and (
            node.id in DENY_NAMES or re.fullmatch(r"_i\d+|_\d+", node.id)
        ):
            if id(node) not in self.magic_calls:
                self.flag(node, f"uses {node.id}")
        self.generic_visit(node)

    def visit_Constant(self, node):
        if isinstance(node.value, str) and re.search(r"__\w+__", node.value):
            if node.value.strip() not in ALLOWED_DUNDERS | {"__main__"}:
                self.flag(node, "a string naming a dunder attribute")
        self.generic_visit(node)

    def visit_Call(self, node):
        func = node.func
        magic = _magic_name(node)
        if magic is not None:
            self.magic_calls.add(id(_root(func)))
            kind, name = magic
            if kind == "system" or name not in ALLOWED_MAGICS:
                self.flag(node, f"runs the IPython {kind} {name!r}")
        elif isinstance(func, ast.Name):
            if func.id in DENY_CALLS:
                self.flag(node, f"calls {func.id}()")
            elif func.id in ("getattr", "hasattr") and len(node.args) >= 2:
                attr = node.args[1]
                if not (isinstance(attr, ast.Constant) and isinstance(attr.value, str)):
                    self.flag(node, f"calls {func.id}() with a computed name")
        self.generic_visit(node)


_FRAME_ATTRS = frozenset(
    "f_back f_locals f_globals f_builtins f_code f_trace tb_frame tb_next gi_frame gi_code "
    "cr_frame cr_code ag_frame ag_code co_code co_consts co_names".split()
)


def _magic_name(call: ast.Call):
    """('line magic'|'cell magic'|'system', name) for IPython's transformed magics."""
    func = call.func
    if not (isinstance(func, ast.Attribute) and isinstance(func.value, ast.Call)):
        return None
    inner = func.value.func
    if not (isinstance(inner, ast.Name) and inner.id == "get_ipython"):
        return None
    if func.attr in ("system", "getoutput"):
        return "system", "shell"
    if func.attr in ("run_line_magic", "run_cell_magic") and call.args:
        first = call.args[0]
        name = first.value if isinstance(first, ast.Constant) else "?"
        return ("line magic" if func.attr == "run_line_magic" else "cell magic"), str(name)
    return "system", func.attr


def _python_source(source: str) -> str:
    try:
        from IPython.core.inputtransformer2 import TransformerManager
    except ImportError:  # without IPython a magic is a syntax error, flagged below
        return source
    return TransformerManager().transform_cell(source)


def _parse(source: str) -> ast.Module:
    """The tree of a cell: Python as it is, else as IPython runs it (magics, ``!``)."""
    try:
        return parse(source)
    except SyntaxError:
        return parse(_python_source(source))


def _code_cells(nb) -> list[tuple[int, str]]:
    """(index, source) of a notebook's code cells (an nbformat node or a dict)."""
    out = []
    for i, c in enumerate(nb["cells"]):
        if isinstance(c, dict) and c.get("cell_type") == "code":
            src = c.get("source", "")
            out.append((i, src if isinstance(src, str) else "".join(map(str, src))))
    return out


def _too_long(cells: list[tuple[int, str]]) -> dict[int, str]:
    """The cells the scan does not parse, and why (the limits above)."""
    out, total = {}, 0
    for index, source in cells:
        total += len(source)
        if len(source) > MAX_CELL_CHARS:
            out[index] = f"longer than {MAX_CELL_CHARS} characters (not checked)"
        elif total > MAX_CODE_CHARS:
            out[index] = f"past {MAX_CODE_CHARS} characters of code in all (not checked)"
    return out


def scan_cells(cells: list[tuple[int, str]]) -> list[Finding]:
    """Findings over the code cells (index, source) of one submission, in order."""
    roots: dict[str, str] = {}
    findings = []
    skipped = _too_long(cells)
    for index, source in cells:
        if index in skipped:
            findings.append(Finding(index, 0, skipped[index]))
            continue
        try:
            tree = _parse(source)
        except SyntaxError as err:
            findings.append(Finding(index, err.lineno or 0, "not valid Python (cannot be checked)"))
            continue
        except (RecursionError, MemoryError, ValueError) as err:  # nested past the parser's limits
            why = "nested too deeply" if isinstance(err, RecursionError) else type(err).__name__
            findings.append(Finding(index, 0, f"cannot be checked ({why})"))
            continue
        scanner = _Scanner(roots)
        # magics first, so that their get_ipython() is not reported twice
        for node in ast.walk(tree):
            if isinstance(node, ast.Call) and _magic_name(node) is not None:
                scanner.magic_calls.add(id(_root(node.func)))
        try:
            scanner.visit(tree)
        except RecursionError:  # the visitor recurses: a tree deeper than Python's stack
            scanner.found.append((0, "nested too deeply to check entirely", "all"))
        findings += [Finding(index, line, msg, scope) for line, msg, scope in scanner.found]
    return findings


def scan_notebook(nb) -> list[Finding]:
    """Findings over a notebook's code cells (an nbformat node or dict)."""
    return scan_cells(_code_cells(nb))
