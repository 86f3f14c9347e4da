"""The walk against the plant alone: ``walk_over_plant_ratio`` of the default 2-step walk.

One run measures both: the closed-loop 2-step walk (seed 0, default scenario: the
whole-body QP on noisy sensors) simulating 14 s, and the plant alone simulating the same
time with the same step (``bench_qp.walk_ratio``); also the same walk on the exact state
(``:perfect``) and with the computed-torque baseline, for comparison. Reports wall and
CPU (process) ratios and the controller's tick median.

Usage: ``python benchmarks/bench_walk.py [--json] [--modes whole_body_qp ...]``.
"""

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_qp import walk_ratio  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", action="store_true")
    parser.add_argument(
        "--modes",
        nargs="+",
        default=["whole_body_qp", "whole_body_qp:perfect", "computed_torque:perfect"],
        help="controller modes (whole_body_qp@N: solve every N ms; :perfect: exact state)",
    )
    args = parser.parse_args()
    results = [walk_ratio(mode) for mode in args.modes]
    report = {"walk_over_plant_ratio": results[0]["walk_over_plant_ratio"], "walks": results}
    print(json.dumps(report) if args.json else json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
