"""Differential-flatness feedforward of the delta wing (seed 001 Ch. 3).

Two flat maps, both in the thesis frames (I = NED, B = FRD):

**Hover / vertical flight** (Sec. 3.4, flat outputs x, y, z, phi in vertical Euler angles).
Model (3.47)-(3.51): ``m xi'' = R_b^o (F, 0, 0) + m g e_3`` with R_b^o = R_y(pi/2) R_z(psi)
R_y(theta) R_x(phi) (3.52). Then ``F = m |xi'' - g e_3|`` (3.60), ``psi = atan2(y'', g - z'')``
(3.61), ``theta = -asin(m x'' / F)`` (3.62).

**Forward flight** (Sec. 3.3, flat outputs x, y, z, alpha; beta = 0, Y^a = 0).
``v_a = |xi'|`` (3.26), ``gamma = asin(-z' / v_a)`` (3.27), ``chi = atan2(y', x')`` (3.28), and
the bank ``mu`` from Y^a = 0: with ``a_K = R_y(gamma)^T R_z(chi)^T (xi'' - g e_3)`` the
kinematic-frame specific force, ``mu = atan2(a_K,y, -a_K,z)``, which is (3.34) written
without the division (``a_K = (v_a' + g s_gamma, v_a c_gamma chi', -v_a gamma' - g c_gamma)``).
Attitude ``R_b^o = R_z(chi) R_y(gamma) R_x(mu) R_y(alpha)`` ((2.10), (2.12) with beta = 0).

In both modes the body rates and their derivatives follow from the attitude jet,
``[w]x = (R_b^o)^T R_b^o'`` ((3.39)-(3.42), (3.64)-(3.69)), the torque from Euler's equation
(3.43)-(3.45) / (3.70)-(3.72), the force from Newton's. The input map is algebraic (the
thesis solves it with Maple, (3.46), (3.73)-(3.76)); we solve it with Newton on the full
listing-A.2 loads at the flat state, matching (hover) ``[F_x^B, L, M, N]`` or (forward)
``[X^a, L, M, N]``. The components the flat model does not impose (hover: the wing's
lift and side force; forward: Z^a beyond the alpha it is given, Y^a) are the model
simplifications; they show as the open-loop error (tested and reported).
At a trim point the flatness inputs equal the trim inputs (tested).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from sim.delta import jet as jt
from sim.delta.model import Model, loads, mrp_dcm
from sim.jit import kernel

A = NDArray[np.float64]

MODE_HOVER = 0
MODE_FORWARD = 1


@dataclass(frozen=True)
class FlatSample:
    """Flatness output over n samples (thesis frames)."""

    x: A  # (n, 12) state
    u: A  # (n, 4) inputs
    R_bo: A  # (n, 3, 3)
    force_B: A  # (n, 3) non-gravitational force required, N
    torque_B: A  # (n, 3) torque required, N m
    angles: A  # (n, 3) hover: (phi, theta, psi) vertical Euler; forward: (mu, gamma, chi)
    residual: A  # (n,) norm of the input-solve residual


def _jets(d: A, k0: int) -> list[jt.Jet]:
    """Per-axis jets (value, d/dt, d2/dt2) of derivative order k0 of d (order+1, n, 3)."""
    return [jt.Jet(d[k0, :, i], d[k0 + 1, :, i], d[k0 + 2, :, i]) for i in range(3)]


def hover_attitude(M: Model, d: A, phi: jt.Jet) -> tuple[jt.MatJet, A, A]:
    """R_b^o jet, required non-gravity body force F_x (n,) and angles (n, 3); d = position
    derivatives (>= 5, n, 3) in NED."""
    ax, ay, az = _jets(d, 2)
    gz = az - M.g
    F = M.m * jt.sqrt(ax * ax + ay * ay + gz * gz)  # (3.60)
    psi = jt.atan2(ay, M.g - az)  # (3.61)
    theta = jt.asin(-(M.m * ax) / F)  # (3.62)
    n = phi.v.shape[0]
    Ry90 = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])
    R = jt.constant_rot(Ry90, n) @ jt.rot(2, psi) @ jt.rot(1, theta) @ jt.rot(0, phi)
    return R, F.v, np.stack([phi.v, theta.v, psi.v], 1)


def forward_attitude(M: Model, d: A, alpha: jt.Jet) -> tuple[jt.MatJet, A]:
    """R_b^o jet and (mu, gamma, chi) of the forward-flight flat map."""
    vx, vy, vz = _jets(d, 1)
    ax, ay, az = _jets(d, 2)
    va = jt.sqrt(vx * vx + vy * vy + vz * vz)  # (3.26)
    gamma = jt.asin(-vz / va)  # (3.27)
    chi = jt.atan2(vy, vx)  # (3.28)
    cg, sg, cc, sc = jt.cos(gamma), jt.sin(gamma), jt.cos(chi), jt.sin(chi)
    gz = az - M.g
    # a_K = R_y(gamma)^T R_z(chi)^T (a - g e3)
    h1 = cc * ax + sc * ay
    ky = -sc * ax + cc * ay
    kz = sg * h1 + cg * gz
    mu = jt.atan2(ky, -kz)
    R = jt.rot(2, chi) @ jt.rot(1, gamma) @ jt.rot(0, mu) @ jt.rot(1, alpha)
    return R, np.stack([mu.v, gamma.v, chi.v], 1)


@kernel
def _residual(M: Model, x, u, tgt, mode: int, out) -> None:
    R = mrp_dcm(x[6], x[7], x[8])
    F, tau, aux = loads(M, R, (x[3], x[4], x[5]), (x[9], x[10], x[11]),
                        (u[0], u[1], u[2], u[3]))  # fmt: skip
    mg = M.m * M.g
    fx = F[0] - R[2] * mg
    fz = F[2] - R[8] * mg
    if mode == 0:
        out[0] = fx - tgt[0]
    else:
        al, be = aux[1], aux[2]
        out[0] = (
            math.cos(al) * math.cos(be) * fx
            + math.sin(be) * (F[1] - R[5] * mg)
            + (math.sin(al) * math.cos(be) * fz)
            - tgt[0]
        )
    out[1] = tau[0] - tgt[1]
    out[2] = tau[1] - tgt[2]
    out[3] = tau[2] - tgt[3]


@kernel
def solve_inputs(M: Model, X, T, mode: int, u0, U, res) -> None:
    """Newton solve of the input map per sample (warm-started from the previous one).

    X (n, 12) states, T (n, 4) targets ``[F_x or X^a, L, M, N]``, u0 (4,) first guess;
    writes U (n, 4) and the residual norms res (n,).
    """
    n = X.shape[0]
    u = u0.copy()
    r = np.empty(4)
    for k in range(n):
        _newton(M, X[k], T[k], mode, u, r)
        if not _in_range(M, u):
            # a far root (the elevon terms are even in the deflection): restart from u0
            u_far = u.copy()
            for j in range(4):
                u[j] = u0[j]
            _newton(M, X[k], T[k], mode, u, r)
            if not _in_range(M, u):
                for j in range(4):
                    u[j] = u_far[j]
        _residual(M, X[k], u, T[k], mode, r)
        res[k] = math.sqrt(r[0] ** 2 + r[1] ** 2 + r[2] ** 2 + r[3] ** 2)
        for j in range(4):
            U[k, j] = u[j]


@kernel
def _in_range(M: Model, u) -> bool:
    """Inputs within the actuator ranges (the feedforward must leave the feedback room)."""
    return (abs(u[0]) <= M.de_max and abs(u[1]) <= M.de_max and M.w_min <= u[2] <= M.w_max
            and M.w_min <= u[3] <= M.w_max)  # fmt: skip


@kernel
def _newton(M: Model, x, t, mode: int, u, r) -> None:
    """Newton iterations on the input map of one sample, from (and into) ``u``."""
    r2 = np.empty(4)
    Jm = np.empty((4, 4))
    for _it in range(30):
        _residual(M, x, u, t, mode, r)
        nr = math.sqrt(r[0] ** 2 + r[1] ** 2 + r[2] ** 2 + r[3] ** 2)
        if nr < 1e-12:
            break
        for j in range(4):
            h = 1e-7
            up = u.copy()
            up[j] += h
            _residual(M, x, up, t, mode, r2)
            um = u.copy()
            um[j] -= h
            _residual(M, x, um, t, mode, Jm[:, j])
            for i in range(4):
                Jm[i, j] = (r2[i] - Jm[i, j]) / (2.0 * h)
        du = np.linalg.solve(Jm, r)
        for j in range(4):
            u[j] -= du[j]


def mrp_batch(R_bo: A) -> A:
    """MRPs (n, 3) of the attitudes ``R_bo`` (n, 3, 3), the shortest of the two (beta_0 >= 0)."""
    from scipy.spatial.transform import Rotation

    # beta (scalar-first Hamilton quaternion of R_b^o, active B -> I), shortest (beta_0 >= 0)
    xyzw = Rotation.from_matrix(R_bo).as_quat()
    w = xyzw[:, 3:4]
    sgn = np.where(w < 0.0, -1.0, 1.0)
    xyzw = xyzw * sgn
    return np.asarray(xyzw[:, :3] / (1.0 + xyzw[:, 3:4]))


def flat_state_and_inputs(
    M: Model,
    d: A,
    R: jt.MatJet,
    mode: int,
    u0: A,
    Fx: A | None = None,
    v_air: A | None = None,
) -> FlatSample:
    """State, required loads and inputs from position derivatives d and attitude jet R.

    ``v_air`` (n, 3, NED): the air-relative velocity the loads of the input solve see
    (default ``d[1]``, still air); the returned state keeps the inertial velocity."""
    n = d.shape[1]
    R_bo = R.R
    w, wd = R.body_rates()
    J_B = np.array([[M.Ixx, 0.0, -M.Ixz], [0.0, M.Iyy, 0.0], [-M.Ixz, 0.0, M.Izz]])
    Iw = w @ J_B.T
    tau = wd @ J_B.T + np.cross(w, Iw)  # (3.43)-(3.45), (3.70)-(3.72)
    a_minus_g = d[2].copy()
    a_minus_g[:, 2] -= M.g
    F_B = M.m * np.einsum("nji,nj->ni", R_bo, a_minus_g)  # (R_b^o)^T m (a - g e3)
    v_B = np.einsum("nji,nj->ni", R_bo, d[1])
    X = np.zeros((n, 12))
    X[:, 0:3] = d[0]
    X[:, 3:6] = v_B
    X[:, 6:9] = mrp_batch(R_bo)
    X[:, 9:12] = w
    T = np.zeros((n, 4))
    if mode == MODE_HOVER:
        T[:, 0] = F_B[:, 0] if Fx is None else Fx
    else:
        va = np.linalg.norm(v_B, axis=1)
        al = np.arctan2(v_B[:, 2], v_B[:, 0])
        be = np.arctan2(v_B[:, 1], va)
        T[:, 0] = (
            np.cos(al) * np.cos(be) * F_B[:, 0] + np.sin(be) * F_B[:, 1]
            + np.sin(al) * np.cos(be) * F_B[:, 2]
        )  # fmt: skip
    T[:, 1:4] = tau
    U = np.zeros((n, 4))
    res = np.zeros(n)
    Xs = X
    if v_air is not None:
        Xs = X.copy()
        Xs[:, 3:6] = np.einsum("nji,nj->ni", R_bo, v_air)
    solve_inputs(M, Xs, T, mode, np.asarray(u0, dtype=np.float64), U, res)
    return FlatSample(X, U, R_bo, F_B, tau, np.zeros((n, 3)), res)


def hover_feedforward(M: Model, d: A, phi: A, u0: A, v_air: A | None = None) -> FlatSample:
    """Hover/vertical flatness feedforward (Sec. 3.4).

    Parameters
    ----------
    d : (>= 5, n, 3)
        Position and its derivatives up to snap, NED, SI.
    phi : (3, n)
        Roll (vertical Euler) angle and its first two derivatives, rad, rad/s, rad/s^2.
    u0 : (4,)
        First guess of the inputs (e.g. the hover trim).
    v_air : (n, 3), optional
        Air-relative velocity (NED, m/s): the reference velocity minus the forecast mean
        wind. The inputs are solved for it and the thrust axis is tilted against the wing's
        normal and side force (fixed point below, :data:`HOVER_WIND_PASSES` passes; a pass
        whose solve leaves the actuator ranges is not kept).
    """
    jphi = jt.Jet(phi[0], phi[1], phi[2])
    R, _F, ang = hover_attitude(M, d, jphi)
    s = flat_state_and_inputs(M, d, R, MODE_HOVER, u0, v_air=v_air)
    if v_air is None or s.residual.max() > WIND_SOLVE_TOL:
        return FlatSample(s.x, s.u, s.R_bo, s.force_B, s.torque_B, ang, s.residual)
    # In wind the wing's force normal to the thrust axis, (0, F_y, F_z) in B, is not small:
    # tilt the thrust axis so that R (F_x, F_y, F_z) = m (a - g e3), i.e. the flat map
    # (3.60)-(3.62) on a_eff = a - R (0, F_y, F_z) / m (fixed point). The tilt's own rate is
    # left out of the attitude jet (its derivatives would feed the elevon forces back into
    # the torque targets and amplify the differencing noise); the feedback takes up the
    # rate at which the tilt changes as the air the wing meets changes.
    d_eff = d.copy()
    for _ in range(HOVER_WIND_PASSES):
        Xs = s.x.copy()
        Xs[:, 3:6] = np.einsum("nji,nj->ni", s.R_bo, v_air)
        F_B = np.zeros((Xs.shape[0], 3))
        _body_forces(M, Xs, s.u, F_B)
        F_B[:, 0] = 0.0
        c = np.einsum("nij,nj->ni", s.R_bo, F_B) / M.m
        d_eff[2] = d[2] - c
        R, _F, ang_new = hover_attitude(M, d_eff, jphi)
        try:
            s_new = flat_state_and_inputs(M, d, R, MODE_HOVER, s.u[0], v_air=v_air)
        except np.linalg.LinAlgError:
            break
        if (
            not np.all(np.isfinite(s_new.residual))
            or s_new.residual.max() > WIND_SOLVE_TOL
            or np.abs(s_new.u[:, 0:2]).max() > M.de_max
            or s_new.u[:, 2:4].min() < M.w_min
            or s_new.u[:, 2:4].max() > M.w_max
        ):
            break  # keep the last pass that solved within the actuator ranges
        s, ang = s_new, ang_new
    return FlatSample(s.x, s.u, s.R_bo, s.force_B, s.torque_B, ang, s.residual)


WIND_SOLVE_TOL = 1e-6
"""Largest input-solve residual a wind pass may leave (N, N m) to be kept."""
HOVER_WIND_PASSES = 3

"""Fixed-point passes of the wind-force tilt in :func:`hover_feedforward`."""


@kernel
def _body_forces(M: Model, X, U, out) -> None:
    """Non-gravity force in B (thrust + aerodynamics, listing A.2) per sample."""
    mg = M.m * M.g
    for k in range(X.shape[0]):
        x = X[k]
        R = mrp_dcm(x[6], x[7], x[8])
        F, _tau, _aux = loads(M, R, (x[3], x[4], x[5]), (x[9], x[10], x[11]),
                              (U[k, 0], U[k, 1], U[k, 2], U[k, 3]))  # fmt: skip
        # loads() includes the weight R_o^b (0, 0, m g)
        out[k, 0] = F[0] - R[2] * mg
        out[k, 1] = F[1] - R[5] * mg
        out[k, 2] = F[2] - R[8] * mg


def forward_feedforward(M: Model, d: A, alpha: A, u0: A) -> FlatSample:
    """Forward-flight flatness feedforward (Sec. 3.3); ``alpha`` (3, n) as ``phi`` above."""
    R, ang = forward_attitude(M, d, jt.Jet(alpha[0], alpha[1], alpha[2]))
    s = flat_state_and_inputs(M, d, R, MODE_FORWARD, u0)
    return FlatSample(s.x, s.u, s.R_bo, s.force_B, s.torque_B, ang, s.residual)
