"""The wire format between the judge and the sandboxed runner: plain JSON, nothing else.

What crosses: ``None``, ``bool``, ``int``, ``float`` (``nan``/``inf`` spelled out, never
JSON's non-standard ``NaN``), ``str``, lists (tuples become lists), dicts with string
keys, numpy arrays of booleans, integers or floats (dtype, shape and the little-endian
bytes in base64), numpy scalars (as the Python number), and :class:`~.spec.Build`
descriptions. Everything else is refused when encoding (:class:`PlainError`), so an
answer the runner cannot send is an error for that case, not a pickle.

Decoding is :func:`json.loads` and :func:`numpy.frombuffer` on checked sizes: it never
imports, calls or constructs anything named by the data. :func:`loads` bounds the text,
the nesting depth, the number of items and the bytes of the arrays.
"""

from __future__ import annotations

import base64
import json
import math
from typing import Any

import numpy as np

from .spec import Build

TAG = "__mq__"
DTYPES = frozenset(
    "bool int8 int16 int32 int64 uint8 uint16 uint32 uint64 float16 float32 float64".split()
)
MAX_TEXT = 64 * 2**20  # characters of one document
MAX_DEPTH = 32
MAX_ITEMS = 2_000_000  # list items, dict entries and array elements of one document
MAX_ARRAY_BYTES = 256 * 2**20


class PlainError(ValueError):
    """A value that is not plain data, or a document that breaks the limits."""


def _float(x: float):
    if math.isfinite(x):
        return x
    return {TAG: "float", "value": "nan" if math.isnan(x) else ("inf" if x > 0 else "-inf")}


def encode(value: Any, _depth: int = 0) -> Any:
    """``value`` as JSON-ready data (see the module docstring), or :class:`PlainError`."""
    if _depth > MAX_DEPTH:
        raise PlainError(f"nested deeper than {MAX_DEPTH} levels")
    if value is None or isinstance(value, bool | str):
        return value
    if isinstance(value, int):
        return int(value)
    if isinstance(value, float):
        return _float(float(value))
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return _float(float(value))
    if isinstance(value, np.ndarray):
        dtype = value.dtype
        if dtype.name not in DTYPES:
            raise PlainError(f"arrays of {dtype} cannot be sent (booleans, integers, floats)")
        data = np.ascontiguousarray(value, dtype=dtype.newbyteorder("<"))
        return {
            TAG: "ndarray",
            "dtype": dtype.name,
            "shape": [int(n) for n in value.shape],
            "data": base64.b64encode(data.tobytes()).decode("ascii"),
        }
    if isinstance(value, Build):
        return {TAG: "build", "kind": str(value.kind), "args": encode(dict(value.args), _depth + 1)}
    if isinstance(value, list | tuple):
        return [encode(v, _depth + 1) for v in value]
    if isinstance(value, dict):
        out = {}
        for k, v in value.items():
            if not isinstance(k, str):
                raise PlainError(f"dict keys must be strings, got {type(k).__name__}")
            if k == TAG:
                raise PlainError(f"the key {TAG!r} is reserved")
            out[k] = encode(v, _depth + 1)
        return out
    raise PlainError(
        f"values of type {type(value).__name__} cannot be sent (plain values and arrays only)"
    )


def dumps(value: Any) -> str:
    """One line of JSON (no NaN/Infinity literals, no newline inside)."""
    return json.dumps(encode(value), allow_nan=False, separators=(",", ":"))


class _Budget:
    def __init__(self, items: int, array_bytes: int):
        self.items, self.array_bytes = items, array_bytes

    def take(self, n: int, nbytes: int = 0) -> None:
        self.items -= n
        self.array_bytes -= nbytes
        if self.items < 0:
            raise PlainError(f"more than {MAX_ITEMS} items")
        if self.array_bytes < 0:
            raise PlainError("the arrays are larger than allowed")


def _reject_constant(name: str):
    raise PlainError(f"{name} is not plain JSON (non-finite floats are tagged)")


def _decode(obj: Any, depth: int, budget: _Budget) -> Any:
    if depth > MAX_DEPTH:
        raise PlainError(f"nested deeper than {MAX_DEPTH} levels")
    if obj is None or isinstance(obj, bool | int | float | str):
        return obj
    if isinstance(obj, list):
        budget.take(len(obj))
        return [_decode(v, depth + 1, budget) for v in obj]
    if not isinstance(obj, dict):  # pragma: no cover - json gives nothing else
        raise PlainError(f"unexpected {type(obj).__name__}")
    budget.take(len(obj))
    tag = obj.get(TAG)
    if tag is None:
        return {k: _decode(v, depth + 1, budget) for k, v in obj.items()}
    if tag == "float":
        value = obj.get("value")
        if value not in ("nan", "inf", "-inf") or len(obj) != 2:
            raise PlainError(f"bad tagged float {obj!r:.80}")
        return float(value)
    if tag == "build":
        kind, args = obj.get("kind"), obj.get("args")
        if not isinstance(kind, str) or not isinstance(args, dict) or len(obj) != 3:
            raise PlainError("bad Build description")
        return Build(kind, _decode(args, depth + 1, budget))
    if tag == "ndarray":
        dtype, shape, data = obj.get("dtype"), obj.get("shape"), obj.get("data")
        if dtype not in DTYPES or len(obj) != 4 or not isinstance(data, str):
            raise PlainError(f"bad array (dtype {dtype!r})")
        if not isinstance(shape, list) or len(shape) > MAX_DEPTH:
            raise PlainError("bad array shape")
        if not all(isinstance(n, int) and not isinstance(n, bool) and n >= 0 for n in shape):
            raise PlainError(f"bad array shape {shape!r:.80}")
        size = math.prod(shape)
        dt = np.dtype(dtype).newbyteorder("<")
        budget.take(size, size * dt.itemsize)
        try:
            raw = base64.b64decode(data.encode("ascii"), validate=True)
        except (ValueError, UnicodeEncodeError):
            raise PlainError("bad array data (not base64)") from None
        if len(raw) != size * dt.itemsize:
            raise PlainError(f"array data of {len(raw)} bytes for shape {shape} of {dtype}")
        return np.frombuffer(raw, dtype=dt).reshape(shape).astype(dtype)
    raise PlainError(f"unknown tag {tag!r:.40}")


def loads(
    text: str | bytes,
    max_text: int = MAX_TEXT,
    max_items: int = MAX_ITEMS,
    max_array_bytes: int = MAX_ARRAY_BYTES,
) -> Any:
    """Decode one document of :func:`dumps`; :class:`PlainError` for anything else."""
    if len(text) > max_text:
        raise PlainError(f"a document of {len(text)} characters (at most {max_text})")
    if isinstance(text, bytes):
        try:
            text = text.decode("utf-8")
        except UnicodeDecodeError:
            raise PlainError("not UTF-8") from None
    try:
        obj = json.loads(text, parse_constant=_reject_constant)
    except PlainError:
        raise
    except (ValueError, RecursionError) as err:
        raise PlainError(f"not JSON: {str(err)[:80]}") from None
    return _decode(obj, 0, _Budget(max_items, max_array_bytes))
