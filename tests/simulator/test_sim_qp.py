"""simulation.controllers.qp: DAQP's answers against analytic solutions, and its failures told
apart (an infeasible problem may be relaxed by the caller, an ill-posed one is a modelling error).
"""

from __future__ import annotations

import numpy as np
import pytest

from simulation.controllers.qp import INF, DenseQP, IllPosedQP, InfeasibleQP, QPError, solve_qp

#: x1 + x2 <= 1 (row 0) and x1 >= lower (row 1)
A = np.array([[1.0, 1.0], [1.0, 0.0]])


def test_the_constrained_minimum_is_the_projection():
    """Minimum of ½|x - (1, 1)|² with x1 + x2 <= 1: (1, 1) projected onto the half plane."""
    x = solve_qp(np.eye(2), -np.ones(2), A, np.array([1.0, INF]), np.array([-INF, -INF]))
    np.testing.assert_allclose(x, [0.5, 0.5], atol=1e-12)


def test_a_workspace_follows_changing_bounds_and_equalities():
    """The caller writes the changed bounds into the QP's own arrays; the warm-started workspace
    follows them (row 0 is the equality x1 + x2 = upper[0]).
    """
    qp = DenseQP(np.eye(2), -np.ones(2), A, np.array([1.0, INF]), np.array([-INF, -INF]), n_eq=1)
    np.testing.assert_allclose(qp.solve(), [0.5, 0.5], atol=1e-12)
    # x1 + x2 = 3 with x1 >= 2: the active bound gives (2, 1)
    qp.upper[0], qp.lower[1] = 3.0, 2.0
    np.testing.assert_allclose(qp.solve(), [2.0, 1.0], atol=1e-12)
    # a new cost: min ½|x - (3, 0)|² on x1 + x2 = 3, x1 >= 2 gives (3, 0)
    np.testing.assert_allclose(qp.solve(f=np.array([-3.0, 0.0])), [3.0, 0.0], atol=1e-12)


def test_a_workspace_rejects_arrays_that_do_not_fit():
    with pytest.raises(ValueError, match="do not fit 2 variables"):
        DenseQP(np.eye(2), np.zeros(2), A, np.array([1.0, INF, 0.0]), np.zeros(3))


def test_infeasible_and_ill_posed_problems_raise_distinct_errors():
    with pytest.raises(InfeasibleQP) as infeasible:  # x1 + x2 <= 1, x1 >= 2 and x2 >= 0
        solve_qp(
            np.eye(2),
            np.zeros(2),
            np.vstack([A, [0.0, 1.0]]),
            np.array([1.0, INF, INF]),
            np.array([-INF, 2.0, 0.0]),
        )
    assert infeasible.value.exitflag == -1
    with pytest.raises(IllPosedQP) as ill_posed:  # a concave cost
        solve_qp(-np.eye(2), np.zeros(2), A, np.array([1.0, INF]), np.array([-INF, -INF]))
    assert ill_posed.value.exitflag == -5 and "positive definite" in str(ill_posed.value)
    assert not isinstance(ill_posed.value, InfeasibleQP) and isinstance(ill_posed.value, QPError)
