"""Benchmark of the whole-body QP: solvers on the same QPs, the tick's stages, the walk.

1. Records the QPs of a closed-loop run of ``WholeBodyQpController`` (standing, a
   40 N s forward push on the utorso at 0.3 s, then a right-foot single-support
   stretch: the active sets change) and replays the same sequence with each solver,
   each persistent where it can be, in both formulations:
   - reduced (the controller's): beta (32 or 16 edge forces), beta >= beta_0 (the
     min_normal_force floor), 30 torque rows;
   - full: [beta; v'] (68 or 52), the 12 or 18 equalities, beta >= beta_0, 30 torque rows.
   Solvers: DAQP ``daqp.Model`` updated in place and warm-started, ``daqp.solve``
   (cold: the controller's), OSQP 1.x with one persistent problem (dense sparsity pattern,
   ``update(Px, Ax, q, l, u)``, warm-started), quadprog (cold, if installed), Drake
   MathematicalProgram + OsqpSolver with the bindings' coefficients updated in place.
   Reports us per solve (median, p90) and the largest deviation of beta from DAQP's.
2. The controller's tick by stage (``WholeBodyQpController.stage_times_us``), medians.
3. ``walk_over_plant_ratio``: wall time of a closed-loop 2-step walk (seed 0, 14 s
   simulated) over the plant alone (implicit PD actuators holding the nominal posture)
   simulating the same time with the same step (the two in turns of 0.5 s simulated,
   ``bench_walk.walk_ratio``), for each ``--modes`` entry
   (``whole_body_qp``, ``whole_body_qp@2`` = solve period 2 ms, ``computed_torque``),
   all in this run; and the same ratio of CPU (process) times, steadier when the
   machine is shared.

Usage: ``python benchmarks/bench_qp.py [--json] [--skip-walk] [--modes ...]``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import daqp  # noqa: E402
import osqp  # noqa: E402
import scipy.sparse as sp  # noqa: E402
from bench_walk import walk_ratio  # noqa: E402
from pydrake.solvers import MathematicalProgram, OsqpSolver, SolverOptions  # noqa: E402

from atlas_drake.control.whole_body_qp import STAGES  # noqa: E402
from atlas_drake.kinematics.motion import Sinusoid  # noqa: E402
from atlas_drake.planning.motion_targets import MotionTargets  # noqa: E402
from atlas_drake.robot.contact import SupportMode  # noqa: E402
from atlas_drake.sim.disturbances import Disturbance  # noqa: E402
from atlas_drake.sim.scenario import Scenario  # noqa: E402
from atlas_drake.sim.station import build_station, make_simulator  # noqa: E402

INF = 1e30


# ------------------------------------------------------------------ recording
def record_qps(duration: float = 1.2) -> tuple[list, dict]:
    """The QP data of every solve of a pushed stand, then a single-support stretch."""
    scenario = Scenario()
    scenario.disturbances = [
        Disturbance(time=0.3, duration=0.1, body="utorso", force=[400.0, 0.0, 0.0])
    ]
    records = []

    def recorder(data):
        records.append(data)

    station = build_station(scenario)
    station.controller.qp_recorder = recorder
    simulator = make_simulator(station)
    simulator.AdvanceTo(duration)
    stages_ds = np.array(station.controller.stage_times_us)

    # Single support on the right foot from the nominal posture (the CoM between the
    # feet: the QP leans on the sole's edge and the CoM task gives way).
    def single(parts):
        q0 = parts.q_nominal[parts.model.q_index]
        return MotionTargets(Sinusoid(q0, np.zeros_like(q0), 0.5), SupportMode.RIGHT)

    station = build_station(Scenario(), single)
    station.controller.qp_recorder = recorder
    simulator = make_simulator(station)
    simulator.AdvanceTo(0.15)
    stages_ss = np.array(station.controller.stage_times_us)
    stages = {
        "double_support": dict(zip(STAGES, np.median(stages_ds, axis=0).tolist(), strict=True)),
        "single_support": dict(zip(STAGES, np.median(stages_ss, axis=0).tolist(), strict=True)),
    }
    for value in stages.values():
        value["total"] = float(sum(value.values()))
    return records, stages


def full_form(r: dict) -> dict:
    """The same QP over x = [beta; v'] (the controller's before the elimination)."""
    nb, nv, mc = r["H"].shape[0], r["Hv"].shape[0], r["C"].shape[0]
    n = nb + nv
    H = np.zeros((n, n))
    H[:nb, :nb] = r["Hb"]
    H[nb:, nb:] = r["Hv"]
    f = np.concatenate([r["fb"], -r["g"]])
    G = r["G"]
    A = np.zeros((mc + nv - 6, n))
    A[:mc, nb:] = r["C"]
    A[mc - 6 : mc, :nb] = -G[:6]  # M_b v' - G_b beta = -h_b
    A[mc:, :nb] = -G[6:]
    A[mc:, nb:] = r["M"][6:]
    h = r["h"]
    bu = np.concatenate([np.full(nb, INF), r["d0"], r["limits_v"] - h[6:]])
    bl = np.concatenate([r["bl"][:nb], r["d0"], -r["limits_v"] - h[6:]])  # beta >= beta_0
    sense = np.zeros(nb + A.shape[0], dtype=np.int32)
    sense[nb : nb + mc] = 5
    return {"H": H, "f": f, "A": A, "bu": bu, "bl": bl, "sense": sense, "nb": nb}


def reduced_form(r: dict) -> dict:
    nb = r["H"].shape[0]
    sense = np.zeros(len(r["bu"]), dtype=np.int32)
    keys = ("H", "f", "A", "bu", "bl")
    return {**{k: r[k] for k in keys}, "sense": sense, "nb": nb}


# -------------------------------------------------------------------- solvers
class DaqpPersistent:
    name = "daqp_persistent"

    def __init__(self):
        self.models = {}

    def solve(self, q):
        key = q["H"].shape[0]
        m = self.models.get(key)
        if m is None:
            m = self.models[key] = daqp.Model()
            m.setup(q["H"], q["f"], q["A"], q["bu"], q["bl"], q["sense"])
        else:
            m.update(H=q["H"], f=q["f"], A=q["A"], bupper=q["bu"], blower=q["bl"])
        x, _, flag, _ = m.solve()
        if flag < 1:
            self.models.pop(key)
        return x[: q["nb"]], flag >= 1


class DaqpCold:
    name = "daqp_cold"

    def solve(self, q):
        x, _, flag, _ = daqp.solve(q["H"], q["f"], q["A"], q["bu"], q["bl"], q["sense"])
        return x[: q["nb"]], flag >= 1


def _general_rows(q):
    """(A_all, l, u): the simple bounds as identity rows on top of the general rows."""
    nb, n = q["nb"], q["H"].shape[0]
    A = np.vstack([np.eye(nb, n), q["A"]])
    lo, up = q["bl"].copy(), q["bu"].copy()
    lo[lo <= -INF], up[up >= INF] = -np.inf, np.inf
    return A, lo, up


class OsqpPersistent:
    name = "osqp_persistent"

    def __init__(self):
        self.problems = {}  # n -> (problem, upper-triangle mask of P)

    def solve(self, q):
        A, lo, up = _general_rows(q)
        n = q["H"].shape[0]
        entry = self.problems.get(n)
        if entry is None:
            # Dense sparsity patterns (every entry stored, zeros too), so Px and Ax keep
            # their layout from solve to solve; CSC data order is column-major.
            upper = np.triu(np.ones((n, n), dtype=bool))
            P = _dense_csc(np.where(upper, q["H"], 0.0), upper)
            Am = _dense_csc(A, np.ones(A.shape, dtype=bool))
            prob = osqp.OSQP()
            prob.setup(
                P, q["f"], Am, lo, up, verbose=False, eps_abs=1e-6, eps_rel=1e-6,
                polishing=False, warm_starting=True, max_iter=4000,
            )  # fmt: skip
            entry = self.problems[n] = (prob, upper)
        else:
            prob, upper = entry
            prob.update(Px=q["H"].T[upper.T], Ax=A.T.reshape(-1), q=q["f"], l=lo, u=up)
        res = entry[0].solve()
        ok = res.info.status_val in (1, 2)  # solved, solved inaccurate
        return np.asarray(res.x)[: q["nb"]], ok


def _dense_csc(M: np.ndarray, mask: np.ndarray) -> sp.csc_matrix:
    """M as CSC storing every entry where mask (zeros too), column-major."""
    rows, cols = np.nonzero(mask.T)  # column-major: (col, row) pairs in order
    return sp.csc_matrix((M[cols, rows], (cols, rows)), shape=M.shape)


class Quadprog:
    name = "quadprog_cold"

    def __init__(self):
        import quadprog

        self.quadprog = quadprog

    def solve(self, q):
        A, lo, up = _general_rows(q)
        rows_eq = np.where(q["sense"] == 5)[0]
        # quadprog: min 1/2 x^T G x - a^T x s.t. C^T x >= b, the first meq equalities.
        eq = A[rows_eq]
        eqs = set(rows_eq.tolist())
        below = [i for i in range(len(lo)) if i not in eqs and np.isfinite(lo[i])]
        above = [i for i in range(len(up)) if i not in eqs and np.isfinite(up[i])]
        C = np.vstack([eq, A[below], -A[above]])
        b = np.concatenate([lo[rows_eq], lo[below], -up[above]])
        x = self.quadprog.solve_qp(q["H"], -q["f"], C.T, b, len(rows_eq))[0]
        return x[: q["nb"]], True


class DrakeOsqp:
    name = "drake_mathprog_osqp"

    def __init__(self):
        self.progs = {}
        self.solver = OsqpSolver()
        # No polishing, as OsqpPersistent (with it OSQP prints a line per solve on stdout,
        # into the --json output, even when not verbose).
        self.options = SolverOptions()
        self.options.SetOption(OsqpSolver.id(), "polishing", 0)

    def solve(self, q):
        A, lo, up = _general_rows(q)
        n = q["H"].shape[0]
        entry = self.progs.get(n)
        if entry is None:
            prog = MathematicalProgram()
            x = prog.NewContinuousVariables(n)
            cost = prog.AddQuadraticCost(q["H"], q["f"], x)
            cons = prog.AddLinearConstraint(A, lo, up, x)
            entry = self.progs[n] = (prog, cost, cons)
        prog, cost, cons = entry
        cost.evaluator().UpdateCoefficients(q["H"], q["f"])
        cons.evaluator().UpdateCoefficients(A, lo, up)
        result = self.solver.Solve(prog, None, self.options)
        return result.GetSolution()[: q["nb"]], result.is_success()


def compare_solvers(records: list) -> dict:
    solvers = [DaqpPersistent, DaqpCold, OsqpPersistent, DrakeOsqp]
    try:
        Quadprog()
        solvers.append(Quadprog)
    except ImportError:
        pass
    out = {}
    for form_name, form in (("reduced", reduced_form), ("full", full_form)):
        qps = [form(r) for r in records]
        reference = None
        for cls in solvers:
            solver = cls()
            times, betas, failures = [], [], 0
            for q in qps:
                start = time.perf_counter()
                beta, ok = solver.solve(q)
                times.append(1e6 * (time.perf_counter() - start))
                failures += not ok
                betas.append(np.array(beta))
            if reference is None:
                reference = betas
            dev = max(float(np.abs(b - r).max()) for b, r in zip(betas, reference, strict=True))
            out[f"{form_name}/{cls.name}"] = {
                "median_us": float(np.median(times)),
                "p90_us": float(np.percentile(times, 90)),
                "failures": failures,
                "max_beta_deviation_n": dev,
                "variables": int(qps[0]["H"].shape[0]),
            }
    out["solves"] = len(records)
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--skip-walk", action="store_true", help="no walk ratio")
    parser.add_argument(
        "--modes", default="whole_body_qp,whole_body_qp@2,computed_torque", help="walk ratios"
    )
    args = parser.parse_args(argv)
    records, stages = record_qps()
    out = {"solvers": compare_solvers(records), "tick_stages_us_median": stages}
    if not args.skip_walk:
        out["walk"] = [walk_ratio(m) for m in args.modes.split(",")]
    print(json.dumps(out, indent=None if args.json else 2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
