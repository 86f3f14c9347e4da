"""Benchmark of the whole-body QP: solvers on the same QPs, the tick's stages, the walk.

1. Collects the QPs of a closed-loop run of ``WholeBodyQpController`` (standing, a
   40 N s forward push on the utorso at 0.3 s, then a right-foot single-support
   stretch: the active sets change): the simulator is stepped to just after each solve
   and the controller's public ``qp(context)`` gives the QP of that context's inputs
   (the estimate and support mode of the solve, the smoother's targets an eighth of a
   plant step later). Each solver, each persistent where it can be, solves the same
   sequence in both formulations:
   - reduced (the controller's, ``QpFormulation.reduced``): beta (32 or 16 edge
     forces), beta >= beta_0 (the min_normal_force floor), 30 torque rows;
   - full (``QpFormulation.full``): [beta; v'] (68 or 52), the 12 or 18 equalities,
     beta >= beta_0, 30 torque rows.
   Solvers, all ``control.qp_solver.QpSolver``: ``DaqpSolver`` (cold: the
   controller's), a ``daqp.Model`` updated in place and warm-started, OSQP 1.x with one
   persistent problem (dense sparsity pattern, ``update(Px, Ax, q, l, u)``,
   warm-started), quadprog (cold, if installed), Drake MathematicalProgram + OsqpSolver
   with the bindings' coefficients updated in place. Reports us per solve (median,
   p90) and the largest deviation of beta from the first solver's.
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

from atlas_drake.control.qp_solver import INF, OPTIMAL, DaqpSolver, Qp  # noqa: E402
from atlas_drake.control.whole_body_qp import STAGES  # noqa: E402
from atlas_drake.kinematics.motion import Sinusoid  # noqa: E402
from atlas_drake.planning.motion_targets import MotionTargets  # noqa: E402
from atlas_drake.robot.contact import SupportMode  # noqa: E402
from atlas_drake.robot.cycle import CONTROL, event_offset  # noqa: E402
from atlas_drake.sim.disturbances import Disturbance  # noqa: E402
from atlas_drake.sim.scenario import Scenario  # noqa: E402
from atlas_drake.sim.station import build_station, make_simulator  # noqa: E402

#: Solve status of a failed solve (``QpSolver``'s convention: < OPTIMAL).
FAILED = -1


# ------------------------------------------------------------------ recording
def _collect(station, duration: float, qps: list) -> np.ndarray:
    """Steps ``station`` to just after each of its controller's solves up to ``duration``
    [s], appending (reduced, full, nb) of each to ``qps``; the stage times [us]."""
    controller = station.controller
    simulator = make_simulator(station)
    period = station.scenario.controller.whole_body_qp.solve_period
    dt = station.plant.time_step()
    offset = event_offset(period, dt, CONTROL)
    solve_times = [0.0, *np.arange(offset, duration, period)]
    context = controller.GetMyContextFromRoot(simulator.get_mutable_context())
    for t in solve_times:
        simulator.AdvanceTo(t + 0.125 * dt)  # the solve done, the plant not stepped yet
        rqp = controller.qp(context)
        qps.append((rqp.qp, controller.formulation.full(rqp.terms), rqp.qp.H.shape[0]))
    return np.array(controller.stage_times_us)


def record_qps(duration: float = 1.2) -> tuple[list, dict]:
    """The QPs of every solve of a pushed stand, then of a single-support stretch."""
    scenario = Scenario()
    scenario.disturbances = [
        Disturbance(time=0.3, duration=0.1, body="utorso", force=[400.0, 0.0, 0.0])
    ]
    qps = []
    stages_ds = _collect(build_station(scenario), duration, qps)

    # Single support on the right foot from the nominal posture (the CoM between the
    # feet: the QP leans on the sole's edge and the CoM task gives way).
    def single(parts):
        q0 = parts.q_nominal[parts.model.q_index]
        return MotionTargets(Sinusoid(q0, np.zeros_like(q0), 0.5), SupportMode.RIGHT)

    stages_ss = _collect(build_station(Scenario(), single), 0.15, qps)
    stages = {
        "double_support": dict(zip(STAGES, np.median(stages_ds, axis=0).tolist(), strict=True)),
        "single_support": dict(zip(STAGES, np.median(stages_ss, axis=0).tolist(), strict=True)),
    }
    for value in stages.values():
        value["total"] = float(sum(value.values()))
    return qps, stages


# -------------------------------------------------------------------- solvers
class DaqpWarm:
    """A persistent ``daqp.Model`` per problem size, updated in place, warm-started."""

    name = "daqp_persistent"

    def __init__(self):
        self.models = {}

    def solve(self, qp: Qp):
        key = qp.H.shape[0]
        m = self.models.get(key)
        sense = _sense(qp)
        if m is None:
            m = self.models[key] = daqp.Model()
            m.setup(qp.H, qp.f, qp.A, qp.upper, qp.lower, sense)
        else:
            m.update(H=qp.H, f=qp.f, A=qp.A, bupper=qp.upper, blower=qp.lower)
        x, _, flag, info = m.solve()
        if flag < OPTIMAL:
            self.models.pop(key)
        return x, int(flag), int(info["iterations"])


class DaqpCold(DaqpSolver):
    name = "daqp_cold"


def _sense(qp: Qp) -> np.ndarray:
    """DAQP's sense flags of a Qp (5 equality, 0 inequality)."""
    rows = len(qp.upper)
    equality = np.zeros(rows, bool) if qp.equality is None else qp.equality
    return np.where(equality, 5, 0).astype(np.int32)


def _general_rows(qp: Qp):
    """(A_all, l, u): the simple bounds as identity rows on top of the general rows."""
    nb, n = qp.num_bounded, qp.H.shape[0]
    A = np.vstack([np.eye(nb, n), qp.A])
    lo, up = qp.lower.copy(), qp.upper.copy()
    lo[lo <= -INF], up[up >= INF] = -np.inf, np.inf
    return A, lo, up


class OsqpPersistent:
    name = "osqp_persistent"

    def __init__(self):
        self.problems = {}  # n -> (problem, upper-triangle mask of P)

    def solve(self, qp: Qp):
        A, lo, up = _general_rows(qp)
        n = qp.H.shape[0]
        entry = self.problems.get(n)
        if entry is None:
            # Dense sparsity patterns (every entry stored, zeros too), so Px and Ax keep
            # their layout from solve to solve; CSC data order is column-major.
            upper = np.triu(np.ones((n, n), dtype=bool))
            P = _dense_csc(np.where(upper, qp.H, 0.0), upper)
            Am = _dense_csc(A, np.ones(A.shape, dtype=bool))
            prob = osqp.OSQP()
            prob.setup(
                P, qp.f, Am, lo, up, verbose=False, eps_abs=1e-6, eps_rel=1e-6,
                polishing=False, warm_starting=True, max_iter=4000,
            )  # fmt: skip
            entry = self.problems[n] = (prob, upper)
        else:
            prob, upper = entry
            prob.update(Px=qp.H.T[upper.T], Ax=A.T.reshape(-1), q=qp.f, l=lo, u=up)
        res = entry[0].solve()
        # OSQP's status 1 solved, 2 solved inaccurate: both count as solved.
        status = int(res.info.status_val) if res.info.status_val in (1, 2) else FAILED
        return np.asarray(res.x), status, int(res.info.iter)


def _dense_csc(M: np.ndarray, mask: np.ndarray) -> sp.csc_matrix:
    """M as CSC storing every entry where mask (zeros too), column-major."""
    rows, cols = np.nonzero(mask.T)  # column-major: (col, row) pairs in order
    return sp.csc_matrix((M[cols, rows], (cols, rows)), shape=M.shape)


class Quadprog:
    name = "quadprog_cold"

    def __init__(self):
        import quadprog

        self.quadprog = quadprog

    def solve(self, qp: Qp):
        A, lo, up = _general_rows(qp)
        rows_eq = np.where(_sense(qp) == 5)[0]
        # quadprog: min 1/2 x^T G x - a^T x s.t. C^T x >= b, the first meq equalities.
        eq = A[rows_eq]
        eqs = set(rows_eq.tolist())
        below = [i for i in range(len(lo)) if i not in eqs and np.isfinite(lo[i])]
        above = [i for i in range(len(up)) if i not in eqs and np.isfinite(up[i])]
        C = np.vstack([eq, A[below], -A[above]])
        b = np.concatenate([lo[rows_eq], lo[below], -up[above]])
        try:
            x, _, _, iterations, _, _ = self.quadprog.solve_qp(qp.H, -qp.f, C.T, b, len(rows_eq))
        except ValueError:  # infeasible or not positive definite
            return np.full(qp.H.shape[0], np.nan), FAILED, 0
        return x, OPTIMAL, int(iterations[0])


class DrakeOsqp:
    name = "drake_mathprog_osqp"

    def __init__(self):
        self.progs = {}
        self.solver = OsqpSolver()
        # No polishing, as OsqpPersistent (with it OSQP prints a line per solve on stdout,
        # into the --json output, even when not verbose).
        self.options = SolverOptions()
        self.options.SetOption(OsqpSolver.id(), "polishing", 0)

    def solve(self, qp: Qp):
        A, lo, up = _general_rows(qp)
        n = qp.H.shape[0]
        entry = self.progs.get(n)
        if entry is None:
            prog = MathematicalProgram()
            x = prog.NewContinuousVariables(n)
            cost = prog.AddQuadraticCost(qp.H, qp.f, x)
            cons = prog.AddLinearConstraint(A, lo, up, x)
            entry = self.progs[n] = (prog, cost, cons)
        prog, cost, cons = entry
        cost.evaluator().UpdateCoefficients(qp.H, qp.f)
        cons.evaluator().UpdateCoefficients(A, lo, up)
        result = self.solver.Solve(prog, None, self.options)
        return result.GetSolution(), OPTIMAL if result.is_success() else FAILED, 0


def compare_solvers(records: list) -> dict:
    """Per form and solver: us per solve (median, p90), failures, and the largest
    deviation of beta from the first solver's (DAQP warm-started)."""
    solvers = [DaqpWarm, DaqpCold, OsqpPersistent, DrakeOsqp]
    try:
        Quadprog()
        solvers.append(Quadprog)
    except ImportError:
        pass
    out = {}
    for form_index, form_name in enumerate(("reduced", "full")):
        reference = None
        for cls in solvers:
            solver = cls()
            times, betas, failures = [], [], 0
            for record in records:
                qp, nb = record[form_index], record[2]
                start = time.perf_counter()
                x, status, _ = solver.solve(qp)
                times.append(1e6 * (time.perf_counter() - start))
                failures += status < OPTIMAL
                betas.append(np.array(x[:nb]))
            if reference is None:
                reference = betas
            dev = max(float(np.abs(b - r).max()) for b, r in zip(betas, reference, strict=True))
            out[f"{form_name}/{cls.name}"] = {
                "median_us": float(np.median(times)),
                "p90_us": float(np.percentile(times, 90)),
                "failures": failures,
                "max_beta_deviation_n": dev,
                "variables": int(records[0][form_index].H.shape[0]),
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
