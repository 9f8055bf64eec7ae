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

from sim.diagnosis.catalogue import BY_ID
from sim.diagnosis.explain import (
    K_FOLDS,
    Design,
    _filter,
    build_design,
    find_aliases,
    fit_with_ci,
    select,
    separability,
)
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


def _drop(sel, gone: set[str]):
    from sim.diagnosis.explain import Selection

    ids = [e for e in sel.ids if e not in gone]
    return Selection(ids, sel.steps, sel.score0, sel.score_final, np.zeros_like(sel.cv_theta_pred))


def _cross_axis(dt_s, contrib_by, r_lp_after, z_after, lp_noise) -> list[dict[str, Any]]:
    """Selected effects whose contribution moves with a residual they leave unexplained on
    another axis (uncentred cosine of the low-passed signals > ``COSINE_SAME_CAUSE``): one
    cause shows on both axes, and it is not this effect (e.g. a bent rotor axis: a force
    and a yaw moment both proportional to that rotor's thrust)."""
    from sim.diagnosis.signals import lowpass

    out = []
    for e, c in contrib_by.items():
        c_lp = lowpass(c, dt_s)
        rms = np.sqrt(np.mean(c_lp**2, axis=0))
        for a in range(6):
            if z_after[a] <= Z_SIGNIFICANT:
                continue
            ra = r_lp_after[:, a]
            for b in range(6):
                if rms[b] < 2.0 * lp_noise[b] or b == a:
                    continue
                cos = float(
                    ra @ c_lp[:, b] / max(np.linalg.norm(ra) * np.linalg.norm(c_lp[:, b]), 1e-30)
                )
                if abs(cos) > COSINE_SAME_CAUSE:
                    out.append({"effect": e, "axis": AXES[b], "moves_with_unexplained": AXES[a],
                                "cosine": round(cos, 3)})  # fmt: skip
                    break
            if out and out[-1]["effect"] == e:
                break
    return out


def _refit_selection(d: Design, sel):
    """The same effects, held-out predictions recomputed on the re-linearised design."""
    from sim.diagnosis.explain import Grams, Normal, Selection

    ne = Normal(d, sel.ids, Grams(d))
    A = np.concatenate([d.X[i] for i in sel.ids], axis=2)
    pred = np.zeros_like(d.y)
    for k in range(K_FOLDS):
        test_chunks = d.fold_of_chunk == k
        th = ne.solve((~test_chunks).astype(float))
        m = test_chunks[d.chunk]
        pred[m] = A[m] @ th
    return Selection(sel.ids, sel.steps, sel.score0, sel.score_final, pred)


@dataclass
class Diagnosis:
    located: Located
    design: Design
    ids: list[str]
    theta: dict[str, NDArray[np.float64]]
    result: dict[str, Any]
    located0: Located | None = None  # the nominal residual (differs with steady_wind)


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
    any_sig = bool(np.any(L0.z > Z_SIGNIFICANT))
    sel = select(d, any_sig, L0.lp_noise / scale)
    fits = fit_with_ci(d, sel.ids) if sel.ids else {}
    wind_total = np.zeros(3)
    if "steady_wind" in sel.ids:
        # the wind enters the loads nonlinearly: Gauss-Newton on the wind, refitting the
        # selected set against the re-linearised model each time
        for _ in range(WIND_ITERATIONS):
            wind_total = wind_total + fits["steady_wind"][0]
            L = locate(rec, model, wind_known, wind_total)
            d = build_design(L.ctx, L.residual, scale)
            find_aliases(d)
            sel = _refit_selection(d, sel)
            fits = fit_with_ci(d, sel.ids)
            if np.linalg.norm(fits["steady_wind"][0]) < 0.01:
                break
        th, lo, hi, boots = fits["steady_wind"]
        fits["steady_wind"] = (
            th + wind_total,
            lo + wind_total,
            hi + wind_total,
            boots + wind_total,
        )
    rec_fit, tilt_total = rec, np.zeros(2)
    if "thrust_axis_misalignment" in sel.ids:
        # the log's frame is rotated from the thrust frame: Gauss-Newton on the two angles,
        # re-expressing the recording in the estimated thrust frame each time (exact, so
        # the second-order thrust-axis part 1 - cos(tilt) leaves no residual)
        for _ in range(TILT_ITERATIONS):
            tilt_total = tilt_total + fits["thrust_axis_misalignment"][0]
            rec_fit = realigned_recording(rec, *tilt_total)
            L = locate(rec_fit, model, wind_known, wind_total if np.any(wind_total) else None)
            d = build_design(L.ctx, L.residual, scale)
            find_aliases(d)
            sel = _refit_selection(d, sel)
            fits = fit_with_ci(d, sel.ids)
            if np.max(np.abs(fits["thrust_axis_misalignment"][0])) < 1e-4:
                break
        fits["thrust_axis_misalignment"] = tuple(
            x + tilt_total for x in fits["thrust_axis_misalignment"]
        )
    ctx = L.ctx
    theta = {e: f[0] for e, f in fits.items()}
    theta_inc = dict(theta)
    if "steady_wind" in theta_inc:
        theta_inc["steady_wind"] = theta["steady_wind"] - wind_total
    if "thrust_axis_misalignment" in theta_inc:
        theta_inc["thrust_axis_misalignment"] = theta["thrust_axis_misalignment"] - tilt_total
    demoted: list[dict[str, Any]] = []
    while True:
        contrib_by = {}
        for e in sel.ids:
            phi = BY_ID[e].regressor(ctx)
            assert phi is not None
            contrib_by[e] = phi @ theta_inc[e]
        delta = sum(contrib_by.values(), np.zeros_like(L.residual))
        r_after = L.residual - delta
        _f2, _lp2, r_lp_after = noise_levels(r_after, ctx.dt_s)
        z_after = np.sqrt(np.mean(r_lp_after**2, axis=0)) / L.lp_noise
        bad = _cross_axis(ctx.dt_s, contrib_by, r_lp_after, z_after, L.lp_noise)
        if not bad:
            break
        demoted.extend(bad)
        gone = {b["effect"] for b in bad}
        sel = (
            _refit_selection(d, _drop(sel, gone)) if len(gone) < len(sel.ids) else _drop(sel, gone)
        )
        for g in gone:
            fits.pop(g, None)
            theta.pop(g, None)
            theta_inc.pop(g, None)
        if sel.ids:
            fits = fit_with_ci(d, sel.ids)
            theta = {e: f[0] for e, f in fits.items()}
            theta_inc = dict(theta)
    delta_model = sum(
        (contrib_by[e] for e in sel.ids if e not in RECORDING_EFFECTS or e == "steady_wind"),
        np.zeros_like(L.residual),
    )
    sep = separability(d, sel.ids, theta) if sel.ids else []
    findings: list[dict[str, Any]] = []
    ss0 = float(np.sum(d.y**2))
    filt = {e: _filter(contrib_by[e], ctx.dt_s) / scale for e in sel.ids}
    full_res = d.y - sum(filt.values(), np.zeros_like(d.y))
    ss_full = float(np.sum(full_res**2))
    for _step_i, e in enumerate(sel.ids):
        th, lo, hi = _canonical(e, *fits[e])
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
            "units": dict(zip(eff.params, eff.units, strict=True)),
            "variance_explained": ve,
            "equation": eff.equation,
            "explanation": eff.sentence,
            "equivalent": [a for a, b in d.aliases.items() if b == e],
        })  # fmt: skip
    if L is not L0 and findings:  # steady_wind: credit the re-linearisation to the wind
        total = 1.0 - float(
            np.sum(
                (
                    d.y
                    - sum(
                        (_filter(contrib_by[e], ctx.dt_s) / scale for e in sel.ids),
                        np.zeros_like(d.y),
                    )
                )
                ** 2
            )
            / np.sum(build_design(L0.ctx, L0.residual, scale).y ** 2)
        )
        gn = "steady_wind" if "steady_wind" in theta else "thrust_axis_misalignment"
        others = sum(f["variance_explained"] for f in findings if f["effect"] != gn)
        for f in findings:
            if f["effect"] == gn:
                f["variance_explained"] = total - others
                c0 = BY_ID[gn].regressor(L0.ctx)
                if c0 is not None:
                    c_rms = np.sqrt(np.mean((c0 @ theta[gn]) ** 2, axis=0))
                    f["axes"] = [AXES[a] for a in range(6) if c_rms[a] > 2.0 * L0.lp_noise[a]]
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
    # minus its held-out prediction
    y_before = build_design(L0.ctx, L0.residual, scale).y * scale if L is not L0 else d.y * scale
    y_after = (d.y - sel.cv_theta_pred) * scale
    implied_f = _filter(ctx.implied, ctx.dt_s)
    nr_before = _nrmse(y_before, implied_f)
    nr_after = _nrmse(y_after, implied_f)
    held: dict[str, Any] = {
        "method": f"{K_FOLDS} contiguous time blocks, each predicted by a fit on the others",
        "files": [],
    }
    if heldout:
        for h in heldout:
            Lh0 = locate(h, model, wind_known)
            Lh = Lh0
            if np.any(tilt_total):  # the same board: re-expressed with the fitted angles
                Lh = locate(realigned_recording(h, *theta["thrust_axis_misalignment"]), model,
                            wind_known)  # fmt: skip
            dh = np.zeros_like(Lh.residual)
            for e in sel.ids:
                if e == "thrust_axis_misalignment" and Lh is not Lh0:
                    continue
                phi = BY_ID[e].regressor(Lh.ctx)
                if phi is not None:
                    dh += phi @ theta[e]
            imp = _filter(Lh.ctx.implied, Lh.ctx.dt_s)
            held["files"].append({
                "source": h.source,
                "nrmse_before": _nrmse(_filter(Lh0.residual, Lh0.ctx.dt_s),
                                       _filter(Lh0.ctx.implied, Lh0.ctx.dt_s)),
                "nrmse_after": _nrmse(_filter(Lh.residual - dh, Lh.ctx.dt_s), imp),
            })  # fmt: skip
    sig = [a for a in range(6) if L0.z[a] > Z_SIGNIFICANT]
    red = None
    if sig:
        b = sum(nr_before[a] for a in sig)
        red = float(1.0 - sum(nr_after[a] for a in sig) / b) if b > 0 else None
    fitted = {f["effect"]: f["parameters"] for f in findings}
    plant, recording = correction_effects(fitted)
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
        "significance_z_after": dict(zip(AXES, map(float, z_after), strict=True)),
        "statements": L0.statements,
        "where": L0.where,
        "findings": findings,
        "unexplained": unexplained,
        "separability": sep,
        "demoted": demoted,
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
    return Diagnosis(L, d, sel.ids, theta, result, L0)
