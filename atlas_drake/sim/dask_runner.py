"""A campaign's cases run on Dask distributed: one walk per case, each in a process.

``run_sweep`` runs a spec's unfinished cases (``sim.campaign``: axes and their values,
or listed cases, over a base scenario) on a LocalCluster of worker processes (default:
one per core) or on an existing cluster (a scheduler address), and writes
``OUT/cases/<case>/`` (a run folder each), ``OUT/results.csv``, ``OUT/results.json`` and
the figures. A rerun skips the cases already finished. ``run_prepared`` (prepared cases
on a ``CaseClient``) is the part the fragility curves (``sim.fragility_sweep``) share.
"""

import copy
import itertools
import logging
import os
import sys
import time
from pathlib import Path

from atlas_drake.analysis.sweep_plots import sweep_figures
from atlas_drake.sim.campaign import (
    finished_summary,
    prepare_cases,
    result_row,
    run_case,
    write_results,
)


def _progress(
    done: int, total: int, tally: str, start: float, quiet: bool, skipped: int = 0
) -> None:
    """The progress line (``tally``: e.g. "2 failed"); the time left from the cases this
    run finished (not the ``skipped`` ones a previous run did)."""
    if quiet:
        return
    elapsed = time.perf_counter() - start
    ran = done - skipped
    left = f"{elapsed / ran * (total - done):5.0f} s" if ran > 0 else "    ?"
    frac = done / max(total, 1)
    bar = "#" * int(30 * frac) + "-" * (30 - int(30 * frac))
    line = f"[{bar}] {done}/{total} cases, {tally}, {elapsed:5.0f} s, left {left}"
    if sys.stderr.isatty():
        print("\r" + line, end="" if done < total else "\n", file=sys.stderr, flush=True)
    else:
        print(line, file=sys.stderr, flush=True)


def _case_summary(future) -> dict:
    """A finished case's summary; a task that raised (its worker died: Dask's
    ``KilledWorker``) gives a failed row, as a run that wrote no summary does, and a
    rerun runs it again."""
    try:
        return future.result()
    except Exception as error:  # noqa: BLE001 - any task failure is that case's, not the sweep's
        return {"exit_status": None, "error": f"{type(error).__name__}: {error}".strip()}


# Dask's background work, turned down for this sweep's tasks: each is a walk of a minute
# in a process of its own, which the task thread only waits for. With Dask's defaults
# (the workers' profiler sampling the task thread's stack every 10 ms, the 20 ms event-
# loop ticks, the 100 ms memory and 500 ms system monitors) an idle scheduler, two
# nannies and two workers used 6.1 CPU-s per 30 s of waiting, a tenth of this 2-core
# machine taken from the walks; with these, 0.6. The profile is the dashboard's, which
# the sweep does not open; the GIL monitor runs only where gilknocker is installed (not
# here: off as a safeguard); work stealing is moot with only as many tasks in flight as
# threads (``run_sweep``).
QUIET_CLUSTER = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.system-monitor.gil.enabled": False,
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.admin.tick.interval": "1s",
    "distributed.scheduler.work-stealing": False,
}


def local_cluster(n: int):
    """A LocalCluster of ``n`` single-threaded worker processes under ``QUIET_CLUSTER``:
    its scheduler reads it as it is made, and the nannies keep a copy of their own for
    every worker process they start (a restarted one too). The global configuration is
    left as it was."""
    import dask
    from distributed import LocalCluster

    with dask.config.set(QUIET_CLUSTER):
        # A nanny merges the configuration one level deep: without a copy its
        # "distributed" branch would be the global one, which leaving this block
        # restores to Dask's defaults before a nanny restarts a worker.
        quiet = copy.deepcopy(dask.config.config)
        # The cluster's logs (scheduler, nannies, workers) are silenced below CRITICAL:
        # at the end a worker's heartbeat can race the scheduler's close and print a
        # CommClosedError traceback (dask/distributed#7192, #9032). That also hides the
        # nannies' restart messages; a case whose worker died still arrives, as a
        # failed row (``_case_summary``).
        return LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.CRITICAL,
            config=quiet,
        )


class CaseClient:
    """The Dask client of a run, opened at its first use (a rerun whose cases are all
    finished starts no cluster) and closed with the run (``with CaseClient(...)``): on
    ``scheduler`` (an address) or a LocalCluster of ``workers`` processes (default: one
    per core, ``local_cluster``)."""

    def __init__(self, workers: int | None = None, scheduler: str | None = None):
        self.workers, self.scheduler = workers, scheduler
        self._client, self._cluster = None, None

    def get(self):
        """The client, opened now if it is not yet."""
        from distributed import Client

        if self._client is None:
            if self.scheduler:
                self._client = Client(self.scheduler)
            else:
                n = self.workers or os.cpu_count() or 1
                self._cluster = local_cluster(n)
                self._client = Client(self._cluster)
                self._client.wait_for_workers(n)
        return self._client

    def close(self) -> None:
        if self._client is not None:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()
        self._client, self._cluster = None, None

    def __enter__(self) -> "CaseClient":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _failed_tally(rows) -> str:
    return f"{sum(not r['success'] for r in rows)} failed"


def run_prepared(
    prepared: list,
    client: CaseClient,
    quiet: bool,
    *,
    plots: bool = False,
    replay: bool = False,
    row=result_row,
    tally=_failed_tally,
) -> list[dict]:
    """Runs the unfinished ones of ``prepared`` cases ((index, case, folder, scenario
    YAML), ``campaign.prepare_cases``) on ``client``, one ``campaign.run_case`` task a
    case; returns ``row(index, case, summary)`` of every case (a finished one's from its
    folder), in case order. ``tally(rows)`` is the progress line's count (e.g. "2
    failed")."""
    from distributed import as_completed

    rows = {}
    todo = []
    for index, case, folder, text in prepared:
        summary = finished_summary(folder)
        if summary is None:
            todo.append((index, case, folder, text))
        else:
            rows[index] = row(index, case, summary)
    start = time.perf_counter()
    skipped = len(rows)
    _progress(len(rows), len(prepared), tally(rows.values()), start, quiet, skipped)
    if not todo:
        return [rows[i] for i in sorted(rows)]
    dask = client.get()
    # As many cases in flight as the cluster has threads (counted again as each case
    # ends: workers that join later get cases too), the next one submitted as one
    # finishes. Submitted all at once, the scheduler gave 23 of 25 minute-long cases to
    # one of two workers and never moved them (it cannot know a task's length before
    # one has run).
    queue = iter(todo)
    futures = {}
    running = as_completed()

    def fill():
        slots = max(sum(dask.nthreads().values()), 1)
        for index, case, folder, text in itertools.islice(queue, max(slots - len(futures), 0)):
            key = f"{folder.parent.name}-{folder.name}"  # cases-000_..., reference-000_...
            future = dask.submit(run_case, str(folder), text, plots, replay, key=key)
            futures[future] = (index, case)
            running.add(future)

    fill()
    for future in running:
        index, case = futures.pop(future)
        rows[index] = row(index, case, _case_summary(future))
        _progress(len(rows), len(prepared), tally(rows.values()), start, quiet, skipped)
        fill()
    return [rows[i] for i in sorted(rows)]


def run_cases(spec, out: Path, workers: int | None, scheduler: str | None, quiet: bool):
    """Runs the unfinished cases; returns the rows of every case, in case order."""
    with CaseClient(workers, scheduler) as client:
        return run_prepared(
            prepare_cases(spec, out), client, quiet, plots=spec.plots, replay=spec.replay
        )


def run_sweep(
    spec,
    out: Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    quiet: bool = False,
    figure_format: str = "png",
    dpi: int = 110,
) -> tuple[list[dict], Path]:
    """Runs a spec's unfinished cases (``run_cases``), then writes ``out``/results.csv,
    results.json and the figures (``analysis.sweep_plots.sweep_figures``). Returns the
    rows of every case in case order and the path of results.json. KeyboardInterrupt
    propagates with the finished cases' folders kept (a rerun goes on)."""
    rows = run_cases(spec, out, workers, scheduler, quiet)
    paths = write_results(rows, out)
    axes = list(spec.axes) or sorted({k for c in spec.expand() for k in c})
    for stem, figure in sweep_figures(rows, axes).items():
        figure.savefig(out / f"{stem}.{figure_format}", dpi=dpi)
    return rows, paths[1]
