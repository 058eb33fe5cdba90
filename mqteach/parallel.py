"""Independent seeded tasks run in order or spread over workers by joblib.

The sweeps (:func:`mqteach.experiment.run_experiment`'s runs, the drift world's
episodes in :func:`mqteach.driftworld.evaluate.sweep`) are lists of independent
tasks, each carrying its own seed (derived per task, never drawn from a shared
stream), so their results are the same bit for bit whichever worker runs each
task and however many there are. :func:`run_tasks` runs them:

* ``jobs=1``: one after the other in this process;
* ``jobs=N`` (or -1, every core): through ``joblib.Parallel``, on the backend
  in force: joblib's default (processes on this machine), or a cluster's with
  ``with joblib.parallel_backend("dask"):`` after ``distributed.Client(...)``
  (docs/scaling.md).

Results come back in the tasks' order; a tqdm bar counts finished tasks.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator

from .validation import check_jobs


def run_tasks(fn: Callable, tasks: Iterable[tuple], jobs: int = 1, on_result=None) -> Iterator:
    """``fn(*task)`` for every task, yielded in order. ``jobs`` as
    :func:`mqteach.validation.check_jobs`; ``on_result(result)`` is called as each
    result arrives (e.g. to advance a progress bar)."""
    jobs = check_jobs("jobs", jobs)
    if jobs == 1:
        results = (fn(*task) for task in tasks)
    else:
        from joblib import Parallel, delayed

        parallel = Parallel(n_jobs=jobs, return_as="generator")
        results = parallel(delayed(fn)(*task) for task in tasks)
    for result in results:
        if on_result is not None:
            on_result(result)
        yield result


__all__ = ["run_tasks"]
