"""What the command-line tools share (no Drake import: ``atlas_drake.train`` uses it)."""

import argparse


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr and exit status 2."""

    def error(self, message):
        self.exit(2, f"error: {message} (see --help)\n")
