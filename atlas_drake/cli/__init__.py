"""What the command-line tools share (no Drake import: `atlas-drake train` needs none)."""

import argparse
from pathlib import Path

#: Formats every figure writer offers (``--format``).
FIGURE_FORMATS = ("png", "pdf", "svg")


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr and exit status 2."""

    def error(self, message):
        self.exit(2, f"error: {message} (see --help)\n")


def dpi(text: str) -> int:
    """An argparse type: a figure resolution, 20 to 1200 dots per inch."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if not 20 <= value <= 1200:
        raise argparse.ArgumentTypeError(f"must be in [20, 1200], got {value}")
    return value


def add_figure_options(parser: argparse.ArgumentParser) -> None:
    """``--format`` (png, pdf, svg) and ``--dpi`` of a figure writer."""
    parser.add_argument(
        "--format", choices=FIGURE_FORMATS, default="png", help="figure file format (png)"
    )
    parser.add_argument("--dpi", type=dpi, default=110, help="figure resolution (110)")


def folder_problem(folder: Path) -> str | None:
    """None when ``folder`` exists (created if missing) and takes files, else why not
    (one line for an ``error:`` message)."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / ".write_probe"
        probe.write_text("")
        probe.unlink()
    except OSError as e:
        return f"cannot write {folder}: {e.strerror or e}"
    return None


def whole_number(minimum: int):
    """An argparse type: an integer of at least ``minimum``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{value} is less than {minimum}")
        return value

    return parse


def add_campaign_options(parser: argparse.ArgumentParser, what: str) -> None:
    """The options of a campaign on Dask (``sweep``, ``fragility``): its spec, its
    folder, the cluster and the figures."""
    parser.add_argument("spec", type=Path, help=f"the {what} spec (YAML)")
    parser.add_argument("--out", type=Path, required=True, help=f"the {what}'s folder")
    parser.add_argument(
        "--workers", type=whole_number(1), default=None, help="local worker processes"
    )
    parser.add_argument("--scheduler", default=None, help="an existing Dask scheduler address")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    add_figure_options(parser)


def campaign_spec(load, path: Path, out: Path):
    """(the spec ``load(path)`` reads, None), or (None, why not in one line) when the spec
    is bad (``sim.campaign.SweepError``) or ``out`` cannot be written."""
    from atlas_drake.sim.campaign import SweepError  # here: --help needs no Drake

    try:
        spec = load(path)
    except SweepError as e:
        return None, str(e)
    return spec, folder_problem(out)


def run_trace(run: Path, out: Path | None, folder_name: str):
    """(the Trace of a run folder or traces.npz, the output folder, None), or
    (None, None, why not in one line); the output folder defaults to the run's
    ``folder_name`` and must be writable."""
    from atlas_drake.analysis.traces import Trace, TraceError  # no Drake either

    path = run / "traces.npz" if run.is_dir() else run
    if not path.is_file():
        return None, None, f"no traces file: {path}"
    try:
        trace = Trace.load(path)
    except TraceError as e:
        return None, None, str(e)
    folder = out or path.parent / folder_name
    return trace, folder, folder_problem(folder)


def add_scenario_options(parser: argparse.ArgumentParser) -> None:
    """``--scenario FILE``, ``--scenario-text YAML`` and ``--set NAME=VALUE`` (applied in
    that order over the defaults: ``sim.scenario.load_scenario``)."""
    parser.add_argument("--scenario", help="scenario YAML overriding the defaults")
    parser.add_argument(
        "--scenario-text",
        help="YAML text applied after --scenario, e.g. '{gait: {step_length: 0.1}}'",
    )
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="one scenario value, e.g. --set gait.step_length=0.15 (repeatable; applied last)",
    )
