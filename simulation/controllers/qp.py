"""Dense quadratic programs of the controllers, solved with DAQP (MIT licence, dual active set).

    minimize ½ xᵀ H x + fᵀ x   subject to   lower ≤ A x ≤ upper,   A[equality] x = upper[equality]

:class:`DenseQP` keeps one solver workspace and one set of problem arrays per problem structure:
the caller writes the entries that changed into the arrays in place (a controller step changes
blocks of A and the bounds, rarely H), :meth:`DenseQP.solve` hands them to the workspace and
DAQP starts from the previous working set (warm start), so a control step costs the
factorisation updates of a few active-set changes instead of a new set-up.

Failures are told apart by DAQP's exit flag: :class:`InfeasibleQP` (the constraints admit no x:
the caller may relax them), :class:`IllPosedQP` (H not positive definite, cost unbounded below,
an over-determined working set: a modelling error, never to be relaxed away) and
:class:`QPNotSolved` (cycling or iteration limit).
"""

from __future__ import annotations

import daqp
import numpy as np

#: DAQP's constraint type flags (``sense``)
_INEQUALITY, _EQUALITY = 0, 5
#: DAQP exit flags: 1 optimal, 2 optimal with soft constraints relaxed (not used here)
_SOLVED = (1, 2)
_INFEASIBLE = -1
_ILL_POSED = {-3: "the cost is unbounded below (H singular along a free direction)",
              -5: "H is not positive definite", -6: "the initial working set is over-determined"}
_NOT_SOLVED = {-2: "the active set cycles", -4: "the iteration limit was reached"}
#: bound used for "no bound" (DAQP treats |bound| >= 1e30 as infinite)
INF = 1e30


class QPError(ArithmeticError):
    """The QP has no solution; ``exitflag``: DAQP's code."""

    def __init__(self, message: str, exitflag: int):
        super().__init__(f"{message} (DAQP exit flag {exitflag})")
        self.exitflag = exitflag


class InfeasibleQP(QPError):
    """No x satisfies the constraints."""


class IllPosedQP(QPError):
    """The problem is malformed (non-convex or unbounded cost, degenerate constraints)."""


class QPNotSolved(QPError):
    """The solver stopped without an answer (cycling, iteration limit)."""


def _check(exitflag: int) -> None:
    if exitflag in _SOLVED:
        return
    if exitflag == _INFEASIBLE:
        raise InfeasibleQP("the constraints are infeasible", exitflag)
    if exitflag in _ILL_POSED:
        raise IllPosedQP(_ILL_POSED[exitflag], exitflag)
    raise QPNotSolved(_NOT_SOLVED.get(exitflag, "unknown failure"), exitflag)


class DenseQP:
    """One QP structure (n variables, m constraint rows, the first ``n_eq`` of them equalities),
    solved repeatedly with changing data; see the module docstring for the problem form.

    ``H`` (n, n), ``f`` (n,): the cost; ``A`` (m, n), ``upper``/``lower`` (m,): the constraints,
    ±:data:`INF` where a bound is absent, equality rows taking their value from ``upper``. The
    QP keeps its own copies as the attributes ``A``, ``upper`` and ``lower``: the caller writes
    the entries that change into them, in place, then calls :meth:`solve`.
    """

    def __init__(self, H: np.ndarray, f: np.ndarray, A: np.ndarray, upper: np.ndarray,
                 lower: np.ndarray, n_eq: int = 0):
        self.H, self.f = _array(H).copy(), _array(f).copy()
        self.A, self.upper = _array(A).copy(), _array(upper).copy()
        self.lower = _array(lower).copy()
        if self.A.shape != (len(self.upper), len(self.f)) or self.lower.shape != self.upper.shape:
            raise ValueError(f"A {self.A.shape}, upper {self.upper.shape} and lower "
                             f"{self.lower.shape} do not fit {len(self.f)} variables")
        self.n_eq = n_eq
        self._sense = np.full(len(self.upper), _INEQUALITY, dtype=np.int32)
        self._sense[:n_eq] = _EQUALITY
        self._model: daqp.Model | None = None

    def solve(self, H: np.ndarray | None = None, f: np.ndarray | None = None) -> np.ndarray:
        """x* (n,) for the current ``A``, ``upper`` and ``lower``; ``H``/``f`` given: the new
        cost. Raises :class:`QPError`.

        The workspace's previous working set is the warm start. When it does not converge (it
        can make the active set cycle on an infeasible problem) the problem is solved cold by
        DAQP's one-shot solver, and the workspace set up anew for the next call.
        """
        self.lower[:self.n_eq] = self.upper[:self.n_eq]
        new_cost = {}  # given to the workspace only when changed (a new H is refactorised)
        if H is not None:
            self.H = new_cost["H"] = _array(H)
        if f is not None:
            self.f = new_cost["f"] = _array(f)
        if self._model is not None and self._model.update(
                A=self.A, bupper=self.upper, blower=self.lower, **new_cost) >= 0:
            x, _, exitflag, _ = self._model.solve()
            if exitflag not in _NOT_SOLVED:
                _check(exitflag)
                return np.asarray(x)
        x, _, exitflag, _ = daqp.solve(self.H, self.f, self.A, self.upper, self.lower, self._sense)
        _check(exitflag)
        self._model = daqp.Model()
        if self._model.setup(self.H, self.f, self.A, self.upper, self.lower, self._sense)[0] < 0:
            self._model = None
        return np.asarray(x)


def _array(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=float)


def solve_qp(H: np.ndarray, f: np.ndarray, A: np.ndarray, upper: np.ndarray,
             lower: np.ndarray) -> np.ndarray:
    """One-off inequality QP (no workspace kept); raises :class:`QPError`."""
    x, _, exitflag, _ = daqp.solve(_array(H), _array(f), _array(A), _array(upper), _array(lower))
    _check(exitflag)
    return np.asarray(x)
