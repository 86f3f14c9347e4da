"""``atlas-drake``: one command for what a user does, a subcommand each.

``atlas-drake COMMAND [OPTIONS]`` (also ``python -m atlas_drake COMMAND``) runs that
command's module in this package, whose ``main(argv, prog)`` parses the options, calls
one library function and prints. ``atlas-drake COMMAND --help`` gives its options.
"""

import argparse
import importlib
import sys

from atlas_drake.cli import OneLineParser

#: name -> (module in atlas_drake.cli, one line of help), in the order --help lists them.
COMMANDS = {
    "run": ("run_command", "walk (--steps N, or --goal X Y YAW) and write a run folder"),
    "train": ("train_command", "the thesis' curriculum experiment (Fig. 33) and its ablation"),
    "exams": ("exams_command", "the controller's exams: stand, tracking, step, push"),
    "sweep": ("sweep_command", "a robustness campaign: one walk per case, on Dask"),
    "fragility": ("fragility_command", "fragility curves: survival against a factor, by seeds"),
    "plots": ("plots_command", "redraw a run folder's figures"),
    "compare": ("compare_command", "compare run folders (or sweeps): table and overlays"),
    "traces": ("traces_command", "export a run's logged traces (CSV)"),
}

PROG = "atlas-drake"


def _parser() -> OneLineParser:
    lines = "\n".join(f"  {name:10s} {text}" for name, (_, text) in COMMANDS.items())
    parser = OneLineParser(
        prog=PROG,
        description="Learned static walking for the Atlas humanoid on Drake.",
        epilog=f"commands:\n{lines}\n\n'{PROG} COMMAND --help' gives a command's options.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("command", choices=list(COMMANDS), metavar="COMMAND", help="see below")
    parser.add_argument("options", nargs="...", metavar="...", help="the command's options")
    return parser


def main(argv=None) -> int:
    """Runs ``atlas-drake COMMAND ...``; returns the command's exit status."""
    argv = sys.argv[1:] if argv is None else list(argv)
    args = _parser().parse_args(argv[:1])  # --help, or the command's name
    module, _ = COMMANDS[args.command]
    command = importlib.import_module(f"atlas_drake.cli.{module}")
    return command.main(argv[1:], prog=f"{PROG} {args.command}")


if __name__ == "__main__":
    sys.exit(main())
