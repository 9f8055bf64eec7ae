"""Frame and unit checks that refuse a wrong conversion (run by every log importer; use
them in any converter that writes the CSV contract).

- gravity: on the quietest 10 % of samples (smallest |w|), an accelerometer reads the
  reaction to gravity, ``f_B = R_WB^T (0, 0, +g)`` (ENU z up, body FLU: +g on the thrust
  axis in hover or at rest). The median ``|f_B - R_WB^T g e_z|`` must stay below
  :data:`GRAVITY_TOL_MPS2` (0.25 g): a sign flip of z reads ~2 g off, a swapped axis ~1.4 g,
  vibration and a bias a few percent of g.
- velocity: over 1 s windows the position increment equals the integral of the velocity
  (same frame, signs and clock; trapezoidal rule). Where the vehicle moved > 0.5 m, the
  median mismatch must stay below half the median motion (a sign error makes it twice the
  motion, a swapped axis ~1.4 times).
- unit quaternions: :func:`sim.importers.csv_contract.check_quaternion`.
"""

from __future__ import annotations

import numpy as np

from sim.importers.csv_contract import ContractError, check_quaternion
from sim.recording import Recording
from sim.rotations import quat_to_rotmat

G_MPS2 = 9.80665
GRAVITY_TOL_MPS2 = 0.25 * G_MPS2
MOVED_M = 0.5
VELOCITY_TOL = 0.5


def gravity_mismatch_mps2(rec: Recording) -> float:
    """Median |f_B - R_WB^T (0, 0, g)| over the quietest 10 % of samples, m/s^2."""
    w = np.linalg.norm(rec.vec("w_B_radps"), axis=1)
    calm = w <= np.quantile(w, 0.1)
    R = quat_to_rotmat(rec.quat("q_WB")[calm])
    g_B = np.einsum("nji,j->ni", R, np.array([0.0, 0.0, G_MPS2]))
    return float(np.median(np.linalg.norm(rec.vec("acc_B_mps2")[calm] - g_B, axis=1)))


def velocity_mismatch(rec: Recording) -> tuple[float, float]:
    """(median |dp - int v dt| where the vehicle moved > 0.5 m in 1 s, median motion
    there), m; (0, 0) when it never moved that much."""
    from scipy.integrate import cumulative_trapezoid

    p = rec.vec("p_W_m")
    v = rec.vec("v_W_mps")
    t = rec.t_s
    k = max(1, round(1.0 / float(np.median(np.diff(t)))))
    if len(t) <= k:
        return 0.0, 0.0
    integ = cumulative_trapezoid(v, t, axis=0, initial=0.0)
    err = np.abs((p[k:] - p[:-k]) - (integ[k:] - integ[:-k]))
    moved = np.abs(p[k:] - p[:-k])
    m = moved > MOVED_M
    if not m.any():
        return 0.0, 0.0
    return float(np.median(err[m])), float(np.median(moved[m]))


def check_conversion(rec: Recording) -> None:
    """Raise :class:`ContractError` naming the column group when a check fails."""
    check_quaternion(rec)
    if rec.has_vec("acc_B_mps2") and np.all(np.isfinite(rec.vec("acc_B_mps2"))):
        e = gravity_mismatch_mps2(rec)
        if e > GRAVITY_TOL_MPS2:
            raise ContractError(
                f"field 'acc_B_mps2_z': at rest the specific force is {e:.2f} m/s^2 from "
                f"R_WB^T (0, 0, +g) (> {GRAVITY_TOL_MPS2:.2f}): wrong frame conversion "
                "(world ENU z up, body FLU, +g on the thrust axis)"
            )
    err, moved = velocity_mismatch(rec)
    if moved > 0 and err > VELOCITY_TOL * moved:
        raise ContractError(
            f"field 'v_W_mps_x': position increments over 1 s differ from the integrated "
            f"velocity by {err:.2f} m where the vehicle moved {moved:.2f} m: velocity and "
            "position are not in the same frame, sign or clock"
        )
