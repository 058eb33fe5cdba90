"""Graded assignments: the in-notebook check and the instructor's tools (issue 9).

Students: ``from mqteach.grading import Notebook``; ``grader = Notebook("01_the_mdp.ipynb")``;
``grader.check("q1")`` runs question q1's public tests (stored in the notebook by
``otter assign``) and shows Otter's verdict and the test's hint. Numpy and the standard
library suffice; no Otter. It is feedback, not a grade.

Instructors (``pip install mqteach[instructor]``, modules imported only when used):
``make assign`` (:mod:`.assign`), ``mqteach grade`` (:mod:`.grade`), ``make student``
(:mod:`.release`); README "For instructors", instructor/README.md.

Threat model of ``mqteach grade``
---------------------------------
The adversary is a student who writes arbitrary Python in the submitted notebook,
knows this package's source (it is public, grader included) and wants points for
wrong or missing answers. The grader's own process, the autograder zips, the
solutions and the instructor's files are out of the student's reach except through
the submission's code, which runs in a fresh kernel on the instructor's machine.

Defended (each with a test in tests/test_grading.py or tests/test_grading_shim.py):

- *Reading the answer*: answers are not in the student's files (the student notebook
  has only public tests; hidden tests, solutions and expected values live in dist/,
  never in the student release). Hidden tests convert an answer to plain values
  before any expected value exists (instructor/README.md; :mod:`.lint` checks what it
  can), and getting a frame at all (``sys._getframe``, ``inspect``, ``traceback``,
  tracebacks' and generators' frames, ``sys._current_frames``) from the submission's
  code zeroes the questions tested from then on (:mod:`.guard`, audit events).
- *Patching what the tests rely on* (mqteach, numpy, doctest, Otter's test classes and
  ``run_doctest``, the builtins, shadowing a builtin or rebinding ``np`` in the notebook):
  the guard snapshots those modules and classes before the first cell and compares
  identities before and after every question; a change zeroes the questions it can
  affect (a change inside mqteach: the questions whose tests use mqteach; a shadowed
  builtin: the questions whose tests read that name; anything else: all). Tests import
  numpy themselves, so rebinding the notebook's ``np`` does nothing.
- *Forging the result*: the guard runs the tests itself (triggered by an audit event,
  unreachable by rebinding names) and reports over a FIFO with HMAC-signed, numbered
  records; a missing, unsigned or incomplete report gives 0. Otter's results.json is
  only a cross-check (the lower count is kept).
- *Reading the hidden tests or solutions from disk*: opening the autograder's tests,
  the zip, instructor/, dist/ or tests/ by any code but Otter's, or any file at all from
  the submission's own code, is recorded.
- *Tools for the above*: a static scan (:mod:`.scan`), in the grader's process, of the
  submission's source for the means (frame and interpreter internals, dynamic code,
  files and processes, threads, finalizers, assignments into imported modules or the
  grader); every finding is a NOTE in the CSV and zeroes what it could affect.
- *Brute force*: the in-notebook check runs public tests only; hidden ones run only
  under ``mqteach grade``. *Non-integral integers* (41.9 for 41, "41"): tests check type.
- *Crashes, exits, infinite loops, kernels killed*: a per-submission time limit; no
  complete report means 0 and an ERROR row; the next submission is graded.

Not defended (documented limits):

- An attack on the interpreter itself that the scan does not see and that raises no
  audit event: e.g. code hidden from the scan (it is conservative, not a proof: a
  determined, obfuscated submission may slip a primitive past it) combined with a
  change that is undone before the guard's next comparison, or memory corruption
  through C extensions already loaded. The audit hook, the FIFO and the MAC make such
  an attack hard and visible in most forms, not impossible: a kernel is not a sandbox.
- Denial of service beyond the time limit (memory, disk); run grading in a container
  or a throw-away account for untrusted classes.
- Plagiarism and answers copied from the library: a student may call an mqteach
  function where the exercise asks to write it; exercises are chosen so the library
  does not contain the answer, and written questions are graded by hand.
- Gradescope: the zips run there with Otter's own grading (hidden tests, no guard, no
  scan).
"""

from .notebook import Notebook, Result, grading_mode

__all__ = ["Notebook", "Result", "grading_mode"]
