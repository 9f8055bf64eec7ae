"""In-flight re-planning of the delta wing (land now, divert) from the hover regime.

A re-plan replaces the rows of a :class:`~sim.delta.plan.DeltaPlan` from a splice step
``k_s`` on. The new position reference (a smooth stop that matches p, v and a of the old
reference at ``k_s``, then hover moves and a vertical landing:
:func:`server.service.land_now.land_now_reference`, :mod:`server.mavlink.divert`) is turned
into controller rows by the hover flatness of Sec. 3.4 (:func:`sim.delta.plan.hover_rows`,
flat outputs x, y, z and the vertical-Euler roll phi of (3.52), brought to rest from its
value and rate at the splice by a quintic, :func:`phi_stop`). The scheduled feedback (SVD
decoupler and PID gains of Sec. 5.1.2, with the plan's pitch scaling) is copied from the
old row at the splice; the columns the hover flatness recomputes per sample (outer-loop
pitch sensitivity ``R_INVN``, blend weight, error weights) are cross-faded from the old
row to the new ones over :data:`sim.delta.mission.SCHEDULE_BLEND_SAMPLES`: no gain steps.

No manoeuvre design (``design_leg``, ``optimise_flare``, ``trim_family``) is called: a
re-plan is one hover trim (:func:`sim.delta.trim.solve_hover`), one hover design and the
flatness of a few thousand samples (the measured time: ``benchmarks/delta_replan.py``).

Wing-borne and transition rows cannot be re-planned here (a position stop is not a delta
manoeuvre at 10 m/s), nor the rows of a flare that already count as hover (their attitude
is the manoeuvre's, not the hover flatness of the same p, v, a): a re-plan splices only in a
settled hover (:func:`settled_hover_mask`). Asked while wing-borne, the session defers it to
the first settled hover after the plan's own next flare
(:meth:`sim.delta.session.DeltaSession.replan_step` with ``defer``). Pure numpy: no clock,
no I/O.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from sim.delta import closed_loop as cl
from sim.delta.attitude import vertical_euler
from sim.delta.mission import SCHEDULE_BLEND_SAMPLES
from sim.delta.params import DeltaParams
from sim.delta.plan import CONTROL_RATE_HZ, hover_rows
from sim.delta.turbine import wind_NED

A = NDArray[np.float64]

LEAD_S = 0.02
"""Time between the re-plan request and the splice, s (10 control periods: the splice is
built from the old rows at a step the loop has not flown yet, so nothing jumps)."""
HOVER_BLEND = 0.99
"""Blend weight (``R_BLEND``) at or above which a row is on the hover branch."""
FADE_COLUMNS = slice(cl.R_CPOS, cl.R_BLEND + 1)
"""Columns cross-faded from the old row to the new rows (error weights, outer-loop gains,
pitch sensitivity, blend weight)."""
GAIN_COLUMNS = slice(cl.R_KRAW, cl.R_TL + 1)
"""Scheduled SVD decoupler and PID gains, copied from the old row at the splice."""


def lead_steps(rec_every: int) -> int:
    """Control periods from now to the splice (:data:`LEAD_S`), at least one record row."""
    return max(rec_every, math.ceil(LEAD_S * CONTROL_RATE_HZ))


def is_hover_row(row: A) -> bool:
    """Whether a reference row is on the hover branch (blend weight >= HOVER_BLEND)."""
    return bool(row[cl.R_BLEND] >= HOVER_BLEND)


REST_SPEED_MPS = 1e-3
"""Reference speed at or below which a hover row is at rest (a hold after a flare), m/s."""
SETTLE_STEPS = SCHEDULE_BLEND_SAMPLES
"""Control steps between the rest row next to a transition (the end of a flare, the start
of a forward transition) and the first (last) row a re-plan may splice at (measured in
docs/delta-model.md "Land now and divert in flight"; the scheduled gains are smoothed over
this many samples around a manoeuvre, :func:`sim.delta.mission.blend_schedule`)."""


def settled_hover_mask(
    blend: A, speed_mps: A, settle_steps: int = SETTLE_STEPS
) -> NDArray[np.bool_]:
    """Rows where a hover re-plan may splice: on the hover branch (blend weight >=
    :data:`HOVER_BLEND`) and settled, i.e. not in the nose-high part of a manoeuvre that
    already counts as hover (the end of a flare, the start of a forward transition: their
    rows carry the manoeuvre's own feedforward, not the hover flatness a re-plan builds).

    Per hover run (consecutive hover rows) with rest rows (reference speed <=
    :data:`REST_SPEED_MPS`): a run entered from a transition (not the plan's first rows) is
    settled from ``settle_steps`` after its first rest row on, a run left into a transition
    (not the plan's last rows) up to ``settle_steps`` before its last rest row; a run that
    starts the plan is settled from its start (take-off, the hover scenarios), one that ends
    it to its end (the landing). A run never at rest is not settled.

    Parameters
    ----------
    blend : ndarray, shape (n,)
        Blend weight ``R_BLEND`` of the plan's rows.
    speed_mps : ndarray, shape (n,)
        Norm of the reference velocity ``R_V`` of the rows, m/s.
    settle_steps : int
        Control steps between a transition's rest row and the settled rows.
    """
    hover = np.asarray(blend) >= HOVER_BLEND
    n = hover.shape[0]
    out = np.zeros(n, dtype=bool)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], hover.astype(np.int8), [0]])))
    for j, e in zip(edges[0::2], edges[1::2], strict=True):
        if j == 0 and e == n:
            out[j:e] = True
            continue
        rest = j + np.flatnonzero(np.asarray(speed_mps[j:e]) <= REST_SPEED_MPS)
        if rest.size == 0:
            continue
        lo = j if j == 0 else int(rest[0]) + settle_steps
        hi = e if e == n else int(rest[-1]) - settle_steps + 1
        if hi > lo:
            out[lo:hi] = True
    return out


def check_hover_speed(v_W_mps: A) -> None:
    """Raise ReplanRefusedError if a hover re-plan moves faster than
    :data:`sim.delta.turbine.DELTA_REPOSITION_MPS` (2 m/s: the hover pitch loop diverged at
    3 m/s) after its first second (the stop from the old plan's speed)."""
    from sim.airframes.base import ReplanRefusedError
    from sim.delta.turbine import DELTA_REPOSITION_MPS

    later = v_W_mps[round(CONTROL_RATE_HZ) :]
    top = float(np.max(np.linalg.norm(later, axis=1), initial=0.0))
    if top > DELTA_REPOSITION_MPS + 1e-6:
        raise ReplanRefusedError(
            f"the delta moves at most {DELTA_REPOSITION_MPS:g} m/s in hover; the new plan "
            f"needs {top:.1f} m/s (set MIS_CRUISE_MPS to {DELTA_REPOSITION_MPS:g} or less)"
        )


def smoothstep(n: int) -> A:
    """Weights 3 s^2 - 2 s^3 at s = i / (n - 1), i = 0 .. n-1 (0 at the splice, 1 at n-1)."""
    s = np.linspace(0.0, 1.0, max(n, 2))[:n]
    return np.asarray(s * s * (3.0 - 2.0 * s))


def crossfade(old_row: A, new_rows: A, cols: slice, n_fade: int) -> None:
    """Blend ``new_rows[:, cols]`` from ``old_row[cols]`` (first row) to their own values
    (row ``n_fade - 1`` on), in place."""
    n = min(n_fade, new_rows.shape[0])
    if n <= 0:
        return
    w = smoothstep(n_fade)[:n, None]
    new_rows[:n, cols] = (1.0 - w) * old_row[cols] + w * new_rows[:n, cols]


PHI_ACCEL_RADPS2 = 0.5
"""Angular acceleration of the roll-about-the-nose stop (phi of (3.52)), rad/s^2: the old
plan may be turning (the line's far-end turn, 0.45 rad/s), so phi comes to rest smoothly
instead of stopping at once (a 0.45 rad/s step saturated the elevons and diverged)."""


def phi_of_rows(rows: A) -> A:
    """Vertical-Euler roll phi (3.52) of reference rows, unwrapped, rad."""
    phi = [float(vertical_euler(tuple(float(v) for v in r[cl.R_RBO : cl.R_RBO + 9]))[0])
           for r in rows]  # fmt: skip
    return np.unwrap(np.array(phi))


def phi_stop(phi_old: A, n: int, rate_hz: float = CONTROL_RATE_HZ) -> A:
    """(3, n) phi, its rate and acceleration from the splice: a quintic in time that starts
    with the old plan's phi, rate and acceleration (central differences of ``phi_old``, five
    rows centred on the splice) and ends at rest (rate, acceleration and jerk zero) after
    ``T = max(1 s, 2 |rate| / PHI_ACCEL_RADPS2)``; then held.

    With x(t) = x0 + w0 t + a0 t^2 / 2 + c3 t^3 + c4 t^4 + c5 t^5, the end conditions
    dx/dt = d2x/dt2 = d3x/dt3 = 0 at T give a 3 x 3 linear system for (c3, c4, c5)."""
    h = 1.0 / rate_hz
    x0 = float(phi_old[2])
    w0 = float(phi_old[3] - phi_old[1]) / (2.0 * h)
    a0 = float(phi_old[3] - 2.0 * phi_old[2] + phi_old[1]) / h**2
    T = math.ceil(max(1.0, 2.0 * abs(w0) / PHI_ACCEL_RADPS2) * rate_hz) / rate_hz
    M = np.array([[3 * T**2, 4 * T**3, 5 * T**4], [6 * T, 12 * T**2, 20 * T**3],
                  [6.0, 24 * T, 60 * T**2]])  # fmt: skip
    c3, c4, c5 = np.linalg.solve(M, np.array([-w0 - a0 * T, -a0, 0.0]))
    t = np.minimum(np.arange(n) * h, T)
    out = np.empty((3, n))
    out[0] = x0 + w0 * t + a0 * t**2 / 2 + c3 * t**3 + c4 * t**4 + c5 * t**5
    out[1] = w0 + a0 * t + 3 * c3 * t**2 + 4 * c4 * t**3 + 5 * c5 * t**4
    out[2] = a0 + 6 * c3 * t + 12 * c4 * t**2 + 20 * c5 * t**3
    out[1:, t >= T] = 0.0
    return out


def hover_tail_rows(
    p: DeltaParams,
    old_rows: A,
    d_NED: A,
    wind_mean: A | None,
    n_fade: int = SCHEDULE_BLEND_SAMPLES,
) -> A:
    """Controller rows of a hover re-plan.

    Parameters
    ----------
    p : DeltaParams
        The airframe.
    old_rows : ndarray, shape (5, N_REF)
        The old plan's rows at the splice step - 2 .. + 2 (hover rows; the middle one is
        the splice).
    d_NED : ndarray, shape (5, n, 3)
        New reference position (NED, m) and its derivatives up to snap (m/s .. m/s^4);
        sample 0 is the splice step.
    wind_mean : ndarray or None
        Forecast mean wind (layout ``MEAN_*`` of :mod:`sim.wind.kernel`); None: still air.
    n_fade : int
        Samples of the cross-fade of :data:`FADE_COLUMNS`.

    Returns
    -------
    ndarray, shape (n, N_REF)
    """
    n = d_NED.shape[1]
    old_row = old_rows[2]
    phi = phi_stop(phi_of_rows(old_rows), n)
    wind = wind_NED(wind_mean, d_NED[0])
    rows, _ff = hover_rows(p, d_NED, phi, bool(old_row[cl.R_FB] > 0.5), wind)
    rows[:, GAIN_COLUMNS] = old_row[GAIN_COLUMNS]
    rows[:, cl.R_FB] = old_row[cl.R_FB]
    rows[:, cl.R_TFLOOR] = old_row[cl.R_TFLOOR]  # the plan's propeller floor (hover: its own)
    rows[:, cl.R_PHASE] = old_row[cl.R_PHASE]
    crossfade(old_row, rows, FADE_COLUMNS, n_fade)
    return rows
