"""Dense QP solvers behind one small interface: ``Qp``, ``QpSolver``, ``DaqpSolver``.

``Qp`` is the problem form (DAQP's): simple bounds on the leading variables, then
general linear rows, all two-sided. A ``QpSolver`` maps one to ``(x, status,
iterations)``; the whole-body QP uses ``DaqpSolver`` and ``benchmarks/bench_qp.py``
puts other solvers behind the same protocol to compare them on the controller's QPs.
"""

from dataclasses import dataclass
from typing import Protocol

import daqp
import numpy as np

#: Bounds at or beyond it are absent (DAQP's infinity).
INF = 1e30
#: Solve status (DAQP's exit flags): 1 optimal; >= 1 solved; < 1 failed (-1 infeasible).
OPTIMAL = 1
#: DAQP's constraint sense flags.
_INEQUALITY, _EQUALITY = 0, 5


@dataclass(slots=True)
class Qp:
    """``min 1/2 x^T H x + f^T x`` subject to ``lower <= [x[:nb]; A x] <= upper``.

    ``nb = len(lower) - A.shape[0]`` leading variables have simple bounds; ``equality``
    (bool, one per row of ``[x[:nb]; A x]``, None: none) marks the rows held at
    ``lower = upper``. Bounds at or beyond ``INF`` in size are absent.
    """

    H: np.ndarray  # (n, n), symmetric positive definite
    f: np.ndarray  # (n,)
    A: np.ndarray  # (m, n)
    lower: np.ndarray  # (nb + m,)
    upper: np.ndarray  # (nb + m,)
    equality: np.ndarray | None = None

    @property
    def num_bounded(self) -> int:
        """nb: how many leading variables have simple bounds."""
        return len(self.lower) - self.A.shape[0]


class QpSolver(Protocol):
    """Solves a ``Qp``: ``(x, status, iterations)`` with status as ``OPTIMAL`` (>= 1
    solved, < 1 failed: x is then not a solution)."""

    def solve(self, qp: Qp) -> tuple[np.ndarray, int, int]: ...


class DaqpSolver:
    """DAQP (a dual active-set method for dense QPs), solved cold: no active set is kept
    from an earlier solve, so a solution is a function of its QP alone (two simulators
    sharing the controller never see each other's active sets)."""

    def __init__(self, iteration_limit: int = 1000, primal_tolerance: float = 1e-6):
        self._settings = {"iter_limit": iteration_limit, "primal_tol": primal_tolerance}
        self._inequalities = {}  # row count -> all-inequality sense flags (read-only)

    def solve(self, qp: Qp) -> tuple[np.ndarray, int, int]:
        rows = len(qp.upper)
        if qp.equality is None:
            sense = self._inequalities.get(rows)
            if sense is None:
                sense = self._inequalities[rows] = np.full(rows, _INEQUALITY, dtype=np.int32)
        else:
            sense = np.where(qp.equality, _EQUALITY, _INEQUALITY).astype(np.int32)
        x, _, flag, info = daqp.solve(qp.H, qp.f, qp.A, qp.upper, qp.lower, sense, **self._settings)
        return x, int(flag), int(info["iterations"])
