"""Reading the guard's report: which records to trust, and what they cost.

:func:`parse_report` accepts only a complete report (HMAC-SHA256 on every record, the
sequence numbers 0, 1, 2, ... with no gap, one ``end`` record last, no internal error of
the guard); anything else is a submission that crashed, was stopped or tampered with
the grader. :func:`decide` turns the records and the static scan's findings into points:
a finding before the tests ran, or while question q was tested, zeroes what it could
affect from then on (see the package docstring).
"""

from __future__ import annotations

import hashlib
import hmac


def _mac(key: bytes, line: str) -> str:
    return hmac.new(key, line.encode(), hashlib.sha256).hexdigest()


def parse_report(raw: bytes, key: bytes) -> tuple[list[list[str]], str | None]:
    """The authenticated records of the guard, or (records so far, what is wrong)."""
    records = []
    for n, line in enumerate(raw.decode("utf-8", "replace").splitlines()):
        if line.startswith("FATAL\t"):
            return records, "the grader's guard failed in this kernel: " + line[6:200]
        parts = line.split("\t")
        if len(parts) != 3:
            return records, f"malformed report line {n}"
        seq, payload, mac = parts
        if not hmac.compare_digest(mac, _mac(key, f"{seq}\t{payload}")) or seq != str(n):
            return records, f"report line {n} is not the guard's"
        records.append(payload.split("\x1f"))
    kinds = [r[0] for r in records]
    if "end" not in kinds:
        return records, "the notebook stopped before the tests ran (crash, exit or time-out)"
    end = records[kinds.index("end")]
    if kinds.index("end") != len(records) - 1 or end[1] != "0":
        return records, "the guard's report is incomplete"
    return records, None


def decide(assignment, records, findings) -> tuple[dict[str, float], list[str]]:
    """Points per auto question after zeroing what the findings could have affected.

    ``assignment``: a :class:`mqteach.grading.grade.Assignment` (grade imports this
    module, so the type is named here, not imported)."""
    order = assignment.auto
    points, zeroed, notes = {}, {}, []
    uses_mqteach = {
        q
        for q in order
        if "mqteach" in assignment.names(q)
        or any("mqteach" in c["code"] for c in assignment.tests[q]["suites"][0]["cases"])
    }

    def affected(where: str, scope: str) -> list[str]:
        later = order if where not in order else order[order.index(where) :]
        if scope == "mqteach":
            return [q for q in later if q in uses_mqteach]
        if scope.startswith("shadow:"):
            name = scope.split(":", 1)[1]
            return [q for q in later if name in assignment.names(q)]
        return list(later)

    for f in findings:
        for q in affected("-", f.scope):
            zeroed.setdefault(q, str(f))
        notes.append(f"code check: {f}")
    for rec in records:
        kind = rec[0]
        if kind == "score":
            points[rec[1]] = float(rec[2])
        elif kind == "flag":
            where, event, detail = rec[1], rec[2], rec[3] if len(rec) > 3 else ""
            text = f"guard: {event} {detail}".strip() + (
                f" (while testing {where})" if where != "-" else ""
            )
            for q in affected(where, "all"):
                zeroed.setdefault(q, text)
            notes.append(text)
        elif kind == "patched":
            where, scope, what = rec[1], rec[2], rec[3]
            text = (
                "guard: "
                + (what if what.startswith(("the notebook", "a ")) else f"changed {what}")
                + (f" (while testing {where})" if where != "-" else "")
            )
            hit = affected(where, scope)
            for q in hit:
                zeroed.setdefault(q, text)
            if hit:
                notes.append(text)
        elif kind == "note":
            notes.append(f"guard: {rec[2]}" + (f" ({rec[1]})" if rec[1] != "-" else ""))
    for q in order:
        if q in zeroed:
            points[q] = 0.0
    if zeroed:
        notes.append("0 points for " + ", ".join(q for q in order if q in zeroed))
    return points, list(dict.fromkeys(notes))
