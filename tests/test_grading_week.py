"""An instructor's week (issue 27, items 1-4) on a class-sized batch.

64 generated submissions of the fixture assignment (tests/_class.py: full marks, blanks,
partial, hostile, renamed copies, late ones), read as data by ``mqteach written`` and the
similarity check, and graded by the judge's outcomes for the feedback and the
gradebook; five real ones go through ``mqteach grade --feedback --merge-written`` in the
sandbox. Numbers are checked exactly.
"""

from __future__ import annotations

import csv
import html
import json
import math
from pathlib import Path

import nbformat
import pytest
from _class import SECRET, batch, disguise, helper_code
from _grading import FIXTURE, assigned, autograder, replace_answer, solution, student

import mqteach.grading.grade as grade_module
from mqteach.cli import main
from mqteach.grading import cells, feedback, gradebook, similarity, written
from mqteach.grading.grade import load_assignments, write_rows
from mqteach.grading.outcome import TOTAL
from mqteach.grading.review import finish

pytestmark = [pytest.mark.xdist_group("grading")]


@pytest.fixture(scope="module")
def known():
    return load_assignments(autograder())


@pytest.fixture(scope="module")
def klass(tmp_path_factory):
    folder = tmp_path_factory.mktemp("class")
    return folder, batch(folder, 64)


def _rows(members, known) -> list[dict]:
    return [row for m in members for row in m.outcome.rows(known[FIXTURE])]


def _read(path: Path) -> list[dict]:
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def _fill(src: Path, dest: Path, points) -> list[dict]:
    rows = _read(src)
    for i, r in enumerate(rows):
        r["points"], r["comment"] = points(i, r)
    with open(dest, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=written.COLUMNS)
        w.writeheader()
        w.writerows(rows)
    return rows


# ----- item 2: written answers across the class ----------------------------------------


def test_written_pages_show_every_answer_once_escaped_in_a_stable_order(klass, tmp_path):
    folder, members = klass
    out = tmp_path / "w"
    args = ["written", str(folder), "--out", str(out), "--autograder", str(autograder())]
    assert main([*args, "--notebooks", str(assigned() / "notebooks")]) == 0
    page = (out / f"{FIXTURE}_q5.html").read_text()
    labels = sorted(m.label for m in members)
    positions = [page.index(f'id="{label}"') for label in labels]
    assert positions == sorted(positions) and len(positions) == 64  # every one, in order
    blanks = sum(not m.written for m in members)
    assert blanks == 7 and page.count('<p class="blank">not answered</p>') == blanks
    assert f"64 submissions, {blanks} not answered; 2 points" in page
    assert "Why does <code>floor_mean</code> never go below" in page  # the prompt
    # hostile HTML is text, math stays TeX, Markdown is rendered
    assert (
        "<script>" not in page
        and "<iframe" not in page
        and "onerror=" not in page.replace("onerror=&quot;", "")
    )
    assert "&lt;script&gt;window.pwned = 1&lt;/script&gt;" in page
    assert 'href="javascript' not in page and "default-src 'none'" in page
    assert '<span class="math">\\(\\frac{1}{n}\\sum_i \\max(x_i, lo) \\ge lo\\)</span>' in page
    assert "<li>each term is raised</li>" in page
    sheet = _read(out / "written.csv")
    assert [r["submission"] for r in sheet] == labels
    assert {(r["notebook"], r["question"], r["points"], r["comment"]) for r in sheet} == {
        (FIXTURE, "q5", "", "")
    }
    again = tmp_path / "again"
    main([*args[:3], str(again), *args[4:], "--notebooks", str(assigned() / "notebooks")])
    assert (again / f"{FIXTURE}_q5.html").read_text() == page  # the same bytes every run


def test_anonymous_pages_hide_names_and_the_key_maps_back(klass, tmp_path, known):
    folder, members = klass
    out = tmp_path / "anon"
    pages, problems = written.write_pages([folder], out, known, None, anonymous=True)
    assert problems == []
    text = (out / f"{FIXTURE}_q5.html").read_text() + (out / "written.csv").read_text()
    assert not any(m.name in text or m.student in text for m in members)
    key = dict(csv.reader(open(out / "written-key.csv")))
    assert len(key) == 65 and key["id"] == "submission"
    ids = sorted(k for k in key if k != "id")
    assert ids == [f"A{i:03d}" for i in range(1, 65)]
    assert sorted(key[i] for i in ids) == sorted(m.label for m in members)
    assert [key[i] for i in ids] != sorted(key[i] for i in ids)  # not alphabetical
    # graded anonymously, merged by name
    filled = out / "written.csv"
    _fill(filled, filled, lambda i, r: ("2", "complete"))
    submissions = {m.label: FIXTURE for m in members}
    marks = written.read_marks(filled, submissions, known)
    assert marks == {m.label: {"q5": (2.0, "complete")} for m in members}


@pytest.mark.parametrize(
    "row, message",
    [
        ({"points": "3"}, "points 3 outside [0, 2]"),
        ({"points": "-0.5"}, "points -0.5 outside [0, 2]"),
        ({"points": "nan"}, "points nan outside [0, 2]"),
        ({"points": "two"}, "points 'two' is not a number"),
        ({"question": "q1"}, "'q1' is not a written question of 90_fixture (written: q5)"),
        ({"question": "q9"}, "'q9' is not a written question"),
        ({"notebook": "01_the_mdp"}, "that submission is '90_fixture', not '01_the_mdp'"),
        ({"submission": "nobody.ipynb"}, "no graded submission is called 'nobody.ipynb'"),
    ],
)
def test_a_bad_written_csv_names_the_row(klass, known, tmp_path, row, message):
    folder, members = klass
    written.write_pages([folder], tmp_path / "w", known)
    bad = tmp_path / "bad.csv"
    _fill(tmp_path / "w" / "written.csv", bad, lambda i, r: ("1", "") if i != 7 else ("1", ""))
    rows = _read(bad)
    rows[7].update(row)
    with open(bad, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=written.COLUMNS)
        w.writeheader()
        w.writerows(rows)
    with pytest.raises(written.MarksError) as err:
        written.read_marks(bad, {m.label: FIXTURE for m in members}, known)
    assert f"{bad} row 9 (" in str(err.value) and message in str(err.value)


def test_a_bad_written_csv_stops_grade_before_grading_with_exit_2(
    klass, tmp_path, capsys, monkeypatch
):
    folder, members = klass
    bad = tmp_path / "written.csv"
    bad.write_text(
        f"submission,notebook,question,points,comment\n{members[0].label},{FIXTURE},q5,5,\n"
    )
    graded = []
    monkeypatch.setattr(grade_module, "grade", lambda *a, **k: graded.append(a) or [])
    code = main(["grade", str(folder), "--out", str(tmp_path / "g.csv"), "--autograder",
                 str(autograder()), "--merge-written", str(bad)])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2 and f"{bad} row 2 (" in err and "points 5 outside [0, 2]" in err
    assert graded == [] and not (tmp_path / "g.csv").exists()  # nothing graded, no sandbox run
    dup = tmp_path / "dup.csv"
    line = f"{members[0].label},{FIXTURE},q5,1,\n"
    dup.write_text("submission,notebook,question,points,comment\n" + line + line)
    with pytest.raises(written.MarksError, match="row 3 .*a second row"):
        written.read_marks(dup, {m.label: FIXTURE for m in members}, load_assignments(autograder()))
    cols = tmp_path / "cols.csv"
    cols.write_text("who,points\nx,1\n")
    with pytest.raises(written.MarksError, match="the columns must be submission, notebook"):
        written.read_marks(cols, {}, {})


def test_merge_puts_the_points_in_the_manual_rows_and_a_total_and_is_idempotent(klass, known):
    _, members = klass
    rows = _rows(members, known)
    marks = {m.label: {"q5": (0.5 * (k % 5), f"c{k}")} for k, m in enumerate(members) if k % 4}
    merged = written.merge(rows, marks, known)
    assert written.merge(merged, marks, known) == merged  # merging again changes nothing
    by = {}
    for r in merged:
        by.setdefault(r["submission"], {})[r["question"]] = r
    for k, m in enumerate(members):
        mine = by[m.label]
        auto = sum(m.outcome.points.values())
        got = 0.5 * (k % 5) if k % 4 else 0.0
        assert mine["q5 (manual)"]["points"] == (written._num(got) if k % 4 else "")
        assert float(mine[written.TOTAL_WRITTEN]["points"]) == auto + got
        assert mine[written.TOTAL_WRITTEN]["possible"] == 10 and mine[TOTAL]["possible"] == 8
    # the combined total comes before TOTAL (auto-graded), which stays last (for --resume)
    first = [r["question"] for r in merged if r["submission"] == members[0].label]
    assert first[-2:] == [written.TOTAL_WRITTEN, TOTAL]


# ----- item 1: feedback --------------------------------------------------------------------


def test_feedback_pages_for_the_class_say_what_was_lost_and_never_a_hidden_value(
    klass, known, tmp_path
):
    _, members = klass
    fb = feedback.Writer(tmp_path / "fb")
    fb.prepare([m.label for m in members])
    for m in reversed(members):  # any order of completion gives the same names
        fb(m.outcome, known[FIXTURE])
    marks = {m.label: {"q5": (1.5, "clear <b>but</b> short")} for m in members[:10]}
    assert fb.render([m.label for m in members], marks) == []
    for k, m in enumerate(members):
        stem = Path(m.label).stem
        page = (tmp_path / "fb" / f"{stem}.html").read_text()
        md = (tmp_path / "fb" / f"{stem}.md").read_text()
        auto = sum(m.outcome.points.values())
        total = auto + (1.5 if k < 10 else 0)
        assert (
            f"<strong>Total: {total:g} / 10</strong>" in page and f"**Total: {total:g} / 10**" in md
        )
        assert ("not graded yet" in page) == (k >= 10)
        for text in (page, md):
            assert SECRET not in text and "expected" not in text.replace("expected value", "")
            assert "rng.integers(1, 7, size=n)" not in text  # a check's own reason
        if m.kind == "partial":
            assert (
                "test 1 of 1, case 2: the answer does not pass the test's check. Hint: draw"
                in html.unescape(page)
            )
            assert 'q3</td><td class="num lost">0 / 2' in page
        if m.kind == "hostile":
            assert "test 1 of 1, case 5: raised ValueError" in page
            assert "cell 3 of your notebook raised ValueError when the grader ran it" in page
            assert "the notebook stopped after 3 of 99 answers (it exited)" in page
        if m.kind == "blank":
            assert md.count("the answer has the wrong form") == 4
        if k < 10:
            assert "Comment:</strong> clear &lt;b&gt;but&lt;/b&gt; short" in page
    rep = json.loads((tmp_path / "fb" / f"{Path(members[3].label).stem}.json").read_text())
    assert rep["questions"][2] == {
        "name": "q3",
        "possible": 2.0,
        "points": 0.0,
        "kind": "auto",
        "lost": [
            {
                "test": 1,
                "tests": 1,
                "case": 2,
                "what": "the answer does not pass the test's check",
                "hint": "draw all n rolls with one call of rng.integers",
            }
        ],
    }


def test_public_reasons_keep_only_the_kind_of_failure():
    pr = feedback.public_reason
    assert pr(f"raised KeyError: {SECRET}", False) == "raised KeyError"
    assert pr(f"raised <b>{SECRET}</b>", False) == "raised an exception"
    assert pr("raised NameError: the notebook defines no function 'f'", False).startswith(
        "raised NameError: is the function"
    )
    assert pr("raised time limit", False) == "the call ran out of time"
    assert (
        pr("shape (3,) expected, got (4,)", False) == "the answer differs from the expected value"
    )
    assert (
        pr("drift (1, 0) expected, got (0, 1)", True) == "the answer does not pass the test's check"
    )
    assert pr("the answer has the wrong form: an integer in [0, 5] expected, got 7", False) == (
        "the answer has the wrong form (not the type, shape, dtype or range asked for)"
    )
    assert pr("no answer (the runner stopped before this case)", False).startswith("no answer")


def test_gradescope_results_say_what_the_feedback_says(klass, known):
    from mqteach.grading.gradescope import results

    _, members = klass
    hostile = next(m for m in members if m.kind == "hostile")
    out = results(hostile.outcome, known[FIXTURE], "test")
    tests = {t["name"]: t for t in out["tests"]}
    assert tests["q2"]["output"] == (
        "test 1 of 1, case 5: raised ValueError. Hint: raise each value to lo first"
    )
    assert tests["q1"]["output"] == "every case passed" and out["score"] == 5
    visible = json.dumps([t for t in out["tests"] if t["visibility"] == "visible"])
    assert SECRET not in visible and SECRET not in out["output"]
    assert "the notebook stopped after 3 of 99 answers (it exited)" in out["output"]
    assert SECRET in tests["Notes for the instructor"]["output"]  # the instructor's, hidden
    partial = next(m for m in members if m.kind == "partial")
    q3 = {t["name"]: t for t in results(partial.outcome, known[FIXTURE], "x")["tests"]}["q3"]
    assert "rng.integers(1, 7" not in q3["output"] and "Hint: draw all n rolls" in q3["output"]


def test_a_submission_graded_without_feedback_is_named_not_skipped_silently(tmp_path):
    fb = feedback.Writer(tmp_path / "fb")
    assert fb.render(["earlier/run.ipynb"], {}) == ["earlier/run.ipynb"]
    assert not (tmp_path / "fb" / "run.html").exists()


def test_two_submissions_with_the_same_file_name_get_two_pages(tmp_path):
    taken: set[str] = set()
    a = feedback.file_stem("a/hw.ipynb", taken)
    b = feedback.file_stem("b/hw.ipynb", taken)
    assert a == "hw" and b.startswith("hw-") and len(b) == 11


# ----- item 3: the gradebook ---------------------------------------------------------------


def _roster(path: Path, members) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["Student", "ID", "SIS User ID", "SIS Login ID", "Section", "Ignored"])
        w.writerow(["    Points Possible", "", "", "", "", "10"])
        for m in members:
            w.writerow([f"Name, {m.name}", m.student, f"S{m.student}", m.name, "L01", ""])
        w.writerow(["Late, Never", "999", "S999", "never", "L02", ""])


def test_gradebook_of_the_class_with_a_roster_and_a_late_policy(klass, known, tmp_path):
    _, members = klass
    rows = _rows(members, known)
    marks = {m.label: {"q5": (2.0, "")} for m in members}
    grades = tmp_path / "grades.csv"
    write_rows(grades, written.merge(rows, marks, known))
    _roster(tmp_path / "roster.csv", members)
    deadline = "2026-03-01T23:59:00+00:00"
    times = tmp_path / "times.csv"
    from datetime import datetime, timedelta

    due = datetime.fromisoformat(deadline)
    with open(times, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["submission", "time"])
        for m in members:
            when = due + timedelta(hours=m.late_hours) if m.late_hours else due - timedelta(hours=1)
            w.writerow([Path(m.label).name, when.isoformat().replace("+00:00", "Z")])
    out = tmp_path / "gradebook.csv"
    code = main(["gradebook", str(grades), "--out", str(out), "--roster", str(tmp_path / "roster.csv"),
                 "--times", str(times), "--deadline", deadline, "--late-penalty", "10%/day",
                 "--late-cap", "30%"])  # fmt: skip
    assert code == 0
    table = list(csv.reader(open(out)))
    assert table[0] == [
        "Student",
        "ID",
        "SIS User ID",
        "SIS Login ID",
        "Section",
        FIXTURE,
        "Final Points",
    ]
    assert table[1] == ["    Points Possible", "", "", "", "", "10", "10"]
    assert len(table) == 2 + 65
    by = {r[1]: r for r in table[2:]}
    assert by["999"][5:] == ["", "0"]  # on the roster, no submission: left empty
    late = {m.student: m.late_hours for m in members if m.late_hours}
    assert sorted(set(late.values())) == [2.0, 25.0, 49.0, 130.0]
    for m in members:
        auto = sum(m.outcome.points.values())
        pct = {0.0: 0, 2.0: 10, 25.0: 20, 49.0: 30, 130.0: 30}[m.late_hours]
        want = (auto + 2.0) * (1 - pct / 100)
        assert math.isclose(float(by[m.student][5]), want), (m.kind, m.late_hours)
        assert by[m.student][:5] == [f"Name, {m.name}", m.student, f"S{m.student}", m.name, "L01"]
    report = list(csv.DictReader(open(tmp_path / "gradebook-late.csv")))
    assert len(report) == len(late)
    assert {(r["penalty %"], r["points"], r["scored"]) for r in report} >= {("20", "10", "8")}


def test_gradebook_without_roster_reads_canvas_names_and_takes_the_best_submission(tmp_path, known):
    assignment = known[FIXTURE]
    from mqteach.grading.outcome import Outcome

    subs = {
        f"smithjane_17_1_{FIXTURE}.ipynb": 5.0,
        f"smithjane_LATE_17_2_{FIXTURE}.ipynb": 7.0,  # resubmitted: the better one counts
        f"doejohn_18_3_{FIXTURE}.ipynb": 8.0,
    }
    rows = []
    for label, pts in subs.items():
        rows += Outcome(label, FIXTURE, {"q1": min(pts, 2), "q2": max(0, min(3, pts - 2)),
                                         "q3": max(0, min(2, pts - 5)), "q4": max(0, pts - 7)}).rows(assignment)  # fmt: skip
    grades = tmp_path / "g.csv"
    write_rows(grades, rows)
    header, table, late = gradebook.build(gradebook.read_grades([grades]))
    assert header[-2:] == [FIXTURE, "Final Points"] and late == []
    assert table[1:] == [["doejohn", "18", "", "", "", 8, 8], ["smithjane", "17", "", "", "", 7, 7]]
    assert gradebook.student_key(f"{FIXTURE}__jsmith.ipynb", FIXTURE) == "jsmith"
    assert gradebook.student_key(f"jsmith-{FIXTURE}-submission.ipynb", FIXTURE) == "jsmith"
    import re

    pat = re.compile(r"^(?P<student>[a-z]+)_")
    assert gradebook.student_key(f"jsmith_{FIXTURE}.ipynb", FIXTURE, pat) == "jsmith"
    odd = tmp_path / "odd.csv"
    write_rows(odd, Outcome(f"{FIXTURE}.ipynb", FIXTURE, {}).rows(assignment))
    with pytest.raises(gradebook.GradebookError, match="the file name gives no student"):
        gradebook.build(gradebook.read_grades([odd]))
    roster = tmp_path / "r.csv"
    roster.write_text("Student,ID\nSomeone,1\n")
    code = main(
        ["gradebook", str(grades), "--out", str(tmp_path / "x.csv"), "--roster", str(roster)]
    )
    assert code == 2


def test_late_policy_arguments_are_checked(tmp_path):
    P = gradebook.LatePolicy
    assert P.parse_penalty("10%/day") == (10.0, 24.0) and P.parse_penalty("2.5 %/hour") == (
        2.5,
        1.0,
    )
    for bad in ("10", "10%/week", "150%/day", "-1%/day"):
        with pytest.raises(ValueError, match="--late-penalty must be"):
            P.parse_penalty(bad)
    with pytest.raises(ValueError, match="--late-cap must be"):
        P.parse_cap("101%")
    due = gradebook.parse_time("2026-03-01T12:00:00Z", "t")
    policy = P({"*": due}, 10.0, 24.0, 100.0)
    assert policy.penalty("x", gradebook.parse_time("2026-03-01T12:00:00Z", "t")) == (0.0, 0.0)
    assert policy.penalty("x", gradebook.parse_time("2026-03-01T12:00:01Z", "t"))[1] == 10.0
    assert policy.penalty("x", gradebook.parse_time("2026-03-02T12:00:00Z", "t"))[1] == 10.0
    assert policy.penalty("x", gradebook.parse_time("2026-03-02T12:00:01Z", "t"))[1] == 20.0
    with pytest.raises(gradebook.GradebookError, match="time zone"):
        policy.penalty("x", gradebook.parse_time("2026-03-02T12:00:00", "t"))
    with pytest.raises(gradebook.GradebookError, match="is not an ISO 8601 time"):
        gradebook.parse_time("tomorrow", "--deadline")
    g = tmp_path / "g.csv"
    g.write_text("submission,notebook,question,points,possible\n")
    assert (
        main(["gradebook", str(g), "--out", str(tmp_path / "o.csv"), "--deadline", "2026-01-01"])
        == 2
    )


# ----- item 4: similarity --------------------------------------------------------------------


def test_renaming_and_reformatting_change_no_token():
    gen = __import__("numpy").random.default_rng(3)
    code = helper_code(gen, 1)
    assert similarity.tokens(code) == similarity.tokens(disguise(code))
    assert similarity.fingerprints([code]) == similarity.fingerprints([disguise(code)])
    assert similarity.tokens("x = np.mean(a)  # c\n") == [
        "V",
        "=",
        "V",
        ".",
        "mean",
        "(",
        "V",
        ")",
        ";",
    ]
    assert similarity.tokens("def f(:\n  %magic\n") == ["def", "V", "(", ":"]  # partial, no raise
    assert similarity.tokens("x = 'a' 'b' f'{y}'\n") == ["V", "=", "S", ";"]
    # f-strings are one string on every Python (3.12+ tokenizes their parts)
    assert similarity.tokens("z = f'a{f\"{q}\"}b' + 1\n") == ["V", "=", "S", "+", "N", ";"]


def test_similarity_finds_exactly_the_copies_of_the_class(klass, known, tmp_path):
    folder, members = klass
    labels = {m.label: FIXTURE for m in members}
    pairs, problems = similarity.find_pairs(labels, assigned() / "notebooks", 0.8)
    assert problems == []
    copies = {frozenset((m.label, m.copy_of)) for m in members if m.copy_of}
    assert len(copies) == 6
    assert {frozenset((p.a, p.b)) for p in pairs} == copies
    assert all(p.score == 1.0 for p in pairs)  # renamed and reformatted: the same tokens
    # the handed-out code is no one's: two untouched student versions match only without it
    for k in (1, 2):
        nbformat.write(student(), tmp_path / f"untouched{k}_{FIXTURE}.ipynb")
    more = {**labels, **{str(tmp_path / f"untouched{k}_{FIXTURE}.ipynb"): FIXTURE for k in (1, 2)}}
    assert similarity.find_pairs(more, assigned() / "notebooks", 0.8)[0] == pairs
    import numpy as np

    gen = np.random.default_rng(1)
    handout = similarity.fingerprints([helper_code(gen, 0), helper_code(gen, 1)])
    own = [similarity.fingerprints([helper_code(gen, k)]) for k in (2, 3)]
    prints = {"a": handout | own[0], "b": handout | own[1]}
    assert [(p.a, p.b) for p in similarity.similar(prints, set(), 0.5)] == [("a", "b")]
    assert similarity.similar(prints, handout, 0.5) == []
    why = similarity.find_pairs(more, tmp_path / "none", 0.8)[1]
    assert "no released notebook" in why[0]
    # NOTE rows in both submissions, before the totals; no points change
    rows = finish(
        _rows(members, known), None, known, similarity=0.8, notebooks_dir=assigned() / "notebooks"
    )
    notes = [r for r in rows if r["question"].startswith("NOTE: similarity")]
    assert len(notes) == 12 and all(r["points"] == "" for r in notes)
    a, b = sorted(next(iter(copies)))
    assert any(r["submission"] == a and f"1.00 with {b}" in r["question"] for r in notes)
    assert [r for r in rows if not r["question"].startswith("NOTE: similarity")] == _rows(
        members, known
    )
    assert finish(rows, None, known, similarity=0.8, notebooks_dir=assigned() / "notebooks") == rows


def test_similarity_of_200_submissions_is_counted_through_the_index(tmp_path):
    import numpy as np

    gen = np.random.default_rng(5)
    prints = {f"s{k}": similarity.fingerprints([helper_code(gen, k)]) for k in range(200)}
    prints["copy"] = similarity.fingerprints([disguise(helper_code(np.random.default_rng(9), 0))])
    prints["orig"] = similarity.fingerprints([helper_code(np.random.default_rng(9), 0)])
    found = similarity.similar(prints, set(), 0.8)
    assert [(p.a, p.b, p.score) for p in found] == [("copy", "orig", 1.0)]
    with pytest.raises(ValueError, match="threshold must be in"):
        similarity.similar(prints, set(), 0.0)


# ----- the real path: a handful through the sandbox -------------------------------------------


@pytest.mark.slow
def test_grade_with_feedback_and_written_marks_through_the_judge(tmp_path, capsys):
    subs = tmp_path / "subs"
    subs.mkdir()
    from _class import HOSTILE, written_cell

    sol = written_cell(solution(), "Each term is at least $lo$.")
    nbformat.write(sol, subs / f"smithjane_11_1_{FIXTURE}.ipynb")
    nbformat.write(student(), subs / f"doejohn_12_2_{FIXTURE}.ipynb")
    wrong = replace_answer(sol, "q3", "def roll(rng, n):\n    return rng.integers(1, 6, n)")
    nbformat.write(wrong, subs / f"roejim_13_3_{FIXTURE}.ipynb")
    leak = replace_answer(sol, "q2", "def floor_mean(xs, lo):\n    raise ValueError(f'LEAK{xs!r}')")
    nbformat.write(written_cell(leak, HOSTILE), subs / f"evilbob_14_4_{FIXTURE}.ipynb")
    copied = replace_answer(sol, "q2", disguise("def floor_mean(xs, lo):\n    vals = [max(float(a), lo) for a in xs]\n    acc = 0\n    for v in vals:\n        acc += v\n    return acc / len(vals)"))  # fmt: skip
    nbformat.write(copied, subs / f"roejim_LATE_13_5_{FIXTURE}.ipynb")
    common = ["--autograder", str(autograder()), "--notebooks", str(assigned() / "notebooks")]
    w = tmp_path / "w"
    assert main(["written", str(subs), "--out", str(w), *common]) == 0
    _fill(w / "written.csv", tmp_path / "marks.csv", lambda i, r: (str(i % 3), f"comment {i}"))
    out, fb = tmp_path / "grades.csv", tmp_path / "fb"
    args = ["grade", str(subs), "--out", str(out), "--feedback", str(fb), "--merge-written",
            str(tmp_path / "marks.csv"), *common]  # fmt: skip
    assert main(args) == 0
    rows = _read(out)
    by = {}
    for r in rows:
        by.setdefault(Path(r["submission"]).stem, {})[r["question"]] = r
    marks = {Path(r["submission"]).stem: i % 3 for i, r in enumerate(_read(w / "written.csv"))}
    auto = {"smithjane_11_1": 8, "doejohn_12_2": 0, "roejim_13_3": 6, "evilbob_14_4": 5,
            "roejim_LATE_13_5": 8}  # fmt: skip
    for stem, pts in auto.items():
        mine = by[f"{stem}_{FIXTURE}"]
        assert mine[TOTAL]["points"] == str(pts)
        assert mine["q5 (manual)"]["points"] == str(marks[f"{stem}_{FIXTURE}"])
        assert mine[written.TOTAL_WRITTEN]["points"] == str(pts + marks[f"{stem}_{FIXTURE}"])
        page = (fb / f"{stem}_{FIXTURE}.html").read_text()
        assert f"Total: {pts + marks[f'{stem}_{FIXTURE}']:g} / 10" in page
        assert "LEAK" not in page and "LEAK" not in (fb / f"{stem}_{FIXTURE}.md").read_text()
    assert (
        "test 1 of 1, case 0: raised ValueError"
        in (fb / f"evilbob_14_4_{FIXTURE}.html").read_text()
    )
    assert "does not pass the test's check. Hint: draw all n rolls" in html.unescape(
        (fb / f"roejim_13_3_{FIXTURE}.html").read_text()
    )
    assert "case 0 of test 1: raised ValueError: LEAK" in "".join(
        by[f"evilbob_14_4_{FIXTURE}"]
    )  # the instructor's CSV has it
    sim = [q for q in by[f"roejim_LATE_13_5_{FIXTURE}"] if q.startswith("NOTE: similarity")]
    assert sim == [] or all("smithjane" in q or "roejim_13" in q for q in sim)
    first = out.read_text()
    assert main(args) == 0 and out.read_text() == first  # re-grading keeps the written points
    # new marks, merged by a resumed run: nothing graded again, the pages follow the marks
    _fill(w / "written.csv", tmp_path / "marks.csv", lambda i, r: ("2", "second look"))
    capsys.readouterr()
    assert main([*args, "--resume"]) == 0
    assert "5 submissions already in" in capsys.readouterr().err
    again = {}
    for r in _read(out):
        again.setdefault(Path(r["submission"]).stem, {})[r["question"]] = r
    for stem, pts in auto.items():
        assert again[f"{stem}_{FIXTURE}"][written.TOTAL_WRITTEN]["points"] == str(pts + 2)
        page = (fb / f"{stem}_{FIXTURE}.html").read_text()
        assert f"Total: {pts + 2:g} / 10" in page and "second look" in page


def test_a_file_name_that_is_a_formula_is_text_in_every_csv(tmp_path, known):
    subs = tmp_path / "subs"
    subs.mkdir()
    evil = subs / f"=HYPERLINK(1)_{FIXTURE}.ipynb"
    nbformat.write(student(), evil)
    written.write_pages([subs], tmp_path / "w", known)
    sheet = _read(tmp_path / "w" / "written.csv")
    assert sheet[0]["submission"] == str(evil)  # an absolute path: not a formula
    rel = Path(evil.name)  # as a relative path: the cell starts with "="
    assert cells.cell(str(rel)) == f"'{rel}" and cells.uncell(cells.cell(str(rel))) == str(rel)
    sheet[0]["points"] = "1"
    sheet[0]["submission"] = cells.cell(str(rel))
    marks = tmp_path / "m.csv"
    with open(marks, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=written.COLUMNS)
        w.writeheader()
        w.writerows(sheet)
    assert written.read_marks(marks, {str(rel): FIXTURE}, known) == {str(rel): {"q5": (1.0, "")}}
    from mqteach.grading.outcome import Outcome

    grades = tmp_path / "g.csv"
    write_rows(grades, Outcome(str(rel), FIXTURE, {"q1": 2}).rows(known[FIXTURE]))
    header, rows, late = gradebook.build(gradebook.read_grades([grades]))
    gradebook.write(tmp_path / "gb.csv", header, rows, late)
    table = list(csv.reader(open(tmp_path / "gb.csv")))
    assert table[2][0] == "'=HYPERLINK(1)" and table[2][5:] == ["2", "2"]


@pytest.mark.parametrize("stem", ["02_vector_td", "04_weights_and_tradeoffs", "06_drift_world"])
def test_the_course_notebooks_written_questions_are_found_by_their_prompts(stem):
    from mqteach.grading.assign import ROOT
    from mqteach.grading.assignment import Assignment
    from mqteach.grading.blocks import questions

    source = nbformat.read(ROOT / "instructor" / f"{stem}.ipynb", 4)
    assignment = Assignment(stem, Path("x.zip"), questions(source), {})
    manual = [q["name"] for q in written.manual_questions(assignment)]
    cells = written.read_cells(ROOT / "notebooks" / f"{stem}.ipynb")
    assert sorted(written.answers(cells, assignment)) == sorted(manual) and len(manual) == 2
    # a student's answers, one deleted prompt block later: found by the prompt's number
    for c in cells:
        if c["cell_type"] == "markdown" and "otter_answer_cell" in c["metadata"].get("tags", []):
            c["source"] = f"my answer {id(c)}"
    first = next(i for i, c in enumerate(cells) if written._source(c).startswith(written.BEGIN))
    got = written.answers(cells[first + 2 :], assignment)  # the first block's prompt is gone
    assert list(got) == manual[1:] and got[manual[1]][0][1].startswith("my answer")
