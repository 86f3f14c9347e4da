"""Fragility curves: how often the walk survives as one or two factors grow, several
seeds a grid point, on the sweep's Dask machinery (``sim.dask_runner``).

A spec (YAML): the sweep's ``base:`` and ``axes:`` (``sim.campaign``), plus ``seeds:``::

    base:                       # scenario overrides of every run
      gait: {steps: 2}
    axes:                       # factor -> its grid values (one or two factors)
      friction: [0.3, 0.5, 0.7, 1.0]
    seeds: 3                    # runs a grid point: random_seed 0, 1, 2
    plots: false                # per-run figures (default off)
    replay: false               # per-run replay.html (default off)

A factor is any sweep axis: a scenario field's dotted path (``sensors.noise_scale``,
``model_error.payload_mass``, ``model_error.mass_scale.legs``), one of the sweep's
``DERIVED_AXES`` (``friction``, ``control_period``, ``mass_scale``, ``payload_height``)
or its push axes (``push.impulse`` [N s], ``push.direction`` [deg], ...), or
``push.phase``: ``standing``, ``shift`` or ``single`` (``campaign.PUSH_PHASES``), the
push at the middle of that phase's first span in the undisturbed walk of the same
scenario and seed. That walk runs first, once per seed (and value of any other
factor), as a reference: ``OUT/reference/<id>/``. A spec has one or two factors; a push
spec may vary ``push.impulse``, ``push.direction`` and ``push.phase`` together.

``run_fragility`` writes ``OUT/cases/<case>/`` (a run folder each), ``OUT/results.csv``
(a row a run, ``fragility_row``; also results.json) and the figures
(``analysis.fragility_plots``). A rerun skips the runs already finished.

A run that fell is a measured point, not a failure of the tool: ``failed_runs`` are
only those that gave no result (no summary: a crash, a lost worker; an error inside
the simulation; a push phase its reference walk never reached).
"""

import itertools
from dataclasses import dataclass, field
from pathlib import Path

from atlas_drake.analysis.fragility_plots import fragility_figures
from atlas_drake.analysis.gait_timing import first_phase_middle
from atlas_drake.sim.campaign import (
    DERIVED_AXES,
    PUSH_AXES,
    PUSH_DEFAULTS,
    PUSH_PHASES,
    Spec,
    SweepError,
    case_id,
    case_scenario,
    checked_scenario,
    prepare_case,
    read_spec,
    write_results,
)
from atlas_drake.sim.dask_runner import CaseClient, run_prepared
from atlas_drake.sim.scenario import ScenarioError

KEYS = ("base", "axes", "seeds", "plots", "replay")
#: The factors a push spec varies together (three at most); any other spec has two.
PUSH_FACTORS = ("push.impulse", "push.direction", "push.phase")


@dataclass
class FragilitySpec:
    """A parsed fragility spec (module docstring)."""

    base: dict = field(default_factory=dict)
    axes: dict = field(default_factory=dict)  # factor -> its grid values
    seeds: int = 1  # runs a grid point, random_seed 0 .. seeds - 1
    plots: bool = False
    replay: bool = False

    @property
    def factors(self) -> list[str]:
        return list(self.axes)

    def grid(self) -> list[dict]:
        """The grid points: the product of the factors' values, in order."""
        names = self.factors
        return [
            dict(zip(names, values, strict=True))
            for values in itertools.product(*(self.axes[n] for n in names))
        ]

    def expand(self) -> list[dict]:
        """The runs: each grid point with ``random_seed`` 0 .. seeds - 1, in order."""
        return [{**point, "random_seed": s} for point in self.grid() for s in range(self.seeds)]

    def sweep_spec(self) -> Spec:
        """The sweep spec whose ``case_scenario`` makes a run's scenario."""
        return Spec(base=self.base, plots=self.plots, replay=self.replay)


def load_fragility_spec(path: str | Path) -> FragilitySpec:
    """Reads and checks a fragility spec; SweepError (one line) when it cannot run: an
    unknown key or factor, an empty grid, a seeds count that is not a whole number of
    at least 1, a value no scenario takes, a push on a body the plant lacks."""
    data = read_spec(path, KEYS, "fragility")
    spec = FragilitySpec(
        base=data.get("base") or {},
        axes=data.get("axes") or {},
        seeds=data.get("seeds"),
        plots=bool(data.get("plots", False)),
        replay=bool(data.get("replay", False)),
    )
    if not spec.axes:
        raise SweepError(f"{path}: no axes: a fragility spec sweeps one or two factors")
    if spec.seeds is None:
        raise SweepError(f"{path}: seeds: N is missing (the runs a grid point, seeds 0..N-1)")
    if isinstance(spec.seeds, bool) or not isinstance(spec.seeds, int) or spec.seeds < 1:
        raise SweepError(f"{path}: seeds must be a whole number of at least 1, got {spec.seeds!r}")
    if "random_seed" in spec.axes or "random_seed" in spec.base:
        raise SweepError(f"{path}: random_seed is set by seeds: (0..N-1), not by axes or base")
    factors = spec.factors
    if len(factors) > 2 and not set(factors) <= set(PUSH_FACTORS):
        raise SweepError(
            f"{path}: {len(factors)} factors {factors}: a fragility spec has one or two "
            f"(a push spec may vary {', '.join(PUSH_FACTORS)} together)"
        )
    if "push.phase" in spec.axes:
        if "push.time" in spec.axes:
            raise SweepError(f"{path}: push.phase and push.time exclude each other")
        bad = [p for p in spec.axes["push.phase"] if p not in PUSH_PHASES]
        if bad:
            raise SweepError(f"{path}: push.phase {bad[0]!r} is not one of {list(PUSH_PHASES)}")
    sweep = spec.sweep_spec()
    for name, values in spec.axes.items():  # each factor alone first: its own message
        try:
            case_scenario(sweep, _with_time({name: values[0]}, PUSH_DEFAULTS["time"]))
        except ScenarioError as e:
            if str(e).startswith(("unknown field", "unknown push axis")):
                known = ", ".join([*DERIVED_AXES, *PUSH_AXES, "push.phase"])
                hint = f"{e}" if "did you mean" in str(e) else f"{e}; or one of {known}"
                if name.startswith("push."):
                    hint = f"the push factors are {', '.join([*PUSH_AXES, 'push.phase'])}"
                raise SweepError(f"{path}: unknown factor {name!r}: {hint}") from None
            raise SweepError(f"{path}: factor {name!r}: {e}") from None
    for case in spec.expand():  # every run must make a valid scenario before any runs
        checked_scenario(path, sweep, _with_time(case, PUSH_DEFAULTS["time"]))
    return spec


def _with_time(case: dict, push_time: float | None) -> dict:
    """The case with ``push.phase`` replaced by ``push.time`` (what ``case_scenario``
    takes); the case itself when it has no phase."""
    if "push.phase" not in case:
        return dict(case)
    out = {k: v for k, v in case.items() if k != "push.phase"}
    out["push.time"] = push_time
    return out


def reference_case(case: dict) -> dict:
    """The undisturbed walk of a run: its seed and non-push factors, no push."""
    return {k: v for k, v in case.items() if not k.startswith("push.")}


def push_times(summary: dict) -> dict:
    """push.phase -> the push time [s] in a reference walk (its summary's ``phases``),
    or None for a phase it never completed."""
    phases = summary.get("phases") or []
    return {p: first_phase_middle(phases, name) for p, name in PUSH_PHASES.items()}


def run_problem(summary: dict) -> str | None:
    """Why a run gave no result (None when it did): no summary (``error``), a summary
    that could not be computed, an error inside the simulation."""
    if summary.get("error") is not None:
        return str(summary["error"])
    if summary.get("summary_error"):
        return f"summary: {summary['summary_error']}"
    reason = str(summary.get("end_reason") or "")
    if reason.startswith("simulation error"):
        return reason
    if summary.get("steps_completed") is None:
        return "no steps_completed in its summary"
    return None


#: A row's figures after the case and its factors (``fragility_row``).
ROW_FIELDS = (
    "seed",
    "survived",  # not fallen (empty: no result)
    "steps",  # steps completed
    "steps_requested",
    "min_margin_m",  # least signed distance of the CoM to the support polygon's edge
    "peak_com_error_m",  # largest |CoM reference - CoM| the whole-body QP reported
    "push_time_s",  # push.phase: the push's time in the run
    "end_reason",
    "exit_status",  # the walk's (0 walked, 1 stopped, 3 fell)
    "error",  # set when the run gave no result
)


def fragility_row(index: int, case: dict, summary: dict, push_time: float | None = None) -> dict:
    """A results row: the case, its factors' values and ``ROW_FIELDS`` from its summary."""
    problem = run_problem(summary)
    row = {"case": case_id(index, case)}
    row.update({k: v for k, v in case.items() if k != "random_seed"})
    row.update(
        seed=case.get("random_seed"),
        survived=None if problem else not summary.get("fell"),
        steps=summary.get("steps_completed"),
        steps_requested=summary.get("steps_requested"),
        min_margin_m=summary.get("min_support_margin_m"),
        peak_com_error_m=summary.get("max_com_error_m"),
    )
    if "push.phase" in case:
        row["push_time_s"] = push_time
    row.update(
        end_reason=summary.get("end_reason"), exit_status=summary.get("exit_status"), error=problem
    )
    return row


def failed_runs(rows: list[dict]) -> list[dict]:
    """The rows of runs that gave no result (a fall is a result)."""
    return [r for r in rows if r.get("error") is not None]


def _tally(rows) -> str:
    rows = list(rows)
    fell = sum(r["survived"] is False for r in rows)
    return f"{fell} fell, {len(failed_runs(rows))} failed"


def _reference_times(spec, cases, out, client, quiet) -> tuple[dict, dict]:
    """Runs the reference walks of the push.phase runs (``OUT/reference/``); returns
    (case index -> push time [s], case index -> why it has none)."""
    sweep = spec.sweep_spec()
    refs = {}  # reference case (as items) -> its index
    for case in cases:
        refs.setdefault(tuple(reference_case(case).items()), len(refs))
    prepared = [
        prepare_case(Path(out) / "reference", j, dict(ref), case_scenario(sweep, dict(ref)))
        for ref, j in refs.items()
    ]
    summaries = run_prepared(
        prepared, client, quiet, row=lambda i, c, s: s, tally=lambda _: "reference walks"
    )
    times, missing = {}, {}
    for i, case in enumerate(cases):
        j = refs[tuple(reference_case(case).items())]
        summary, folder = summaries[j], prepared[j][2]
        t = push_times(summary).get(case["push.phase"])
        if t is None:
            ended = run_problem(summary) or summary.get("end_reason") or "?"
            missing[i] = (
                f"its reference walk ({folder}) has no complete "
                f"{PUSH_PHASES[case['push.phase']]} phase ({ended})"
            )
        else:
            times[i] = t
    return times, missing


def run_fragility(
    spec: FragilitySpec,
    out: Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    quiet: bool = False,
    figure_format: str = "png",
    dpi: int = 110,
) -> tuple[list[dict], Path, list[Path]]:
    """Runs a spec's unfinished runs (after the reference walks, for ``push.phase``) on
    a LocalCluster of ``workers`` processes or the cluster at ``scheduler``, then writes
    ``out``/results.csv (and results.json) and the figures. Returns the rows of every
    run in grid order, the path of results.csv and the figures' paths.
    KeyboardInterrupt propagates with the finished runs' folders kept (a rerun goes on)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cases = spec.expand()
    sweep = spec.sweep_spec()
    with CaseClient(workers, scheduler) as client:
        times, missing = {}, {}
        if "push.phase" in spec.axes:
            times, missing = _reference_times(spec, cases, out, client, quiet)
        prepared = [
            prepare_case(
                out / "cases", i, case, case_scenario(sweep, _with_time(case, times.get(i)))
            )
            for i, case in enumerate(cases)
            if i not in missing
        ]
        ran = run_prepared(
            prepared,
            client,
            quiet,
            plots=spec.plots,
            replay=spec.replay,
            row=lambda i, c, s: fragility_row(i, c, s, times.get(i)),
            tally=_tally,
        )
    rows = dict(zip((p[0] for p in prepared), ran, strict=True))
    for i, reason in missing.items():
        rows[i] = fragility_row(i, cases[i], {"error": reason})
    rows = [rows[i] for i in sorted(rows)]
    write_results(rows, out)
    paths = []
    for stem, figure in fragility_figures(rows, spec.factors).items():
        paths.append(out / f"{stem}.{figure_format}")
        figure.savefig(paths[-1], dpi=dpi)
    return rows, out / "results.csv", paths
