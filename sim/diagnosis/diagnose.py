"""The diagnosis loop: locate -> explain -> model it (docs/diagnosis.md).

:func:`diagnose` takes a recording and a nominal model and returns a JSON-ready dict:
``findings`` (effect, axes, parameters, ci95, variance_explained, ...), ``unexplained``,
``statements``, ``nrmse_before`` / ``nrmse_after`` (per axis, held-out), ``heldout``,
``prediction_1s`` (open-loop velocity / rate error 1 s ahead, before / after),
``separability`` and ``correction`` (the fitted effects in the airframe-file format).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sim.diagnosis.bands import band_significance
from sim.diagnosis.catalogue import BY_ID
from sim.diagnosis.explain import (
    K_FOLDS,
    NRMSE_WORSE,
    OFFSET_FORCE,
    REF_FRACTION,
    Z_EFFECT,
    Design,
    build_design,
    find_aliases,
    fit_theta,
    fit_with_ci,
    savgol_smooth,
    select,
    separability,
)
from sim.diagnosis.lag import LaggedRotors
from sim.diagnosis.locate import (
    AXES,
    AXIS_UNITS,
    AXIS_WORDS,
    Z_SIGNIFICANT,
    Located,
    locate,
    noise_levels,
    whereabouts,
)
from sim.diagnosis.models import NominalModel
from sim.effects.layout import PLANT_EFFECTS, RECORDING_EFFECTS
from sim.effects.recording import realigned_recording
from sim.recording import Recording
from sim.rotations import quat_to_rotmat

HORIZON_S = 1.0
WIND_ITERATIONS = 4
TILT_ITERATIONS = 4


COSINE_SAME_CAUSE = 0.7
OFFSET_LIKE = 0.3  # a contribution whose std is below this share of its RMS is a constant
SENSOR_EFFECTS = (  # no real load: no lever arm either
    "imu_bias", "imu_bias_x", "imu_bias_y", "imu_bias_z", "sensor_latency",
    "thrust_axis_misalignment",
)
LEVER_ARM_MAX_M = 0.1  # the com_offset plausibility bound
TIMING_EFFECTS = ("motor_lag", "sensor_latency")  # time constants: +- dt/2 alignment


def _drop(sel, gone: set[str]):
    from sim.diagnosis.explain import Selection

    ids = [e for e in sel.ids if e not in gone]
    return Selection(ids, sel.steps, sel.score0, sel.score_final,
                     np.zeros_like(sel.cv_theta_pred), sel.offsets, sel.refused,
                     {k: v for k, v in sel.acting.items() if k not in gone})  # fmt: skip


def heldout_r2(
    target: NDArray[np.float64], x: NDArray[np.float64], d: Design
) -> tuple[float, float]:
    """(R^2, slope) of ``target ~ c + slope x`` on the held-out folds of ``d`` (each fold
    predicted from a fit on the others), against the constant-only prediction: how much
    of ``target`` ``x`` takes beyond an offset, on data the fit never saw."""
    fold = d.fold_of_chunk[d.chunk]
    sse1 = sse0 = 0.0
    for k in range(K_FOLDS):
        tr, te = fold != k, fold == k
        if not te.any() or tr.sum() < 3:
            continue
        A = np.column_stack([np.ones(int(tr.sum())), x[tr]])
        beta = np.linalg.lstsq(A, target[tr], rcond=None)[0]
        sse1 += float(np.sum((target[te] - beta[0] - beta[1] * x[te]) ** 2))
        sse0 += float(np.sum((target[te] - np.mean(target[tr])) ** 2))
    A = np.column_stack([np.ones_like(x), x])
    slope = float(np.linalg.lstsq(A, target, rcond=None)[0][1])
    return (1.0 - sse1 / sse0 if sse0 > 0 else 0.0), slope


def missing_hint(a: int, b: int) -> str:
    """The kind of missing physics that puts one cause on axes ``b`` (taken by a finding)
    and ``a`` (left unexplained)."""
    fa, fb = a < 3, b < 3
    if fa and fb:
        return ("a tilted thrust axis (thrust-axis / IMU misalignment) that turns thrust "
                "into the other force axis")  # fmt: skip
    if fa != fb:
        return ("one load acting off the centre of mass: a tilted rotor axis or a per-rotor "
                "thrust error (force and moment from one rotor's thrust)")  # fmt: skip
    return "a per-rotor thrust or torque error (moments about two axes from one rotor)"


def _who_takes(d: Design, named: list[str], a: int, r_a: NDArray[np.float64]) -> dict | None:
    """The unselected catalogue candidate whose regressor on axis ``a`` takes most of the
    residual ``r_a`` on held-out folds (R^2 > 0.3), if any."""
    best: dict[str, Any] | None = None
    for c in d.X:
        if c in named:
            continue
        Xa = d.X[c][:, a, :]
        if not np.any(Xa):
            continue
        x = Xa @ np.linalg.lstsq(Xa, r_a, rcond=None)[0]
        r2, _ = heldout_r2(r_a, x, d)
        if r2 > 0.3 and (best is None or r2 > best["heldout_r2"]):
            best = {"effect": c, "heldout_r2": round(r2, 3)}
    return best


def _cross_axis(dt_s, d, contrib_by, r_lp_after, z_after, lp_noise):
    """Findings that take another axis's unexplained residual (docs/diagnosis.md, Selection):

    - a contribution that is (nearly) a constant on axis b (std < ``OFFSET_LIKE`` of its RMS)
      and an unexplained residual on axis a with uncentred cosine > ``COSINE_SAME_CAUSE``:
      two constants cannot be told apart, one body-fixed cause (a tilted rotor axis) shows
      on both, and it is not this effect -> demoted;
    - otherwise the contribution must predict the other axis's residual beyond a constant
      offset on held-out folds (R^2 > ``COSINE_SAME_CAUSE``^2) -> demoted, unless it is a real
      load (not a sensor effect) whose force explains a moment residual through a lever arm
      within ``LEVER_ARM_MAX_M``: then it is kept and the moment is noted as its lever arm.

    Returns (demoted, notes)."""
    from sim.diagnosis.signals import lowpass

    out, notes = [], []
    unexpl = [a for a in range(6) if z_after[a] > Z_SIGNIFICANT]
    for e, c in contrib_by.items():
        c_lp = lowpass(c, dt_s)
        rms = np.sqrt(np.mean(c_lp**2, axis=0))
        hit = None
        for b in range(6):
            if rms[b] < 2.0 * lp_noise[b]:
                continue
            cb = c_lp[:, b]
            constant = float(np.std(cb)) < OFFSET_LIKE * float(rms[b])
            for a in unexpl:
                if a == b:
                    continue
                ra = r_lp_after[:, a]
                if constant:
                    cos = float(ra @ cb / max(np.linalg.norm(ra) * np.linalg.norm(cb), 1e-30))
                    if abs(cos) > COSINE_SAME_CAUSE:
                        hit = {"effect": e, "axis": AXES[b], "moves_with_unexplained": AXES[a],
                               "cosine": round(cos, 3), "test": "constant on both axes",
                               "reason": f"{e} is a near-constant on {AXES[b]} and a constant "
                               f"residual stays on {AXES[a]} (cosine {cos:.2f}): one "
                               "body-fixed cause shows on both axes, and it is not this "
                               "effect"}  # fmt: skip
                        break
                    continue
                r2, slope = heldout_r2(ra, cb, d)
                if r2 <= COSINE_SAME_CAUSE**2:
                    continue
                lever = b < 3 <= a and a - 3 != b and e not in SENSOR_EFFECTS
                if lever and abs(slope) <= LEVER_ARM_MAX_M:
                    notes.append({"effect": e, "axis": AXES[b], "moves_with_unexplained":
                                  AXES[a], "heldout_r2": round(r2, 3),
                                  "lever_arm_m": round(slope, 4),
                                  "note": f"the unexplained {AXES[a]} residual moves with "
                                  f"{e}'s {AXES[b]} (held-out R^2 {r2:.2f}) as if that "
                                  f"force acted {abs(slope):.3f} m off the centre of mass: "
                                  "kept; the model lacks where this load acts"})  # fmt: skip
                    continue
                hit = {"effect": e, "axis": AXES[b], "moves_with_unexplained": AXES[a],
                       "heldout_r2": round(r2, 3), "test": "held-out regression",
                       "reason": f"{e}'s {AXES[b]} contribution predicts the unexplained "
                       f"{AXES[a]} residual on held-out data (R^2 {r2:.2f} beyond an "
                       "offset): one cause shows on both axes, and it is not this effect"}  # fmt: skip  # noqa: E501
                break
            if hit is not None:
                break
        if hit is not None:
            a = AXES.index(hit["moves_with_unexplained"])
            b = AXES.index(hit["axis"])
            hit["missing"] = missing_hint(a, b)
            who = _who_takes(d, list(contrib_by), a, r_lp_after[:, a])
            if who is not None:
                hit["candidate_taking_it"] = who
            out.append(hit)
    return out, notes


def _refit_selection(d: Design, sel):
    """The same effects, held-out predictions recomputed on the re-linearised design."""
    from sim.diagnosis.explain import Selection, cv_prediction

    pred = cv_prediction(d, sel.fitted, sel.ids)
    return Selection(sel.ids, sel.steps, sel.score0, sel.score_final, pred, sel.offsets,
                     sel.refused, sel.acting)  # fmt: skip


@dataclass
class Diagnosis:
    located: Located
    design: Design
    ids: list[str]
    theta: dict[str, NDArray[np.float64]]
    result: dict[str, Any]
    located0: Located | None = None  # the nominal residual (differs with steady_wind)
    heldout_pred: NDArray[np.float64] | None = None
    """(N, 6) the findings' held-out prediction of the residual (N, N m; 0.25 s filter)."""


def _nrmse(res: NDArray[np.float64], ref: NDArray[np.float64]) -> list[float]:
    """RMS residual per axis over the pooled std of the implied forces (force axes) or
    moments (moment axes): an axis the flight barely excites does not blow up the ratio."""
    var = np.var(ref, axis=0)
    sd = np.empty(6)
    sd[:3] = np.sqrt(np.mean(var[:3]))
    sd[3:] = np.sqrt(np.mean(var[3:]))
    sd = np.maximum(sd, 1e-12)
    return [float(x) for x in np.sqrt(np.mean(res**2, axis=0)) / sd]


def _prediction(rec: Recording, L: Located, model: NominalModel, delta_B: NDArray | None):
    """Open-loop 1 s-ahead error of velocity (m/s) and body rate (rad/s), RMS over starts.

    v(t0+T) = v(t0) + int R (F_model / m) dt - g T e_z; w likewise with J^-1 (M - w x J w)
    using recorded attitude and rates inside the window (the model's loads, not the IMU's).
    """
    ctx = L.ctx
    used_idx = np.flatnonzero(L.used)
    t = ctx.t_s
    dt = ctx.dt_s
    v = rec.vec("v_W_mps")[L.used]
    w = ctx.w_B
    q = rec.quat("q_WB")[L.used]
    R = quat_to_rotmat(q)
    F = ctx.pred[:, :3] if delta_B is None else ctx.pred[:, :3] + delta_B[:, :3]
    Mm = ctx.pred[:, 3:] if delta_B is None else ctx.pred[:, 3:] + delta_B[:, 3:]
    a_W = np.einsum("nij,nj->ni", R, F) / ctx.mass_kg
    a_W[:, 2] -= model.g_mps2
    J = ctx.J_B
    gyro = np.cross(w, J * w)
    dw = (Mm - gyro - (ctx.implied[:, 3:] - J * ctx.dw_B - gyro)) / J  # rotor-inertia terms kept
    n_h = round(HORIZON_S / dt)
    ca = np.concatenate([np.zeros((1, 3)), np.cumsum(a_W, axis=0) * dt])
    cw = np.concatenate([np.zeros((1, 3)), np.cumsum(dw, axis=0) * dt])
    ev, ew = [], []
    for s in range(0, len(t) - n_h, max(1, n_h // 2)):
        e = s + n_h
        if used_idx[e] - used_idx[s] != n_h:  # window crosses a gap
            continue
        ev.append(v[s] + (ca[e] - ca[s]) - v[e])
        ew.append(w[s] + (cw[e] - cw[s]) - w[e])
    if not ev:
        return None
    return {
        "velocity_rms_mps": float(np.sqrt(np.mean(np.sum(np.array(ev) ** 2, axis=1)))),
        "rate_rms_radps": float(np.sqrt(np.mean(np.sum(np.array(ew) ** 2, axis=1)))),
        "windows": len(ev),
    }


def _canonical(eid: str, th, lo, hi, boots):
    e = BY_ID[eid]
    if eid == "mass_error":
        tb = e.to_canonical(boots)
        return e.to_canonical(th), np.percentile(tb, 2.5, 0), np.percentile(tb, 97.5, 0)
    return th, lo, hi


def correction_effects(fits: dict[str, dict[str, float]]) -> tuple[dict, dict]:
    """Split fitted effects into plant and recording sections of an airframe file."""
    plant, recording = {}, {}
    for eid, vals in fits.items():
        if eid in PLANT_EFFECTS:
            plant[eid] = vals
        elif eid in RECORDING_EFFECTS:
            recording[eid] = vals
    return plant, recording


def _physical(res: NDArray[np.float64], mass_kg: float, J_B) -> list[float]:
    """RMS per body axis in physical units: specific force (m/s^2) on the force axes
    (force / mass) and angular acceleration (rad/s^2) on the moment axes (moment / J)."""
    div = np.concatenate([[mass_kg] * 3, np.asarray(J_B, dtype=float)])
    return [float(x) for x in np.sqrt(np.mean(res**2, axis=0)) / div]


def too_small(d: Design, lp_scaled: NDArray[np.float64], named: list[str]) -> list[dict]:
    """Catalogue candidates this flight cannot excite: at ``REF_FRACTION`` of its
    plausibility bound (per parameter, one at a time) the effect's contribution stays below
    ``Z_EFFECT`` x the noise level on every axis. Each comes with the manoeuvre that would
    show it (``Effect.separate_by``)."""
    out = []
    for e, X in d.X.items():
        if e in named:
            continue
        eff = BY_ID[e]
        ref = REF_FRACTION * d.bounds.get(e, eff.bound)
        z = max(
            float(np.max(np.sqrt(np.mean((X[:, :, j] * ref) ** 2, axis=0)) / lp_scaled))
            for j in range(X.shape[2])
        )
        if z < Z_EFFECT:
            unit = eff.units[0] if eff.units[0] != "-" else ""
            out.append({
                "effect": e, "reference": f"{ref:.3g} {unit}".strip(), "z_at_reference": z,
                "manoeuvre": eff.separate_by,
                "statement": f"{e}: too small to see on this flight ({ref:.3g} {unit} would "
                f"leave {z:.1f}x the noise level); would show on: {eff.separate_by}",
            })  # fmt: skip
    return out


def diagnose(
    rec: Recording,
    model: NominalModel,
    heldout: list[Recording] | None = None,
    wind_known: bool = True,
) -> Diagnosis:
    """Run the whole loop on ``rec`` against ``model`` (see module docstring)."""
    L0 = locate(rec, model, wind_known)
    L = L0
    scale = L0.noise_floor
    d = build_design(L.ctx, L.residual, scale)
    find_aliases(d)
    bands = band_significance(L0.residual, L0.ctx.dt_s)
    z_band = np.max(np.array(list(bands.values())), axis=0) if bands else np.zeros(6)
    any_sig = bool(np.any(L0.z > Z_SIGNIFICANT) or np.any(z_band > Z_SIGNIFICANT))
    lp_scaled = L0.lp_noise / scale
    sel = select(d, any_sig, lp_scaled)
    fits = fit_with_ci(d, sel.fitted) if sel.fitted else {}
    wind_total = np.zeros(3)
    lag_total = 0.0
    refine = [e for e in ("steady_wind", "motor_lag") if e in sel.ids]
    if refine:
        # the wind and a rotor lag enter the loads nonlinearly: Gauss-Newton, refitting the
        # selected set against the re-linearised model each time
        for _ in range(WIND_ITERATIONS):
            if "steady_wind" in refine:
                wind_total = wind_total + fits["steady_wind"][0]
            if "motor_lag" in refine:
                lag_total = max(lag_total + float(fits["motor_lag"][0][0]), 0.0)
            m_i = LaggedRotors(model, lag_total, L0.ctx.dt_s) if lag_total > 0 else model
            L = locate(rec, m_i, wind_known, wind_total if "steady_wind" in refine else None)
            d = build_design(L.ctx, L.residual, scale)
            find_aliases(d)
            sel = _refit_selection(d, sel)
            fits = fit_with_ci(d, sel.fitted)
            wind_done = "steady_wind" not in refine or np.linalg.norm(fits["steady_wind"][0]) < 0.01
            lag_done = "motor_lag" not in refine or abs(float(fits["motor_lag"][0][0])) < 2e-4
            if wind_done and lag_done:
                break
        for e, tot in (("steady_wind", wind_total), ("motor_lag", np.array([lag_total]))):
            if e in refine:
                th, lo, hi, boots = fits[e]
                fits[e] = (th + tot, lo + tot, hi + tot, boots + tot)
    rec_fit, tilt_total = rec, np.zeros(2)
    if "thrust_axis_misalignment" in sel.ids:
        # the log's frame is rotated from the thrust frame: Gauss-Newton on the two angles,
        # re-expressing the recording in the estimated thrust frame each time (exact, so
        # the second-order thrust-axis part 1 - cos(tilt) leaves no residual)
        m_t = LaggedRotors(model, lag_total, L0.ctx.dt_s) if lag_total > 0 else model
        for _ in range(TILT_ITERATIONS):
            tilt_total = tilt_total + fits["thrust_axis_misalignment"][0]
            rec_fit = realigned_recording(rec, *tilt_total)
            L = locate(rec_fit, m_t, wind_known, wind_total if np.any(wind_total) else None)
            d = build_design(L.ctx, L.residual, scale)
            find_aliases(d)
            sel = _refit_selection(d, sel)
            fits = fit_with_ci(d, sel.fitted)
            if np.max(np.abs(fits["thrust_axis_misalignment"][0])) < 1e-4:
                break
        fits["thrust_axis_misalignment"] = tuple(
            x + tilt_total for x in fits["thrust_axis_misalignment"]
        )
        for e, tot in (("steady_wind", wind_total), ("motor_lag", np.array([lag_total]))):
            if e in refine and e in fits:
                # refitted against the re-linearised model: its increment on the total
                fits[e] = tuple(x + tot for x in fits[e])
    ctx = L.ctx
    # the re-linearised effects: their totals sit in the model the design is built on
    totals = {"steady_wind": wind_total, "motor_lag": np.array([lag_total]),
              "thrust_axis_misalignment": tilt_total}  # fmt: skip

    def increments(th: dict) -> dict:
        """Parameters as increments on the re-linearised model (totals removed)."""
        return {e: v - totals[e] if e in totals else v for e, v in th.items()}

    theta = {e: f[0] for e, f in fits.items()}
    theta_inc = increments(theta)
    demoted: list[dict[str, Any]] = []
    notes: list[dict[str, Any]] = []
    refused: list[dict[str, Any]] = list(sel.refused)

    def refit(gone: set[str]) -> None:
        nonlocal sel, fits, theta, theta_inc
        sel = (
            _refit_selection(d, _drop(sel, gone)) if len(gone) < len(sel.ids) else _drop(sel, gone)
        )
        keep_tot = {e: fits[e] for e in totals if e in sel.ids}
        fits = fit_with_ci(d, sel.fitted) if sel.fitted else {}
        fits.update(keep_tot)  # the refined totals stay (the design is linearised there)
        theta = {e: f[0] for e, f in fits.items()}
        theta_inc = increments(theta)

    def contributions(c) -> dict[str, NDArray[np.float64]]:
        out = {}
        for e in sel.ids:
            phi = BY_ID[e].regressor(c)
            assert phi is not None
            out[e] = phi @ theta_inc[e]
        return out

    while True:
        contrib_by = contributions(ctx)
        delta = sum(contrib_by.values(), np.zeros_like(L.residual))
        r_after = L.residual - delta
        _f2, _lp2, r_lp_after = noise_levels(r_after, ctx.dt_s)
        z_after = np.sqrt(np.mean(r_lp_after**2, axis=0)) / L.lp_noise
        bad, notes = _cross_axis(ctx.dt_s, d, contrib_by, r_lp_after, z_after, L.lp_noise)
        if not bad:
            break
        demoted.extend(bad)
        refit({b["effect"] for b in bad})
    # held-out files: no finding may raise any axis's NRMSE there by more than 2 %
    held_loc0 = [locate(h, model, wind_known) for h in heldout or []]
    held_loc = list(held_loc0)
    realigned = bool(np.any(tilt_total))
    if realigned:  # the same board: re-expressed with the fitted angles
        held_loc = [locate(realigned_recording(h, *theta["thrust_axis_misalignment"]), model,
                           wind_known) for h in heldout or []]  # fmt: skip

    def held_delta(Lh: Located, ids: list[str], th: dict) -> NDArray[np.float64]:
        dh = np.zeros_like(Lh.residual)
        for e in ids:
            if e == "thrust_axis_misalignment" and realigned:
                continue  # already in the re-expressed recording
            phi = BY_ID[e].regressor(Lh.ctx)
            if phi is not None:
                dh += phi @ th[e]
        return dh

    def held_worst(ids: list[str], th: dict) -> tuple[float, int, int]:
        """Largest held-out-file RMS ratio after / before over files and axes, counting an
        axis only where the added error exceeds 3x that file's low-pass noise level."""
        worst = (0.0, -1, -1)
        for i, Lh in enumerate(held_loc):
            Lb = held_loc0[i]
            rb = np.sqrt(np.mean(savgol_smooth(Lb.residual, Lb.ctx.dt_s) ** 2, axis=0))
            dh = held_delta(Lh, ids, th)
            ra = np.sqrt(np.mean(savgol_smooth(Lh.residual - dh, Lh.ctx.dt_s) ** 2, axis=0))
            for a in range(6):
                ratio = float(ra[a] / max(rb[a], 1e-12))
                added = np.sqrt(max(ra[a] ** 2 - rb[a] ** 2, 0.0))
                if added <= Z_SIGNIFICANT * Lh.lp_noise[a]:
                    ratio = min(ratio, 1.0)
                if ratio > worst[0]:
                    worst = (ratio, i, a)
        return worst

    while sel.ids and held_loc:
        ratio, i_f, a_w = held_worst(sel.ids, theta)
        if ratio <= NRMSE_WORSE:
            break
        trial = {}
        for e in sel.ids:
            rest = [x for x in sel.ids if x != e]
            th_r = fit_theta(d, [*sel.offsets, *rest]) if rest else {}
            # the design is linearised about the refined totals
            th_r = {e: v + totals[e] if e in totals else v for e, v in th_r.items()}
            trial[e] = held_worst(rest, th_r)[0] if rest else 1.0
        e_out = min(trial, key=lambda e: trial[e])
        refused.append({"effect": e_out, "axis": AXES[a_w], "nrmse_ratio": ratio,
                        "data": heldout[i_f].source if heldout else ""})  # fmt: skip
        refit({e_out})
        contrib_by = contributions(ctx)
        delta = sum(contrib_by.values(), np.zeros_like(L.residual))
        r_after = L.residual - delta
        _f2, _lp2, r_lp_after = noise_levels(r_after, ctx.dt_s)
        z_after = np.sqrt(np.mean(r_lp_after**2, axis=0)) / L.lp_noise
        notes = [n for n in notes if n["effect"] in sel.ids]
    delta_model = sum(
        (contrib_by[e] for e in sel.ids if e not in RECORDING_EFFECTS or e == "steady_wind"),
        np.zeros_like(L.residual),
    )
    sep = separability(d, sel.ids, theta, sel.offsets) if sel.ids else []
    findings: list[dict[str, Any]] = []
    ss0 = float(np.sum(d.y**2))
    filt = {e: savgol_smooth(contrib_by[e], ctx.dt_s) / scale for e in sel.ids}
    full_res = d.y - sum(filt.values(), np.zeros_like(d.y))
    ss_full = float(np.sum(full_res**2))
    for _step_i, e in enumerate(sel.ids):
        th, lo, hi = _canonical(e, *fits[e])
        ci_boot = {n: [float(a), float(b)] for n, a, b in zip(BY_ID[e].params, lo, hi, strict=True)}
        if e in TIMING_EFFECTS:
            # commands and states are aligned only to within one sample: a time constant
            # is known to +- dt/2 beyond the noise the bootstrap measures
            lo, hi = lo - 0.5 * ctx.dt_s, hi + 0.5 * ctx.dt_s
        # drop-one share: how much of the residual's sum of squares returns without it
        ve = min(1.0, max(0.0, float((np.sum((full_res + filt[e]) ** 2) - ss_full) / ss0)))
        c_rms = np.sqrt(np.mean(contrib_by[e] ** 2, axis=0))
        axes = [AXES[a] for a in range(6) if c_rms[a] > 2.0 * L.lp_noise[a]] or [
            AXES[int(np.argmax(c_rms / L.lp_noise))]
        ]
        eff = BY_ID[e]
        findings.append({
            "effect": e,
            "axes": axes,
            "parameters": {n: float(v) for n, v in zip(eff.params, th, strict=True)},
            "ci95": {n: [float(a), float(b)] for n, a, b in zip(eff.params, lo, hi, strict=True)},
            "ci95_bootstrap": ci_boot,
            "units": dict(zip(eff.params, eff.units, strict=True)),
            "variance_explained": ve,
            "equation": eff.equation,
            "explanation": eff.sentence,
            "equivalent": [a for a, b in d.aliases.items() if b == e],
        })  # fmt: skip
    rid = next((e for e in ("steady_wind", "motor_lag", "thrust_axis_misalignment")
                if e in sel.ids), None)
    if L is not L0 and findings and rid is not None:  # credit the re-linearisation to it
        total = 1.0 - float(
            np.sum(
                (
                    d.y
                    - sum(
                        (savgol_smooth(contrib_by[e], ctx.dt_s) / scale for e in sel.ids),
                        np.zeros_like(d.y),
                    )
                )
                ** 2
            )
            / np.sum(build_design(L0.ctx, L0.residual, scale).y ** 2)
        )
        others = sum(f["variance_explained"] for f in findings if f["effect"] != rid)
        for f in findings:
            if f["effect"] == rid:
                f["variance_explained"] = total - others
                c0 = BY_ID[rid].regressor(L0.ctx)
                if c0 is not None:
                    c_rms = np.sqrt(np.mean((c0 @ theta[rid]) ** 2, axis=0))
                    f["axes"] = [AXES[a] for a in range(6) if c_rms[a] > 2.0 * L0.lp_noise[a]]
    # the constant body-fixed offsets fitted beside the findings (never findings themselves)
    offsets = []
    for o in sel.offsets:
        th_o, lo_o, hi_o, _b = fits[o]
        base_axis = 0 if o == OFFSET_FORCE else 3
        for j in range(3):
            a = base_axis + j
            val = float(th_o[j] * scale[a])
            if abs(val) < Z_SIGNIFICANT * L.lp_noise[a]:
                continue
            phys = val / (ctx.mass_kg if a < 3 else float(ctx.J_B[a - 3]))
            offsets.append({
                "axis": AXES[a], "value": val, "unit": AXIS_UNITS[a],
                "ci95": [float(lo_o[j] * scale[a]), float(hi_o[j] * scale[a])],
                "physical": phys, "physical_unit": "m/s^2" if a < 3 else "rad/s^2",
                "statement": f"constant body-fixed {AXIS_WORDS[a]} offset of {val:.3g} "
                f"{AXIS_UNITS[a]} ({phys:.3g} {'m/s^2' if a < 3 else 'rad/s^2'}), fitted "
                "beside the findings and not named: "
                + ("an accelerometer bias, a thrust axis tilted from the logged body frame "
                   "or a tilted rotor" if a < 3 else
                   "a centre-of-mass offset, a tilted rotor or a per-rotor thrust error"),
            })  # fmt: skip
    unexplained = []
    for a in range(6):
        if z_after[a] > Z_SIGNIFICANT:
            wa = whereabouts(ctx, r_lp_after[:, a])
            unexplained.append({
                "axis": AXES[a],
                "rms": float(np.sqrt(np.mean(r_lp_after[:, a] ** 2))),
                "unit": AXIS_UNITS[a],
                "z": float(z_after[a]),
                "where": wa["concentration"],
                "time_span_s": wa["time_span_s"],
                "statement": f"unexplained {AXIS_WORDS[a]} residual of "
                f"{np.sqrt(np.mean(r_lp_after[:, a] ** 2)):.3g} {AXIS_UNITS[a]} RMS "
                f"({z_after[a]:.1f}x noise), concentrated at "
                + " and ".join(c["where"] for c in wa["concentration"][:2]),
            })  # fmt: skip
    # held-out NRMSE of the filtered residual (time blocks predicted from the other folds)
    # before: the nominal residual; after: the (re-linearised, for steady_wind) residual
    # minus the findings' held-out prediction (the offsets fitted beside them not removed)
    y_before = build_design(L0.ctx, L0.residual, scale).y * scale if L is not L0 else d.y * scale
    y_after = (d.y - sel.cv_theta_pred) * scale
    implied_f = savgol_smooth(ctx.implied, ctx.dt_s)
    nr_before = _nrmse(y_before, implied_f)
    nr_after = _nrmse(y_after, implied_f)
    held: dict[str, Any] = {
        "method": f"{K_FOLDS} contiguous time blocks, each predicted by a fit on the others",
        "measure": "RMS of the residual low-passed at 0.25 s: NRMSE (over the pooled std of "
        "the implied forces or moments) and physical units per body axis (specific force "
        "m/s^2, angular acceleration rad/s^2)",
        "folds": {
            "rms_before": dict(zip(AXES, _physical(y_before, ctx.mass_kg, ctx.J_B), strict=True)),
            "rms_after": dict(zip(AXES, _physical(y_after, ctx.mass_kg, ctx.J_B), strict=True)),
        },
        "files": [],
    }
    for h, Lh, Lb in zip(heldout or [], held_loc, held_loc0, strict=True):
        dh = held_delta(Lh, sel.ids, theta)
        imp = savgol_smooth(Lh.ctx.implied, Lh.ctx.dt_s)
        rb = savgol_smooth(Lb.residual, Lb.ctx.dt_s)
        ra = savgol_smooth(Lh.residual - dh, Lh.ctx.dt_s)
        held["files"].append({
            "source": h.source,
            "samples": int(Lh.ctx.n),
            "nrmse_before": _nrmse(rb, imp),
            "nrmse_after": _nrmse(ra, imp),
            "rms_before": dict(zip(AXES, _physical(rb, Lh.ctx.mass_kg, Lh.ctx.J_B), strict=True)),
            "rms_after": dict(zip(AXES, _physical(ra, Lh.ctx.mass_kg, Lh.ctx.J_B), strict=True)),
            "noise_level": dict(zip(AXES, _physical(Lh.lp_noise[None, :], Lh.ctx.mass_kg,
                                                    Lh.ctx.J_B), strict=True)),
        })  # fmt: skip
    sig = [a for a in range(6) if L0.z[a] > Z_SIGNIFICANT]
    red = None
    if sig:
        b = sum(nr_before[a] for a in sig)
        red = float(1.0 - sum(nr_after[a] for a in sig) / b) if b > 0 else None
    fitted = {f["effect"]: f["parameters"] for f in findings}
    plant, recording = correction_effects(fitted)
    small = too_small(d, lp_scaled, sel.ids)
    result: dict[str, Any] = {
        "source": rec.source,
        "airframe": model.name,
        "samples_used": int(ctx.n),
        "force_source": ctx.force_source,
        "rotor_source": ctx.rotor_source,
        "noise_floor": dict(zip(AXES, map(float, L.noise_floor), strict=True)),
        "residual_rms_lowpass": dict(
            zip(AXES, map(float, np.sqrt(np.mean(L0.residual_lp**2, 0))), strict=True)
        ),
        "significance_z": dict(zip(AXES, map(float, L0.z), strict=True)),
        "significance_z_bands": {k: dict(zip(AXES, v, strict=True)) for k, v in bands.items()},
        "significance_z_after": dict(zip(AXES, map(float, z_after), strict=True)),
        "statements": L0.statements + _band_statements(bands, L0.z),
        "where": L0.where,
        "findings": findings,
        "unexplained": unexplained,
        "offsets": offsets,
        "separability": sep,
        "demoted": demoted,
        "refused": refused,
        "moves_with": notes,
        "too_small": small,
        "selection_steps": sel.steps,
        "candidates": list(d.X),
        "aliases": d.aliases,
        "nrmse_before": dict(zip(AXES, nr_before, strict=True)),
        "nrmse_after": dict(zip(AXES, nr_after, strict=True)),
        "nrmse_reduction_significant_axes": red,
        "heldout": held,
        "prediction_1s": {
            "before": _prediction(rec, L0, model, None),
            "after": _prediction(rec_fit, L, model, delta_model) if sel.ids else None,
        },
        "correction": {"effects": plant, "recording": recording},
    }
    if not findings and not unexplained:
        result["summary"] = (
            "no significant mismatch: the model explains the recording to its noise floor"
        )
    elif findings:
        result["summary"] = "; ".join(
            f"{f['effect']} " + ", ".join(f"{k} = {v:.3g}" for k, v in f["parameters"].items())
            for f in findings
        )
    else:
        result["summary"] = "unexplained: " + "; ".join(u["statement"] for u in unexplained)
    return Diagnosis(L, d, sel.ids, theta, result, L0, sel.cv_theta_pred * scale)


def _band_statements(bands: dict[str, list[float]], z_lp: NDArray[np.float64]) -> list[str]:
    """A line for each axis significant in a band but not in the 1 s low-pass."""
    out = []
    for label, z in bands.items():
        for a in range(6):
            if z[a] > Z_SIGNIFICANT and z_lp[a] <= Z_SIGNIFICANT:
                out.append(f"{AXIS_WORDS[a]} residual significant in the {label} band "
                           f"({z[a]:.1f}x its noise level there), not in the 1 s low-pass")  # fmt: skip  # noqa: E501
    return out
