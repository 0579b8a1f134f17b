"""Eq. 36 of Spyrakos-Papastavridis et al. ("Lyapunov stability margins for humanoid robot
balancing"): the CoP bound of the sagittal double-support model, shared by the PI
(``stability.programs``) and the generator (``simulation.controllers.series_elastic``). Pinocchio
only, no MuJoCo.

Model (paper §II): d sagittal DoFs (ankle, knee, hip) driven by n series-elastic drives; the drive
matrix S_m (n, d) has a 1 where drive i acts on DoF j (in double support both legs' drives act on
each DoF: n_j = 2). With the drives' stiffness P and motor position gains V_TG K_m1 (n,) [N m/rad]:

    T_D = [[S_m^T P S_m, -S_m^T P], [-P S_m, V_TG K_m1 + P]]                 (eq. 7)
    delta = lambda_min(T_D) - alpha > 0                                        (eq. 35)
    |X_cop - X_cop_d| <= k sqrt(V_T),
    k = sqrt(2 (n_max + 1)) |G S_m^T P| / (sqrt(delta) m g)                  (eq. 36)

with n_max = max_j n_j, G selecting the ankle DoF (its row of S_m^T P) and alpha a bound of the
gravity Hessian |d^2 U_g / dq^2| of the model (eq. 4; ``sagittal_alpha``: its 2-norm at q_d with
the feet fixed). The trigger energies put the bound on the support polygon's front and rear edges:
``E = (dX / k)^2`` (``trigger_energy``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # imported where used: ``pibench list-pis`` does not load Pinocchio
    import pinocchio as pin


@dataclass(frozen=True)
class SagittalModel:
    """The paper's drive model: ``drive_matrix`` S_m (n, d) of 0/1, ``stiffness`` P and
    ``motor_gain`` V_TG K_m1 (n,) N m/rad per drive, ``ankle`` (d,) bool: the DoFs G sums to the
    ankle torque.
    """

    drive_matrix: np.ndarray
    stiffness: np.ndarray
    motor_gain: np.ndarray
    ankle: np.ndarray

    @property
    def td_matrix(self) -> np.ndarray:
        """T_D (d + n, d + n) of eq. 7, N m/rad."""
        S, P = self.drive_matrix, np.diag(self.stiffness)
        return np.block([[S.T @ P @ S, -S.T @ P], [-P @ S, np.diag(self.motor_gain) + P]])

    @property
    def n_max(self) -> int:
        """Largest number of drives on one DoF."""
        return int(self.drive_matrix.sum(axis=0).max())

    @property
    def lambda_min(self) -> float:
        """Smallest eigenvalue of T_D, N m/rad."""
        return float(np.linalg.eigvalsh(self.td_matrix).min())

    def ankle_gain(self) -> float:
        """|G S_m^T P|, N m/rad: norm of the ankle row(s) of S_m^T P, summed."""
        return float(
            np.linalg.norm(self.ankle.astype(float) @ (self.drive_matrix.T * self.stiffness))
        )

    def cop_gain(self, alpha: float, mass: float, g: float) -> float:
        """K of eq. 36 (m / sqrt(J)) for ``alpha`` N m/rad, ``mass`` kg, ``g`` m/s^2; NaN when
        delta = lambda_min(T_D) - alpha <= 0 (the gains give no guarantee).
        """
        delta = self.lambda_min - alpha
        if delta <= 0:
            return float("nan")
        return float(
            np.sqrt(2.0 * (self.n_max + 1)) * self.ankle_gain() / (np.sqrt(delta) * mass * g)
        )


def drive_matrix(dofs: list[list[int]] | tuple[tuple[int, ...], ...], n_drives: int) -> np.ndarray:
    """S_m (n_drives, d): 1 where drive i (an index) is listed in DoF j."""
    S = np.zeros((n_drives, len(dofs)))
    for j, drives in enumerate(dofs):
        S[list(drives), j] = 1.0
    return S


def trigger_energy(edge_offset: float, k: float) -> float:
    """Energy (J) at which the eq. 36 bound reaches an edge ``edge_offset`` m from X_cop_d."""
    return float((edge_offset / k) ** 2)


def sagittal_alpha(
    model: pin.Model, q_d: np.ndarray, foot_frame: int, dof_q_indices, step: float = 1e-3
) -> float:
    """Alpha (eq. 4): 2-norm of the gravity Hessian d^2 U_g / dq^2 (N m/rad) of the sagittal model
    at ``q_d`` (nq,), by central differences of ``step`` rad.

    DoF j moves the configuration entries ``dof_q_indices[j]`` (the joints of its drives) together;
    the base follows so that the frame ``foot_frame`` (id) keeps its pose at q_d (double support,
    feet fixed). U_g = -m g . c (J).
    """
    import pinocchio as pin

    data = model.createData()
    mass = pin.computeTotalMass(model)
    pin.framesForwardKinematics(model, data, q_d)
    foot_d = data.oMf[foot_frame].copy()
    neutral_base = pin.neutral(model)[:7]

    def potential(delta: np.ndarray) -> float:
        q = np.array(q_d, dtype=float)
        for k, idx in enumerate(dof_q_indices):
            q[list(idx)] += delta[k]
        q[:7] = neutral_base
        pin.framesForwardKinematics(model, data, q)
        base = foot_d * data.oMf[foot_frame].inverse()
        q[:3] = base.translation
        q[3:7] = pin.Quaternion(base.rotation).coeffs()
        return float(-mass * model.gravity.linear @ pin.centerOfMass(model, data, q))

    d = len(dof_q_indices)
    eye = np.eye(d) * step
    H = np.empty((d, d))
    for i in range(d):
        for j in range(d):
            H[i, j] = (potential(eye[i] + eye[j]) - potential(eye[i] - eye[j])
                       - potential(eye[j] - eye[i]) + potential(-eye[i] - eye[j])) / (4 * step**2)
    return float(np.linalg.norm(H, 2))
