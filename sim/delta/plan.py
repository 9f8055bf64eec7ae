"""Flight plans of the delta wing: reference rows for the compiled loop (thesis frames).

A :class:`DeltaPlan` is what :mod:`sim.delta.closed_loop` flies: one row per 500 Hz control
step (layout ``R_*`` of :mod:`sim.delta.closed_loop`): reference position/velocity (NED),
reference attitude R_b^o and rates, feedforward inputs, airspeed, and the scheduled
feedback (SVD decoupler + PID gains, outer-loop gains). Builders:

- :func:`hover_plan`: Sec. 3.4 flatness (x, y, z, phi) with min-snap (Sec. 4.2.2) and the
  hover design of Sec. 5.1.2 (Chapter 5 climb 4 -> 8 m and roll to pi/4 over [10, 40] s);
- :func:`level_plan`: Sec. 3.3 flatness (x, y, z, alpha), min-snap on (v_a, alpha) between
  two trims (Sec. 4.2.1, listing A.3 l.100: tPts = [10, 50]) and the design of Sec. 5.1.1;
- :func:`mission_plan` (in :mod:`sim.delta.mission`): the unified transition map;
- :func:`wingborne_plan` (in :mod:`sim.delta.mission`): wing-borne lines with the
  manoeuvres of :mod:`sim.delta.maneuver`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from sim.delta import closed_loop as cl
from sim.delta.design import Design, design
from sim.delta.flatness import FlatSample, forward_feedforward, hover_feedforward
from sim.delta.minsnap import min_snap
from sim.delta.model import pack
from sim.delta.params import DeltaParams
from sim.delta.transition import normal_sensitivity_R
from sim.delta.trim import solve_hover, solve_level

A = NDArray[np.float64]

CONTROL_RATE_HZ = 500.0


@dataclass
class DeltaPlan:
    """Everything a delta flight needs besides the physics parameters."""

    t_s: A  # (n,) control-step times
    ref: A  # (n, N_REF)
    x0: A  # (12,) initial state
    a_ref_I: A  # (n, 3) reference acceleration, NED
    phase: NDArray[np.int64]
    kind: str
    targets: dict[str, A] = field(default_factory=dict)  # scenario outputs (e.g. z_ref)
    info: dict[str, object] = field(default_factory=dict)


def fill_design(ref: A, d: Design, rows: slice | NDArray[np.bool_] | None = None) -> None:
    """Write one design's gains into reference rows."""
    rr = slice(None) if rows is None else rows
    ref[rr, cl.R_KRAW : cl.R_KRAW + 16] = d.K_raw.ravel()
    ref[rr, cl.R_KP : cl.R_KP + 4] = d.kp
    ref[rr, cl.R_KI : cl.R_KI + 4] = d.ki
    ref[rr, cl.R_KD : cl.R_KD + 4] = d.kd
    ref[rr, cl.R_TL] = d.T_L


def base_rows(x: A, u: A, v_I: A, R_bo: A, feedback: bool) -> A:
    n = x.shape[0]
    ref = np.zeros((n, cl.N_REF))
    ref[:, cl.R_P : cl.R_P + 3] = x[:, 0:3]
    ref[:, cl.R_V : cl.R_V + 3] = v_I
    ref[:, cl.R_RBO : cl.R_RBO + 9] = R_bo.reshape(n, 9)
    ref[:, cl.R_W : cl.R_W + 3] = x[:, 9:12]
    ref[:, cl.R_UFF : cl.R_UFF + 4] = u
    ref[:, cl.R_VA] = np.linalg.norm(v_I, axis=1)
    ref[:, cl.R_FB] = 1.0 if feedback else 0.0
    return ref


def hover_plan(
    p: DeltaParams,
    waypoints_NEDphi: A,
    times_s: A,
    duration_s: float,
    feedback: bool = True,
    kind: str = "hover",
    pitch_crossover_scale: float = 1.0,
    wind_mean: A | None = None,
) -> DeltaPlan:
    """Hover/vertical scenario: min-snap through (N, E, D, phi) waypoints at ``times_s``.

    ``pitch_crossover_scale`` and ``wind_mean`` (the forecast mean wind, layout ``MEAN_*`` of
    :mod:`sim.wind.kernel`) go to :func:`hover_rows` (defaults: the thesis's plan)."""
    n = round(duration_s * CONTROL_RATE_HZ) + 1
    t = np.arange(n) / CONTROL_RATE_HZ
    pp = min_snap(np.asarray(waypoints_NEDphi, dtype=float), np.asarray(times_s, dtype=float))
    d = pp.derivatives(t, 4)  # (5, n, 4)
    wind = None
    if wind_mean is not None:
        from sim.delta.turbine import wind_NED

        wind = wind_NED(wind_mean, d[0, :, 0:3])
    ref, ff = hover_rows(p, d[:, :, 0:3], d[0:3, :, 3], feedback, wind, pitch_crossover_scale)
    return DeltaPlan(
        t, ref, ff.x[0].copy(), d[2, :, 0:3].copy(), np.full(n, 2, dtype=np.int64), kind,
        targets={"altitude_ref_m": -d[0, :, 2], "roll_ref_rad": ff.angles[:, 0]},
        info={"flat_input_residual_max": float(ff.residual.max())},
    )  # fmt: skip


def hover_rows(
    p: DeltaParams,
    d: A,
    phi: A,
    feedback: bool = True,
    wind_NED: A | None = None,
    pitch_crossover_scale: float = 1.0,
) -> tuple[A, FlatSample]:
    """Reference rows of the hover flatness (Sec. 3.4, flat outputs x, y, z, phi) with the
    hover design of Sec. 5.1.2 and the missions' outer position loop.

    ``d``: (5, n, 3) position (NED) and its derivatives up to snap; ``phi``: (3, n) the
    vertical-Euler roll (minus the heading of the belly z_B, NED) and two derivatives;
    ``wind_NED`` (n, 3): the forecast mean wind at the reference (None: still air).
    ``pitch_crossover_scale`` re-tunes the pitch PID (channel 2) of the Sec. 5.1.2 design for
    that fraction of its crossover (:func:`retune_pitch`; 1: the thesis's design, used by the
    Chapter 5 scenarios).

    The outer loop's pitch gain is ``1 / n_theta`` with ``n_theta`` the normal-acceleration
    sensitivity of the reference (:func:`sim.delta.transition.normal_sensitivity_R`) in the
    air-relative flow, as on the wing-borne plans: thrust tilt alone gives ``g``, but a
    climb or a wind adds the wing's lift slope (2 m/s climb: 14.3 m/s^2/rad). With ``1/g``
    the loop is 1.4x too stiff there, and a 0.3 m/s wind on the wing face during the 2 m/s
    take-off climb diverged (pitch limit cycle, elevons 30 deg to 30 deg in 0.1 s)."""
    M = pack(p)
    trim = solve_hover(p, -float(d[0, 0, 2]))
    v_air = d[1] if wind_NED is None else d[1] - wind_NED
    ff = hover_feedforward(M, d, phi, trim.u, v_air=None if wind_NED is None else v_air)
    ref = base_rows(ff.x, ff.u, d[1], ff.R_bo, feedback)
    ref[:, cl.R_CPOS] = 1.0
    # outer position loop of the missions (wind: bounded horizontal drift; calm: no effect
    # beyond the ~1e-10 m the feedback already leaves)
    from sim.delta.mission import OUTER_KD, OUTER_KP

    ref[:, cl.R_KPO] = OUTER_KP if feedback else 0.0
    ref[:, cl.R_KDO] = OUTER_KD
    n_th = np.zeros(d.shape[1])
    R_ob = np.ascontiguousarray(np.transpose(ff.R_bo, (0, 2, 1)).reshape(-1, 9))
    normal_sensitivity_R(M, R_ob, np.ascontiguousarray(v_air), np.ascontiguousarray(ff.u), n_th)
    ref[:, cl.R_INVN] = np.maximum(n_th, 0.0) / np.maximum(n_th, p.g_mps2) ** 2
    ref[:, cl.R_BLEND] = 1.0
    fill_design(ref, design(M, trim.x, trim.u, 1.0, 0.0))
    retune_pitch(ref, pitch_crossover_scale)
    return ref, ff


def retune_pitch(ref: A, scale: float, rows: slice | NDArray[np.bool_] | None = None) -> None:
    """Re-tune the pitch PID (channel 2) of ``ref`` rows for a gain crossover ``scale``
    times the design's: (5.13)-(5.16) at ``scale w_gc`` on the decoupled plant, which near
    ``w_gc`` is an inertia (``|G| ~ 1 / w^2``, docs/controller.md "Loop margins"), so
    ``K_P x scale^2``, ``K_D x scale`` (``T_D ~ 1 / w_gc``), ``K_I x scale^3``
    (``T_I = alpha T_D``); the same phase margin at the lower crossover. Scales compose:
    re-tuning by ``a`` then ``b`` is re-tuning by ``a b``."""
    retune_channel(ref, 2, scale, rows)


def retune_channel(
    ref: A, channel: int, scale: float, rows: slice | NDArray[np.bool_] | None = None
) -> None:
    """Re-tune the PID of decoupled ``channel`` (0 thrust: the position along the nose
    axis, 1 roll, 2 pitch, 3 yaw) as :func:`retune_pitch` does the pitch: every channel's
    decoupled plant is an inertia near its crossover (a mass along the nose axis)."""
    if scale == 1.0:
        return
    sel = slice(None) if rows is None else rows
    for col, factor in zip((cl.R_KP, cl.R_KI, cl.R_KD), retune_factors(scale), strict=True):
        ref[sel, col + channel] *= factor


def retune_factors(scale: float) -> tuple[float, float, float]:
    """Factors on (K_P, K_I, K_D) of the re-tune of :func:`retune_channel` for a crossover
    ``scale`` times the design's."""
    return scale**2, scale**3, scale


def level_plan(
    p: DeltaParams,
    v1_mps: float,
    v2_mps: float,
    t1_s: float,
    t2_s: float,
    duration_s: float,
    altitude_m: float = 4.0,
    feedback: bool = True,
) -> DeltaPlan:
    """Level flight v1 -> v2 (Sec. 4.2.1): min-snap on (v_a, alpha) between the two trims."""
    M = pack(p)
    n = round(duration_s * CONTROL_RATE_HZ) + 1
    t = np.arange(n) / CONTROL_RATE_HZ
    tr1, tr2 = solve_level(p, v1_mps, altitude_m), solve_level(p, v2_mps, altitude_m)
    pp = min_snap(np.array([[v1_mps, tr1.alpha_rad], [v2_mps, tr2.alpha_rad]]),
                  np.array([t1_s, t2_s]))  # fmt: skip
    dv = pp.derivatives(t, 4)  # (5, n, 2): v_a and alpha
    d = np.zeros((5, n, 3))
    va = dv[0, :, 0]
    d[0, :, 0] = np.concatenate([[0.0], np.cumsum(0.5 * (va[1:] + va[:-1]) / CONTROL_RATE_HZ)])
    d[1:, :, 0] = dv[0:4, :, 0]
    d[0, :, 2] = -altitude_m
    ff = forward_feedforward(M, d, dv[0:3, :, 1], tr1.u)
    ref = base_rows(ff.x, ff.u, d[1], ff.R_bo, feedback)
    ref[:, cl.R_CVA] = 1.0
    fill_design(ref, design(M, tr1.x, tr1.u, 0.0, 1.0))
    return DeltaPlan(
        t, ref, ff.x[0].copy(), d[2].copy(), np.full(n, 4, dtype=np.int64), "level",
        targets={"airspeed_ref_mps": va.copy(), "altitude_ref_m": np.full(n, altitude_m),
                 "alpha_ref_rad": dv[0, :, 1].copy()},
        info={"flat_input_residual_max": float(ff.residual.max()),
              "trim_1": tr1, "trim_2": tr2},
    )  # fmt: skip
