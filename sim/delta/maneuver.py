"""Wing-borne transition manoeuvres of the delta wing: hover -> cruise and cruise -> hover
(beyond the thesis, which leaves the switch as future work, Ch. 6).

Why a different parametrisation. Along a *given* path the unified longitudinal map of
:mod:`sim.delta.transition` solves (theta, delta, w); its level-flight solutions form an
S-curve in (V, theta): a thrust-supported post-stall branch up to ~14.8 m/s, the cruise
branch from the stall fold at 9.35 m/s, joined through the negative-lift-slope part of
the sigmoid (2.28). Going from one branch to the other with the path fixed needs the
path to turn exactly at the folds (a singular Jacobian there), and braking on the
post-stall branch needs more elevon than +-30 deg (the linear C_m_alpha at high alpha).

Here the flat outputs of the manoeuvre are the **pitch attitude theta(t) and the
propeller command w(t)** (symmetric inputs, wings level, heading chi fixed), each a
minimum-snap polynomial (Sec. 4.2, :func:`sim.delta.minsnap.min_snap`) from one trim
point to the other (rest-to-rest in every derivative, so the joins with hover and
cruise are smooth). With theta, q = theta', q' = theta'' and w given, the moment
equation M^B (2.61) is linear in the symmetric elevon delta and fixes it; the two
longitudinal forces (2.58) then give the acceleration in the vertical plane, which is
integrated (Heun, 500 Hz) into the reference path: the path is *dynamically exact* for
the full listing-A.2 model, it is simply not prescribed. The mid-waypoint values
(theta and w at T/2) are solved by shooting (Newton) so that the manoeuvre ends exactly
at the target trim: forward, hover -> level trim at V (v_x(T) = V, v_z(T) = 0); back,
level trim at V -> hover at rest (v_x(T) = v_z(T) = 0). The altitude is free: the
forward transition climbs a few metres, the back transition is a climbing flare
(kinetic energy into height, the classic tail-sitter back transition). A candidate is
accepted only if its feedforward keeps the elevon and propeller commands inside their
limits with a margin left for feedback (:data:`ELEVON_MARGIN_RAD`, :data:`PROP_MARGIN`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Final

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import fsolve, minimize

from sim.delta.minsnap import min_snap
from sim.delta.model import Model, loads
from sim.delta.transition import R_ob_course_pitch
from sim.jit import kernel

A = NDArray[np.float64]

ELEVON_MARGIN_RAD: Final = math.radians(6.0)
"""Elevon authority left to the feedback at the feedforward's worst sample, rad."""
PROP_MARGIN: Final = 0.08
"""Propeller-command margin to both ends of the range kept for the feedback."""
SHOOT_TOL: Final = 1e-8
"""Accepted end-condition residual of the shooting solve (m/s)."""


@kernel
def _accel(M: Model, th: float, q: float, qd: float, w: float, vx: float, vz: float):
    """(a_N, a_D, delta): symmetric elevon from M^B = I_yy q' (linear in delta), then the
    acceleration in I (heading north) from the total force (2.58) incl. gravity."""
    R = R_ob_course_pitch(0.0, th)
    vb0 = R[0] * vx + R[2] * vz
    vb2 = R[6] * vx + R[8] * vz
    _F0, t0, _a0 = loads(M, R, (vb0, 0.0, vb2), (0.0, q, 0.0), (0.0, 0.0, w, w))
    _F1, t1, _a1 = loads(M, R, (vb0, 0.0, vb2), (0.0, q, 0.0), (0.1, 0.1, w, w))
    de = 0.1 * (M.Iyy * qd - t0[1]) / (t1[1] - t0[1])
    F, _t, _a = loads(M, R, (vb0, 0.0, vb2), (0.0, q, 0.0), (de, de, w, w))
    ax = (R[0] * F[0] + R[6] * F[2]) / M.m
    az = (R[2] * F[0] + R[8] * F[2]) / M.m
    return ax, az, de


@kernel
def integrate(M: Model, dt: float, th, q, qd, w, s0, X, Acc, DE) -> None:
    """Heun integration of the vertical-plane point (x_N, x_D, v_N, v_D) under the given
    attitude and propeller profiles; writes states X (n, 4), accelerations Acc (n, 2) and
    elevon DE (n,)."""
    n = th.shape[0]
    s = s0.copy()
    for k in range(n):
        for i in range(4):
            X[k, i] = s[i]
        ax, az, de = _accel(M, th[k], q[k], qd[k], w[k], s[2], s[3])
        Acc[k, 0] = ax
        Acc[k, 1] = az
        DE[k] = de
        if k == n - 1:
            break
        p2, p3 = s[2] + dt * ax, s[3] + dt * az
        bx, bz, _d = _accel(M, th[k + 1], q[k + 1], qd[k + 1], w[k + 1], p2, p3)
        s[0] += 0.5 * dt * (s[2] + p2)
        s[1] += 0.5 * dt * (s[3] + p3)
        s[2] += 0.5 * dt * (ax + bx)
        s[3] += 0.5 * dt * (az + bz)


@dataclass(frozen=True)
class Maneuver:
    """A sampled transition in the vertical plane of its heading (north here; thesis NED).

    ``p_m``, ``v_mps``, ``a_mps2`` are (n, 2): (along-track, down) relative to the start.
    """

    t_s: A
    theta_rad: A
    q_radps: A
    w: A
    delta_rad: A
    p_m: A
    v_mps: A
    a_mps2: A
    duration_s: float
    mid: A  # solved (theta, w) at T/2

    @property
    def distance_m(self) -> float:
        return float(self.p_m[-1, 0])

    @property
    def climb_m(self) -> float:
        """Altitude gained at the end, m."""
        return float(-self.p_m[-1, 1])

    @property
    def max_climb_m(self) -> float:
        return float(-self.p_m[:, 1].min())


def _profiles(th0: float, th1: float, w0: float, w1: float, T: float, mid: A, dt: float):
    n = round(T / dt) + 1
    t = np.arange(n, dtype=np.float64) * dt
    wp = np.array([[th0, w0], [mid[0], mid[1]], [th1, w1]])
    d = min_snap(wp, np.array([0.0, 0.5 * T, T])).derivatives(t, 2)
    return t, d[0, :, 0], d[1, :, 0], d[2, :, 0], d[0, :, 1]


def fly_profiles(
    M: Model, th0: float, th1: float, w0: float, w1: float, T: float, mid: A, v0: float,
    dt: float,
) -> Maneuver:  # fmt: skip
    """Integrate the manoeuvre for given end values and mid waypoint (no solve)."""
    t, th, q, qd, w = _profiles(th0, th1, w0, w1, T, mid, dt)
    X = np.zeros((t.size, 4))
    Acc = np.zeros((t.size, 2))
    DE = np.zeros(t.size)
    integrate(M, dt, th, q, qd, w, np.array([0.0, 0.0, v0, 0.0]), X, Acc, DE)
    return Maneuver(t, th, q, w, DE, X[:, 0:2], X[:, 2:4], Acc, T, np.asarray(mid, float))


def solve_maneuver(
    M: Model, th0: float, th1: float, w0: float, w1: float, v0: float, v1: float,
    T: float, dt: float, guesses: tuple[tuple[float, float], ...],
) -> Maneuver | None:  # fmt: skip
    """Shooting: the mid waypoint (theta, w) at T/2 that ends at v = (v1, 0) exactly.

    Returns None if no guess converges to an end residual below :data:`SHOOT_TOL`.
    """
    for g in guesses:

        def F(m: A) -> A:
            r = fly_profiles(M, th0, th1, w0, w1, T, m, v0, dt)
            return np.array([r.v_mps[-1, 0] - v1, r.v_mps[-1, 1]])

        sol, _info, ier, _msg = fsolve(F, np.array(g, dtype=float), full_output=True)
        if ier != 1:
            continue
        man = fly_profiles(M, th0, th1, w0, w1, T, sol, v0, dt)
        if float(np.abs(F(sol)).max()) < SHOOT_TOL:
            return man
    return None


def within_limits(M: Model, man: Maneuver, elevon_margin_rad: float = ELEVON_MARGIN_RAD) -> bool:
    """Feedforward inside the actuator limits with the feedback margins."""
    de_ok = float(np.abs(man.delta_rad).max()) <= M.de_max - elevon_margin_rad
    w_ok = float(man.w.min()) >= M.w_min + PROP_MARGIN
    w_ok = w_ok and float(man.w.max()) <= M.w_max - PROP_MARGIN
    return bool(de_ok and w_ok)


# --------------------------------------------------------------------------------------
# Optimised back transition (low-speed flare): more waypoints, elevon peak minimised
# --------------------------------------------------------------------------------------

FLARE_THETA_MAX_RAD: Final = math.radians(150.0)
"""Largest pitch the optimised flare may use (60 deg past vertical: nose tipped back to
point the thrust against the motion), rad."""
FLARE_SINK_MAX_M: Final = 0.3
"""Height the optimised flare may lose below its entry altitude, m."""
OPT_SAMPLE_EVERY: Final = 25
"""The inequality constraints of the optimised flare are imposed every this many samples."""
OPT_PROP_TIGHTEN: Final = 0.005
"""Extra propeller-command margin inside the optimiser, so that the spline between the
constrained samples stays inside :data:`PROP_MARGIN`."""


def knot_basis(K: int, T: float, dt: float) -> A:
    """Minimum-snap basis for K interior waypoints at equal spacing on [0, T].

    The rest-to-rest degree-7 minimum-snap spline (Sec. 4.2) with fixed knot times is linear
    in its waypoint values: ``B[j, k, :]`` is the k-th derivative (k = 0, 1, 2) of the spline
    through the unit waypoint vector e_j (j = 0 .. K+1), sampled at ``dt``. Returns (K+2, 3, n).
    """
    n = round(T / dt) + 1
    t = np.arange(n, dtype=np.float64) * dt
    d = min_snap(np.eye(K + 2), np.linspace(0.0, T, K + 2)).derivatives(t, 2)  # (3, n, K+2)
    return np.ascontiguousarray(np.transpose(d, (2, 0, 1)))


def fly_knots(
    M: Model, B: A, th_wp: A, w_wp: A, v0: float, dt: float
) -> Maneuver:  # fmt: skip
    """Integrate the manoeuvre whose theta and w pass through the waypoints (K+2,) each
    (first and last are the end trims) with the basis ``B`` of :func:`knot_basis`."""
    th = np.tensordot(th_wp, B, axes=(0, 0))  # (3, n)
    w = np.tensordot(w_wp, B[:, 0, :], axes=(0, 0))
    n = th.shape[1]
    X = np.zeros((n, 4))
    Acc = np.zeros((n, 2))
    DE = np.zeros(n)
    integrate(M, dt, np.ascontiguousarray(th[0]), np.ascontiguousarray(th[1]),
              np.ascontiguousarray(th[2]), np.ascontiguousarray(w),
              np.array([0.0, 0.0, v0, 0.0]), X, Acc, DE)  # fmt: skip
    t = np.arange(n, dtype=np.float64) * dt
    mid = np.column_stack([th_wp[1:-1], w_wp[1:-1]])
    return Maneuver(t, th[0].copy(), th[1].copy(), w, DE, X[:, 0:2], X[:, 2:4], Acc,
                    float(t[-1]), mid)  # fmt: skip


def optimise_flare(
    M: Model, th0: float, w0: float, w1: float, v0: float, T: float, K: int,
    climb_max_m: float, dt: float, guesses: tuple[tuple[tuple[float, float], ...], ...],
    speed_max_mps: float | None = None,
) -> Maneuver | None:  # fmt: skip
    """Back transition level trim (th0, w0) at v0 -> hover (pi/2, w1) at rest in time T,
    through K interior (theta, w) waypoints chosen to **minimise the peak elevon**.

    Needed below ~14 m/s, where the 3-waypoint shooting flare of :func:`solve_maneuver`
    leaves the elevon limit: at 10 m/s the wing's nose-down moment C_m_alpha alpha at high
    alpha exceeds what the elevon gives in the free stream, so the manoeuvre must raise the
    thrust first (slipstream on the elevons, (2.56)) and tip the nose past vertical to brake
    on the thrust. SLSQP on (theta_1..K, w_1..K, s): minimise s subject to the end state at
    rest (v_x(T) = v_z(T) = 0), |delta| <= s, the propeller range with :data:`PROP_MARGIN`,
    the height inside [-:data:`FLARE_SINK_MAX_M`, ``climb_max_m``] and theta <=
    :data:`FLARE_THETA_MAX_RAD` and the speed at most ``speed_max_mps`` (default the entry
    speed ``v0``; every :data:`OPT_SAMPLE_EVERY` samples). ``guesses``:
    interior waypoints to start from; returns the best converged manoeuvre, or None.
    """
    B = knot_basis(K, T, dt)
    sub = slice(0, None, OPT_SAMPLE_EVERY)
    vmax = v0 if speed_max_mps is None else speed_max_mps
    cache: dict[bytes, Maneuver] = {}

    def run(x: A) -> Maneuver:
        key = x[: 2 * K].tobytes()
        if key not in cache:
            if len(cache) > 64:
                cache.clear()
            th_wp = np.concatenate([[th0], x[0:K], [math.pi / 2]])
            w_wp = np.concatenate([[w0], x[K : 2 * K], [w1]])
            cache[key] = fly_knots(M, B, th_wp, w_wp, v0, dt)
        return cache[key]

    def eq(x: A) -> A:
        return run(x).v_mps[-1]

    def ineq(x: A) -> A:
        m = run(x)
        de, w, h, th = m.delta_rad[sub], m.w[sub], -m.p_m[sub, 1], m.theta_rad[sub]
        return np.concatenate([
            x[-1] - de, x[-1] + de, w - (M.w_min + PROP_MARGIN + OPT_PROP_TIGHTEN),
            (M.w_max - PROP_MARGIN - OPT_PROP_TIGHTEN) - w,
            h + FLARE_SINK_MAX_M, climb_max_m - h, FLARE_THETA_MAX_RAD - th,
            vmax * vmax - (m.v_mps[sub, 0] ** 2 + m.v_mps[sub, 1] ** 2),
        ])  # fmt: skip

    best: Maneuver | None = None
    for g in guesses:
        gg = np.asarray(g, dtype=np.float64)
        x0 = np.concatenate([gg[:, 0], gg[:, 1], [M.de_max]])
        r = minimize(lambda x: x[-1], x0, method="SLSQP",
                     constraints=[{"type": "eq", "fun": eq}, {"type": "ineq", "fun": ineq}],
                     options={"maxiter": 300, "ftol": 1e-10})  # fmt: skip
        m = run(r.x)
        if float(np.abs(m.v_mps[-1]).max()) > 1e3 * SHOOT_TOL or float(ineq(r.x).min()) < -1e-6:
            continue
        if best is None or np.abs(m.delta_rad).max() < np.abs(best.delta_rad).max():
            best = m
    return best
