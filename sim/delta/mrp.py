"""Modified Rodrigues Parameters with shadow-set switching (seed 001 Sec. 2.6.1) and the
conversion of the thesis frames to the twin's world/body convention.

- (2.72) ``sigma = beta_1:3 / (1 + beta_0)``; (2.74) its inverse; (2.73) the shadow set
  ``sigma^S = -sigma / |sigma|^2``. The integrator switches to the shadow set whenever
  ``|sigma| > 1`` (the thesis's choice: on ``|sigma| = 1`` both sets coincide), so
  ``|sigma| <= 1`` and the attitude description is non-singular, also nose-up in hover
  (``sigma = (0, tan(pi/8), 0)``, thesis Sec. 4.1).
- The Euler parameters beta of R_o^b (Schaub's DCM convention) are the Hamilton quaternion
  (scalar first) of the active rotation B -> I, i.e. ``R(beta) = (R_o^b)^T``.
- Recording frame (docs/delta-model.md): W is ENU (z up) and the recorded body frame B' is
  the thesis body frame turned z-up, FLU (x nose, y left wing, z out of the top of the wing).
  ``q_WB' = q_(ENU<-NED) * beta * q_(FRD<-FLU)`` with ``q_(ENU<-NED) = (0, 1, 1, 0)/sqrt 2``
  and ``q_(FRD<-FLU) = (0, 1, 0, 0)``; vectors: ``(x, y, z)_ENU = (y, x, -z)_NED``,
  ``(x, y, z)_FLU = (x, -y, -z)_FRD``.
"""

from __future__ import annotations

import math

import numpy as np

from sim.jit import kernel
from sim.rotations import quat_mul_t

_H = 1.0 / math.sqrt(2.0)


@kernel
def shadow(s1: float, s2: float, s3: float):
    """Shadow MRP set (2.73): -sigma / |sigma|^2."""
    n2 = s1 * s1 + s2 * s2 + s3 * s3
    return -s1 / n2, -s2 / n2, -s3 / n2


@kernel
def switch_if_needed(x) -> bool:
    """Replace x[6:9] by its shadow set when |sigma| > 1 (in place). True if switched."""
    n2 = x[6] * x[6] + x[7] * x[7] + x[8] * x[8]
    if n2 > 1.0:
        a, b, c = shadow(x[6], x[7], x[8])
        x[6], x[7], x[8] = a, b, c
        return True
    return False


@kernel
def quat_from_mrp(s1: float, s2: float, s3: float):
    """Euler parameters (2.74) of an MRP set (scalar first)."""
    n2 = s1 * s1 + s2 * s2 + s3 * s3
    d = 1.0 + n2
    return ((1.0 - n2) / d, 2.0 * s1 / d, 2.0 * s2 / d, 2.0 * s3 / d)


@kernel
def mrp_from_quat(b0: float, b1: float, b2: float, b3: float):
    """MRP (2.72) of the shortest rotation (beta_0 >= 0 chosen, so |sigma| <= 1)."""
    if b0 < 0.0:
        b0, b1, b2, b3 = -b0, -b1, -b2, -b3
    d = 1.0 + b0
    return b1 / d, b2 / d, b3 / d


@kernel
def q_WB_from_mrp(s1: float, s2: float, s3: float):
    """Recorded attitude q_WB' (ENU world, FLU body) of the thesis MRP sigma."""
    b = quat_from_mrp(s1, s2, s3)
    q = quat_mul_t((0.0, _H, _H, 0.0), b)
    q = quat_mul_t(q, (0.0, 1.0, 0.0, 0.0))
    if q[0] < 0.0:
        q = (-q[0], -q[1], -q[2], -q[3])
    return q


@kernel
def mrp_from_q_WB(w: float, x: float, y: float, z: float):
    """Inverse of :func:`q_WB_from_mrp`."""
    q = quat_mul_t((0.0, -_H, -_H, 0.0), (w, x, y, z))
    q = quat_mul_t(q, (0.0, -1.0, 0.0, 0.0))
    return mrp_from_quat(q[0], q[1], q[2], q[3])


def dcm(sigma: np.ndarray) -> np.ndarray:
    """R_o^b (2.76) as a 3x3 array."""
    from sim.delta.model import mrp_dcm

    return np.array(mrp_dcm(float(sigma[0]), float(sigma[1]), float(sigma[2]))).reshape(3, 3)


def mrp_from_dcm(R_ob: np.ndarray) -> np.ndarray:
    """MRP (|sigma| <= 1) of a direction cosine matrix R_o^b."""
    from scipy.spatial.transform import Rotation

    # scipy's as_quat of R gives the active rotation; R_o^b = R(beta)^T
    xyzw = Rotation.from_matrix(np.asarray(R_ob).T).as_quat()
    return np.array(mrp_from_quat(xyzw[3], xyzw[0], xyzw[1], xyzw[2]))


def ned_to_enu(v: np.ndarray) -> np.ndarray:
    """(x, y, z)_ENU of NED vectors, shape (..., 3)."""
    v = np.asarray(v)
    return np.stack([v[..., 1], v[..., 0], -v[..., 2]], axis=-1)


def frd_to_flu(v: np.ndarray) -> np.ndarray:
    """(x, y, z)_FLU of FRD body vectors, shape (..., 3)."""
    v = np.asarray(v)
    return np.stack([v[..., 0], -v[..., 1], -v[..., 2]], axis=-1)
