"""The thesis' curriculum experiment (Fig. 33): curriculum pre-training vs direct learning.

For each repetition (independent seeds spawned from one SeedSequence) two agents learn
online for the same sequence of random (start, goal) pairs of distinct interior points in
the side-10 world: "curriculum", pre-trained in growing worlds (3, 6, 9, 10) until its
weights settle, and "direct", from zero weights. Each iteration (episode) records
displacements taken / optimal displacements (shortest 8-connected path avoiding the penalty
band; a punished move counts two: into the band and back out). A failed episode (truncated
at the step limit, or with a penalty hit) keeps its ratio, censored for truncation, and is
counted.

Writes DIR/figure33.png (box plots per iteration, top direct, bottom curriculum),
DIR/summary.json and DIR/weights/{approach}_rep{NN}.json. Ctrl-C writes what is finished.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from collections.abc import Iterator, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from atlas_drake.cli import OneLineParser
from atlas_drake.learning import (
    AgentParameters,
    ApproximateQAgent,
    CurriculumConfig,
    SupportSquareEnv,
    pretrain_curriculum,
    run_episode,
)

APPROACHES = ("direct", "curriculum")
TEST_SIDE = 10
RATIO_THRESHOLD = 1.2  # for iterations_to_median_ratio_1_2
SUMMARY_FORMAT_VERSION = 1


@dataclass
class RepetitionResult:
    """Per-iteration outcomes of both approaches in one repetition."""

    index: int
    ratios: dict[str, list[float]] = field(default_factory=dict)
    truncated: dict[str, list[bool]] = field(default_factory=dict)
    penalty_hits: dict[str, list[int]] = field(default_factory=dict)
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

    Repetition ``r`` uses ``SeedSequence(seed).spawn(repetitions)[r]``, spawned again into
    the test-pair, curriculum-agent and direct-agent generators, so a repetition does not
    depend on how many others run.
    """
    curriculum = curriculum if curriculum is not None else CurriculumConfig()
    env = SupportSquareEnv(TEST_SIDE, band_width=curriculum.band_width)
    for index, rep_seed in enumerate(np.random.SeedSequence(seed).spawn(repetitions)):
        pair_seed, curriculum_seed, direct_seed = rep_seed.spawn(3)
        pair_rng = np.random.default_rng(pair_seed)
        pairs = [env.random_pair(pair_rng) for _ in range(iterations)]
        result = RepetitionResult(index=index)
        curriculum_agent = ApproximateQAgent(
            rng=np.random.default_rng(curriculum_seed), parameters=parameters
        )
        t0 = time.perf_counter()
        pretrain = pretrain_curriculum(curriculum_agent, curriculum)
        result.pretrain_wall_s = time.perf_counter() - t0
        result.pretrain = {
            "converged": pretrain.converged,
            "sweeps": pretrain.sweeps,
            "episodes": pretrain.episodes,
            "steps": pretrain.steps,
            "final_side": pretrain.final_side,
        }
        result.agents = {
            "curriculum": curriculum_agent,
            "direct": ApproximateQAgent(
                rng=np.random.default_rng(direct_seed), parameters=parameters
            ),
        }
        for approach in APPROACHES:
            agent = result.agents[approach]
            ratios, truncated, hits = [], [], []
            for start, goal in pairs:
                episode = run_episode(env, agent, start, goal)
                ratios.append(episode.displacements / env.optimal_steps(start, goal))
                truncated.append(episode.truncated)
                hits.append(episode.penalty_hits)
            result.ratios[approach] = ratios
            result.truncated[approach] = truncated
            result.penalty_hits[approach] = hits
        yield result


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
    """The summary.json content, without ``wall_time_s``."""
    approaches = {}
    for approach in APPROACHES:
        ratios = np.array([r.ratios[approach] for r in results], dtype=float)
        truncated = np.array([r.truncated[approach] for r in results], dtype=bool)
        hits = np.array([r.penalty_hits[approach] for r in results], dtype=int)
        failed = truncated | (hits > 0)
        if len(results):
            median = np.median(ratios, axis=0)
            q25, q75 = np.percentile(ratios, [25, 75], axis=0)
        else:
            median = q25 = q75 = np.zeros(0)
        below = np.flatnonzero(median <= RATIO_THRESHOLD)
        pretrain = [r.pretrain_wall_s for r in results] if approach == "curriculum" else []
        approaches[approach] = {
            "median_ratio_per_iteration": median.tolist(),
            "q25_per_iteration": q25.tolist(),
            "q75_per_iteration": q75.tolist(),
            "iqr_per_iteration": (q75 - q25).tolist(),
            "first_iteration_median_ratio": float(median[0]) if median.size else None,
            "final_iteration_median_ratio": float(median[-1]) if median.size else None,
            "iterations_to_median_ratio_1_2": int(below[0]) + 1 if below.size else None,
            "failure_count": int(failed.sum()),
            "truncated_count": int(truncated.sum()),
            "penalty_hit_episodes": int((hits > 0).sum()),
            "penalty_hits_total": int(hits.sum()),
            "failures_per_iteration": failed.sum(axis=0).astype(int).tolist()
            if len(results)
            else [],
            "pretrain_wall_s_median": float(np.median(pretrain)) if pretrain else 0.0,
            "pretrain_wall_s_max": float(np.max(pretrain)) if pretrain else 0.0,
            "ratios": ratios.tolist(),
        }
    pretrain_stats = [r.pretrain for r in results]
    approaches["curriculum"]["pretraining"] = {
        "converged": sum(p["converged"] for p in pretrain_stats),
        "sweeps_median": float(np.median([p["sweeps"] for p in pretrain_stats]))
        if pretrain_stats
        else None,
        "episodes_median": float(np.median([p["episodes"] for p in pretrain_stats]))
        if pretrain_stats
        else None,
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
        "ratio": "displacements / optimal displacements (8-connected, avoiding the band); "
        "iterations are numbered from 1",
        "failure": "an episode truncated at the step limit (its ratio is a lower bound) or "
        "with at least one penalty hit; failures stay in the ratios",
        "agent_parameters": asdict(parameters),
        "curriculum": asdict(curriculum),
        "approaches": approaches,
        "versions": _versions(),
    }


def figure33(summary: dict):
    """Two panels like the thesis' Fig. 33: box plots of the ratio per iteration.

    Returns a matplotlib Figure built without pyplot (no backend is switched, so it
    also works in a notebook).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.ticker import FixedLocator, FormatStrFormatter, NullFormatter

    fig = Figure(figsize=(10, 7))
    FigureCanvasAgg(fig)
    axes = fig.subplots(2, 1, sharex=True, sharey=True)
    titles = {"direct": "direct learning (side 10)", "curriculum": "curriculum (3, 6, 9, 10)"}
    for ax, approach in zip(axes, APPROACHES, strict=True):
        data = summary["approaches"][approach]
        ratios = np.array(data["ratios"], dtype=float)
        ax.boxplot(
            list(ratios.T),
            whis=1.5,
            showfliers=False,
            medianprops={"color": "red"},
        )
        ax.axhline(1.0, color="tab:green", lw=0.8, ls="--", label="optimal")
        ax.axhline(RATIO_THRESHOLD, color="gray", lw=0.8, ls=":", label="ratio 1.2")
        ax.set_yscale("log")
        ax.yaxis.set_major_locator(FixedLocator([1, 2, 5, 10, 20, 50, 100, 200]))
        ax.yaxis.set_major_formatter(FormatStrFormatter("%g"))
        ax.yaxis.set_minor_formatter(NullFormatter())
        ax.set_ylabel("steps / optimal steps")
        ax.set_title(
            f"{titles[approach]}: {summary['repetitions_completed']} repetitions, "
            f"{data['failure_count']} failed episodes (kept in the data)"
        )
        ax.legend(loc="upper right", fontsize="small")
    axes[-1].set_xlabel("iteration (episode in the side-10 test world)")
    fig.suptitle("Fig. 33 replica: median, quartiles, whiskers without outliers")
    fig.tight_layout()
    return fig


def plot_figure33(summary: dict, path: Path) -> None:
    """Writes ``figure33`` of a summary to ``path`` (PNG)."""
    figure33(summary).savefig(path, dpi=120)


def _versions() -> dict:
    from importlib import metadata

    versions = {"python": platform.python_version(), "numpy": np.__version__}
    for name in ("matplotlib", "atlas_drake"):
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return versions


def _count(minimum: int):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{value} is less than {minimum}")
        return value

    return parse


def parse_args(argv: Sequence[str] | None = None) -> argparse.Namespace:
    """The command line (see ``--help``)."""
    parser = OneLineParser(
        prog="python -m atlas_drake.train",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--repetitions",
        type=_count(1),
        default=20,
        help="independent repetitions per approach (default 20)",
    )
    parser.add_argument(
        "--iterations",
        type=_count(1),
        default=20,
        help="episodes in the side-10 test world per repetition (default 20)",
    )
    parser.add_argument(
        "--seed", type=_count(0), default=0, help="root seed of the SeedSequence (default 0)"
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=Path("runs/train"),
        help="output directory, created if missing (default runs/train)",
    )
    parser.add_argument("--quiet", action="store_true", help="print nothing on success")
    return parser.parse_args(argv)


def _check_writable(out: Path) -> str | None:
    """None if ``out`` can hold the outputs, else why not."""
    try:
        (out / "weights").mkdir(parents=True, exist_ok=True)
        probe = out / ".write_probe"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        return f"cannot write to output directory {str(out)!r}: {exc.strerror or exc}"
    return None


def main(argv: Sequence[str] | None = None) -> int:
    """Run the experiment and write its outputs; returns the exit status."""
    args = parse_args(argv)
    problem = _check_writable(args.out)
    if problem:
        print(f"python -m atlas_drake.train: error: {problem}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    parameters, curriculum = AgentParameters(), CurriculumConfig()
    results: list[RepetitionResult] = []
    interrupted = False
    try:
        for rep in iterate_repetitions(
            args.repetitions,
            args.iterations,
            args.seed,
            parameters=parameters,
            curriculum=curriculum,
        ):
            for approach, agent in rep.agents.items():
                agent.save(args.out / "weights" / f"{approach}_rep{rep.index:02d}.json")
            results.append(rep)
    except KeyboardInterrupt:
        interrupted = True
        print(f"interrupted: writing the {len(results)} finished repetitions", file=sys.stderr)
    summary = summarize(
        results,
        repetitions=args.repetitions,
        iterations=args.iterations,
        seed=args.seed,
        parameters=parameters,
        curriculum=curriculum,
        interrupted=interrupted,
    )
    if results:
        plot_figure33(summary, args.out / "figure33.png")
    summary["wall_time_s"] = time.perf_counter() - t0
    tmp = args.out / "summary.json.tmp"
    tmp.write_text(json.dumps(summary, indent=1) + "\n")
    os.replace(tmp, args.out / "summary.json")
    if not args.quiet:
        for approach in APPROACHES:
            d = summary["approaches"][approach]
            print(
                f"{approach:10s} first median {d['first_iteration_median_ratio']}, final "
                f"median {d['final_iteration_median_ratio']}, median <= 1.2 from iteration "
                f"{d['iterations_to_median_ratio_1_2']}, failures {d['failure_count']}"
            )
        print(f"wrote {args.out} in {summary['wall_time_s']:.2f} s")
    return 130 if interrupted else 0


if __name__ == "__main__":
    sys.exit(main())
