"""The thesis' curriculum experiment (Fig. 33): curriculum pre-training vs direct learning.

For each repetition (independent seeds spawned from one SeedSequence) two agents learn
online for the same sequence of random (start, goal) pairs of distinct interior points in
the side-10 test world: "curriculum", pre-trained in reduced worlds (sides 3, 6, 9; never
the test world) until its weights settle, and "direct", from zero weights. Moves are made
as the robot makes them: with probability ``slip`` (the thesis' 80/10/10 example: 0.2) a
move goes to a neighbouring compass direction, and each move has a Gaussian position
error (``position_noise`` units per axis), so the CoM leaves the lattice; the goal region
is a disc of 0.5 units (the robot's 0.01 m for a 0.02 m action unit).

Each iteration (episode) records the ratio displacements taken / optimal displacements
(shortest 8-connected lattice path avoiding the penalty band; a punished move counts two:
into the band and back out) and the path score: the area between the CoM path and the
straight start-goal segment (the thesis' Fig. 34), in units^2. A failed episode (truncated
at the step limit, or with a penalty hit) keeps its ratio, censored for truncation, and is
counted. The cost of pre-training (episodes, moves, wall time) is reported for both
approaches (the direct one has none); a pre-training that stopped at max_sweeps unconverged
is a warning in the summary.

The ablation repeats the experiment for each exploration bonus k with slip 0 and with the
experiment's slip, and tabulates both approaches' first-iteration and later-iteration
median ratios, failures and pre-training cost.

``run_experiment`` runs it all and writes the outputs (``atlas-drake train`` calls it);
``iterate_repetitions``, ``summarize`` and ``run_ablation`` are its parts. No Drake.
"""

from __future__ import annotations

import csv
import json
import os
import platform
import time
import warnings
from collections.abc import Iterator, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from atlas_drake.learning import (
    AgentParameters,
    ApproximateQAgent,
    CurriculumConfig,
    PretrainingWarning,
    path_area,
    pretrain_curriculum,
    run_episode,
)

APPROACHES = ("direct", "curriculum")
TEST_SIDE = 10
RATIO_THRESHOLD = 1.2  # for iterations_to_median_ratio_1_2
SUMMARY_FORMAT_VERSION = 2
DEFAULT_SLIP = 0.2  # the thesis' example MDP: 80 % as asked, 10 % to each neighbour
DEFAULT_POSITION_NOISE = 0.1  # [units] per axis and move: 2 mm on the robot's 0.02 m unit
DEFAULT_SWEEP_EXPLORATION = (0.0, 1.0, 5.0, 20.0)
DEFAULT_MAX_SWEEPS = 30  # pre-training cap: at most 12 + 72 + 28 x 72 = 2100 episodes
EXPERIMENT_CURRICULUM = CurriculumConfig(
    slip=DEFAULT_SLIP, position_noise=DEFAULT_POSITION_NOISE, max_sweeps=DEFAULT_MAX_SWEEPS
)
"""The curriculum, and the world of both approaches, of the experiment by default."""


@dataclass
class RepetitionResult:
    """Per-iteration outcomes of both approaches in one repetition."""

    index: int
    ratios: dict[str, list[float]] = field(default_factory=dict)
    truncated: dict[str, list[bool]] = field(default_factory=dict)
    penalty_hits: dict[str, list[int]] = field(default_factory=dict)
    path_areas: dict[str, list[float]] = field(default_factory=dict)  # [units^2]
    test_moves: dict[str, int] = field(default_factory=dict)  # actions in the test world
    paths: dict[str, list] = field(default_factory=dict)  # per iteration: (start, goal, path)
    agents: dict[str, ApproximateQAgent] = field(default_factory=dict)
    pretrain_wall_s: float = 0.0
    pretrain: dict = field(default_factory=dict)


def iterate_repetitions(
    repetitions: int,
    iterations: int,
    seed: int,
    *,
    parameters: AgentParameters | None = None,
    curriculum: CurriculumConfig | None = None,
) -> Iterator[RepetitionResult]:
    """Run the experiment, yielding each repetition as it finishes.

    ``curriculum`` (default :data:`EXPERIMENT_CURRICULUM`) gives the pre-training and the
    world of both approaches (slip, noise, goal region). Repetition ``r`` uses
    ``SeedSequence(seed).spawn(repetitions)[r]``, spawned again into the test-pair,
    curriculum-agent, direct-agent and the two test worlds' generators, so a repetition
    does not depend on how many others run. The curriculum agent's generator also draws
    its pre-training worlds' slips and noise.
    """
    curriculum = curriculum if curriculum is not None else EXPERIMENT_CURRICULUM
    if curriculum.final_side >= TEST_SIDE:
        raise ValueError(f"the curriculum must stay below the test side {TEST_SIDE}")
    for index, rep_seed in enumerate(np.random.SeedSequence(seed).spawn(repetitions)):
        pair_seed, curriculum_seed, direct_seed, *world_seeds = rep_seed.spawn(5)
        worlds = {
            approach: curriculum.world(TEST_SIDE, np.random.default_rng(s))
            for approach, s in zip(APPROACHES, world_seeds, strict=True)
        }
        pair_rng = np.random.default_rng(pair_seed)
        pairs = [worlds["direct"].random_pair(pair_rng) for _ in range(iterations)]
        result = RepetitionResult(index=index)
        curriculum_agent = ApproximateQAgent(
            rng=np.random.default_rng(curriculum_seed), parameters=parameters
        )
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", PretrainingWarning)  # reported by summarize
            pretrain = pretrain_curriculum(curriculum_agent, curriculum)
        result.pretrain_wall_s = time.perf_counter() - t0
        result.pretrain = {
            "converged": pretrain.converged,
            "sweeps": pretrain.sweeps,
            "episodes": pretrain.episodes,
            "steps": pretrain.steps,
            "displacements": pretrain.displacements,
            "final_side": pretrain.final_side,
            "last_weight_change": pretrain.weight_changes[-1],
        }
        result.agents = {
            "curriculum": curriculum_agent,
            "direct": ApproximateQAgent(
                rng=np.random.default_rng(direct_seed), parameters=parameters
            ),
        }
        for approach in APPROACHES:
            record = [
                test_iteration(worlds[approach], result.agents[approach], start, goal)
                for start, goal in pairs
            ]
            result.ratios[approach] = [r["ratio"] for r in record]
            result.truncated[approach] = [r["truncated"] for r in record]
            result.penalty_hits[approach] = [r["penalty_hits"] for r in record]
            result.path_areas[approach] = [r["path_area"] for r in record]
            result.test_moves[approach] = sum(r["steps"] for r in record)
            result.paths[approach] = [
                (s, g, r["path"]) for (s, g), r in zip(pairs, record, strict=True)
            ]
        yield result


def test_iteration(env, agent: ApproximateQAgent, start, goal) -> dict:
    """One learning episode in the test world and its measures: ``ratio`` (displacements
    / optimal steps), ``path_area`` [units^2], ``steps``, ``penalty_hits``, ``truncated``,
    ``path``."""
    episode = run_episode(env, agent, start, goal, record_path=True)
    return {
        "ratio": episode.displacements / env.optimal_steps(start, goal),
        "path_area": path_area(episode.path, start, goal),
        "steps": episode.steps,
        "penalty_hits": episode.penalty_hits,
        "truncated": episode.truncated,
        "path": episode.path,
    }


def _median(values) -> float | None:
    values = list(values)
    return float(np.median(values)) if values else None


def pretraining_warnings(results: Sequence[RepetitionResult], label: str = "") -> list[str]:
    """One message per repetition whose curriculum pre-training did not converge."""
    prefix = f"{label}: " if label else ""
    return [
        f"{prefix}repetition {r.index}: curriculum pre-training did not converge in "
        f"{r.pretrain['sweeps']} sweeps (last weight change "
        f"{r.pretrain['last_weight_change']:.3g}); its agent was tested as it was"
        for r in results
        if not r.pretrain["converged"]
    ]


def approach_summary(results: Sequence[RepetitionResult], approach: str) -> dict:
    """The statistics of one approach over the repetitions (see :func:`summarize`)."""
    ratios = np.array([r.ratios[approach] for r in results], dtype=float)
    areas = np.array([r.path_areas[approach] for r in results], dtype=float)
    truncated = np.array([r.truncated[approach] for r in results], dtype=bool)
    hits = np.array([r.penalty_hits[approach] for r in results], dtype=int)
    failed = truncated | (hits > 0)
    if len(results):
        median = np.median(ratios, axis=0)
        q25, q75 = np.percentile(ratios, [25, 75], axis=0)
        area_median = np.median(areas, axis=0)
        area_q25, area_q75 = np.percentile(areas, [25, 75], axis=0)
    else:
        median = q25 = q75 = area_median = area_q25 = area_q75 = np.zeros(0)
    below = np.flatnonzero(median <= RATIO_THRESHOLD)
    pretrained = approach == "curriculum"
    cost = [r.pretrain for r in results] if pretrained else [{}] * len(results)
    walls = [r.pretrain_wall_s if pretrained else 0.0 for r in results]
    later = ratios[:, 1:]
    return {
        "median_ratio_per_iteration": median.tolist(),
        "q25_per_iteration": q25.tolist(),
        "q75_per_iteration": q75.tolist(),
        "iqr_per_iteration": (q75 - q25).tolist(),
        "first_iteration_median_ratio": float(median[0]) if median.size else None,
        "final_iteration_median_ratio": float(median[-1]) if median.size else None,
        "later_iterations_median_ratio": float(np.median(later)) if later.size else None,
        "later_iterations_mean_ratio": float(np.mean(later)) if later.size else None,
        "iterations_to_median_ratio_1_2": int(below[0]) + 1 if below.size else None,
        "failure_count": int(failed.sum()),
        "first_iteration_failures": int(failed[:, 0].sum()) if len(results) else 0,
        "later_iterations_failures": int(failed[:, 1:].sum()) if len(results) else 0,
        "truncated_count": int(truncated.sum()),
        "penalty_hit_episodes": int((hits > 0).sum()),
        "penalty_hits_total": int(hits.sum()),
        "failures_per_iteration": failed.sum(axis=0).astype(int).tolist() if len(results) else [],
        "path_area_median_per_iteration": area_median.tolist(),
        "path_area_q25_per_iteration": area_q25.tolist(),
        "path_area_q75_per_iteration": area_q75.tolist(),
        "first_iteration_median_path_area": float(area_median[0]) if area_median.size else None,
        "later_iterations_median_path_area": float(np.median(areas[:, 1:]))
        if areas[:, 1:].size
        else None,
        "pretrain_episodes_median": _median(c.get("episodes", 0) for c in cost),
        "pretrain_moves_median": _median(c.get("steps", 0) for c in cost),
        "pretrain_displacements_median": _median(c.get("displacements", 0) for c in cost),
        "pretrain_wall_s_median": float(np.median(walls)) if walls else 0.0,
        "pretrain_wall_s_max": float(np.max(walls)) if walls else 0.0,
        "test_moves_median": _median(r.test_moves[approach] for r in results),
        "ratios": ratios.tolist(),
        "path_areas": areas.tolist(),
    }


def summarize(
    results: Sequence[RepetitionResult],
    *,
    repetitions: int,
    iterations: int,
    seed: int,
    parameters: AgentParameters,
    curriculum: CurriculumConfig,
    interrupted: bool,
) -> dict:
    """The summary.json content, without wall times of the whole run."""
    approaches = {approach: approach_summary(results, approach) for approach in APPROACHES}
    pretrain_stats = [r.pretrain for r in results]
    approaches["curriculum"]["pretraining"] = {
        "converged": sum(p["converged"] for p in pretrain_stats),
        "unconverged_repetitions": [r.index for r in results if not r.pretrain["converged"]],
        "sweeps_median": _median(p["sweeps"] for p in pretrain_stats),
        "episodes_median": _median(p["episodes"] for p in pretrain_stats),
        "final_sides": [p["final_side"] for p in pretrain_stats],
    }
    return {
        "format_version": SUMMARY_FORMAT_VERSION,
        "seed": seed,
        "repetitions": repetitions,
        "repetitions_completed": len(results),
        "iterations": iterations,
        "interrupted": interrupted,
        "test_side": TEST_SIDE,
        "ratio": "displacements / optimal displacements (8-connected lattice, avoiding the "
        "band, no slip or noise); iterations are numbered from 1",
        "path_area": "area between the CoM path (closed at the goal) and the straight "
        "start-goal segment [units^2], pieces between crossings added unsigned",
        "failure": "an episode truncated at the step limit (its ratio is a lower bound) or "
        "with at least one penalty hit; failures stay in the ratios",
        "pretrain_moves": "actions taken in pre-training (0 for direct learning)",
        "agent_parameters": asdict(parameters),
        "curriculum": asdict(curriculum),
        "approaches": approaches,
        "warnings": pretraining_warnings(results),
        "versions": _versions(),
    }


# ---------------------------------------------------------------- ablation
ABLATION_COLUMNS = (
    "exploration_bonus",
    "slip",
    "approach",
    "first_iteration_median_ratio",
    "later_iterations_median_ratio",
    "later_iterations_mean_ratio",
    "first_iteration_failures",
    "later_iterations_failures",
    "later_iterations_median_path_area",
    "pretrain_episodes_median",
    "pretrain_moves_median",
    "pretrain_wall_s_median",
    "pretrain_unconverged",
)


def ablation_rows(
    results: Sequence[RepetitionResult], exploration_bonus: float, slip: float
) -> list[dict]:
    """The ablation table's rows (``ABLATION_COLUMNS``) of one experiment, one per approach."""
    rows = []
    for approach in APPROACHES:
        d = approach_summary(results, approach)
        unconverged = sum(not r.pretrain["converged"] for r in results)
        rows.append(
            {
                "exploration_bonus": exploration_bonus,
                "slip": slip,
                "approach": approach,
                **{k: d[k] for k in ABLATION_COLUMNS[3:-1]},
                "pretrain_unconverged": unconverged if approach == "curriculum" else 0,
            }
        )
    return rows


def run_ablation(
    values: Sequence[float],
    repetitions: int,
    iterations: int,
    seed: int,
    *,
    parameters: AgentParameters,
    curriculum: CurriculumConfig,
    done: dict | None = None,
) -> tuple[list[dict], list[str]]:
    """The experiment for each exploration bonus in ``values`` with slip 0 and with
    ``curriculum.slip``; ``done`` maps (k, slip) to results already run. Returns the
    table's rows and the pre-training warnings (one line per experiment)."""
    done = done or {}
    rows, notes = [], []
    for k in values:
        for slip in sorted({0.0, curriculum.slip}):
            results = done.get((k, slip))
            if results is None:
                results = list(
                    iterate_repetitions(
                        repetitions,
                        iterations,
                        seed,
                        parameters=replace(parameters, exploration_bonus=k),
                        curriculum=replace(curriculum, slip=slip),
                    )
                )
            rows += ablation_rows(results, k, slip)
            missed = pretraining_warnings(results)
            if missed:
                notes.append(
                    f"ablation k={k:g}, slip={slip:g}: {len(missed)} of {len(results)} "
                    "curriculum pre-trainings did not converge"
                )
    return rows, notes


def write_ablation_csv(rows: Sequence[dict], path: Path) -> None:
    """The ablation table as CSV, one row per (k, slip, approach)."""
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=ABLATION_COLUMNS, lineterminator="\n")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: format_value(v) for k, v in row.items()})


def format_value(value) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    return "" if value is None else str(value)


def ablation_markdown(rows: Sequence[dict]) -> str:
    """The ablation table in Markdown (the CSV's columns, shorter headers)."""
    headers = ("k", "slip", "approach", "1st med", "2-N med", "2-N mean", "1st fail",
               "2-N fail", "2-N area", "pre ep", "pre moves", "pre s", "unconv")  # fmt: skip
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    for row in rows:
        lines.append("| " + " | ".join(format_value(row[c]) for c in ABLATION_COLUMNS) + " |")
    return "\n".join(lines)


def _versions() -> dict:
    from importlib import metadata

    versions = {"python": platform.python_version(), "numpy": np.__version__}
    for name in ("matplotlib", "atlas_drake"):
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return versions


# ---------------------------------------------------------------- the whole experiment
class ExperimentError(Exception):
    """The experiment cannot run as asked (its output folder cannot be written)."""


@dataclass(frozen=True)
class ExperimentSettings:
    """What one run of the experiment does (the command line's options)."""

    repetitions: int = 20  # independent repetitions per approach
    iterations: int = 20  # episodes in the side-10 test world per repetition
    seed: int = 0  # root seed of the SeedSequence
    parameters: AgentParameters = field(default_factory=AgentParameters)
    curriculum: CurriculumConfig = EXPERIMENT_CURRICULUM
    #: The ablation's exploration bonuses (each with slip 0 and the curriculum's slip);
    #: empty: no ablation.
    sweep_exploration: tuple[float, ...] = DEFAULT_SWEEP_EXPLORATION


def _check_writable(out: Path) -> None:
    """Raises ExperimentError unless ``out`` (created if missing) can hold the outputs."""
    try:
        (out / "weights").mkdir(parents=True, exist_ok=True)
        probe = out / ".write_probe"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise ExperimentError(
            f"cannot write to output directory {str(out)!r}: {exc.strerror or exc}"
        ) from None


def _write_json(data: dict, path: Path) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=1) + "\n")
    os.replace(tmp, path)


def run_experiment(
    out: Path, settings: ExperimentSettings | None = None, *, figure_format="png", dpi=110
) -> dict:
    """Runs the experiment (then its ablation) and writes into ``out``: summary.json,
    weights/{approach}_rep{NN}.json, figure33, path_score, ablation.csv and ablation
    figures (``figure_format``). Returns the summary.

    Ctrl-C stops it cleanly: the finished repetitions are written (the ablation only
    when it finished) and the summary's ``interrupted`` is true. Raises ExperimentError
    when ``out`` cannot be written."""
    from atlas_drake.learning import experiment_figures as figures

    s = settings if settings is not None else ExperimentSettings()
    out = Path(out)
    _check_writable(out)
    t0 = time.perf_counter()
    results: list[RepetitionResult] = []
    interrupted = False
    try:
        for rep in iterate_repetitions(
            s.repetitions, s.iterations, s.seed, parameters=s.parameters, curriculum=s.curriculum
        ):
            for approach, agent in rep.agents.items():
                agent.save(out / "weights" / f"{approach}_rep{rep.index:02d}.json")
            results.append(rep)
    except KeyboardInterrupt:
        interrupted = True
    summary = summarize(
        results,
        repetitions=s.repetitions,
        iterations=s.iterations,
        seed=s.seed,
        parameters=s.parameters,
        curriculum=s.curriculum,
        interrupted=interrupted,
    )
    if results:
        figures.figure33(summary).savefig(out / f"figure33.{figure_format}", dpi=dpi)
        figures.figure_path_score(summary, results[0]).savefig(
            out / f"path_score.{figure_format}", dpi=dpi
        )
    summary["wall_time_s"] = time.perf_counter() - t0  # the Fig. 33 part
    if s.sweep_exploration and not interrupted:
        t1 = time.perf_counter()
        try:
            rows, notes = run_ablation(
                s.sweep_exploration,
                s.repetitions,
                s.iterations,
                s.seed,
                parameters=s.parameters,
                curriculum=s.curriculum,
                done={(s.parameters.exploration_bonus, s.curriculum.slip): results},
            )
        except KeyboardInterrupt:
            summary["interrupted"] = True
        else:
            summary["ablation"] = {"columns": list(ABLATION_COLUMNS), "rows": rows}
            summary["warnings"] += notes
            write_ablation_csv(rows, out / "ablation.csv")
            figures.figure_ablation(rows).savefig(out / f"ablation.{figure_format}", dpi=dpi)
        summary["ablation_wall_time_s"] = time.perf_counter() - t1
    summary["total_wall_time_s"] = time.perf_counter() - t0
    _write_json(summary, out / "summary.json")
    return summary
