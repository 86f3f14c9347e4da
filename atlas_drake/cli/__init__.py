"""What the command-line tools share (no Drake import: `atlas-drake train` needs none)."""

import argparse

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
