"""Locate: residual loads per body axis, their noise floor, significance and whereabouts.

residual = implied loads (:mod:`sim.diagnosis.signals`) - nominal loads for the recorded
state and inputs (:mod:`sim.diagnosis.models`), for the airborne samples.

- noise floor per axis: robust standard deviation (1.4826 MAD) of the high-pass residual
  ``r - lowpass(r)``; the noise level of the low-passed residual follows from the
  filter's noise gain and the high-pass residual's autocorrelation;
- significance: ``z = RMS(lowpass(r)) / noise level of lowpass`` (> 3: significant);
- whereabouts: RMS of the low-passed residual in quintile bins of each envelope variable
  (airspeed, alpha, climb and advance ratio, rotor speed, height above ground, signs of the
  vertical acceleration and of the body rates) and over time;
- airborne samples (:func:`airborne_mask`): ``contact`` < 0.5 where the recording has it (the
  vehicle's own land detector and arming state for PX4/ArduPilot logs), else height above
  ground > 0.3 m with height = world z (ENU) minus the ground height (0 unless the metadata
  gives ``ground_height_m``), never "above the lowest point of the flight".
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from sim.diagnosis.context import Context
from sim.diagnosis.models import NominalModel
from sim.diagnosis.signals import derivative, implied_loads, lowpass, sg_window, smooth
from sim.importers.csv_contract import check_contract
from sim.recording import Recording

AXES = ("force_x", "force_y", "force_z", "moment_x", "moment_y", "moment_z")
AXIS_WORDS = ("body-x force", "body-y force", "body-z (thrust-axis) force", "body-x moment",
              "body-y moment", "body-z (yaw) moment")  # fmt: skip
AXIS_UNITS = ("N", "N", "N", "N m", "N m", "N m")
Z_SIGNIFICANT = 3.0
GROUND_CLEARANCE_M = 0.3  # without a contact column: airborne above this height
ENVELOPE_UNITS = {
    "airspeed_mps": "m/s", "alpha_deg": "deg", "climb_ratio": "", "advance_ratio": "",
    "rotor_radps": "rad/s", "height_m": "m", "accel_z_sign": "", "rate_x_sign": "",
    "rate_y_sign": "", "rate_z_sign": "",
}  # fmt: skip


@dataclass
class Located:
    ctx: Context
    residual: NDArray[np.float64]  # (N, 6)
    residual_lp: NDArray[np.float64]
    noise_floor: NDArray[np.float64]  # (6,) per-sample
    lp_noise: NDArray[np.float64]  # (6,) noise level of the low-passed residual
    z: NDArray[np.float64]  # (6,)
    used: NDArray[np.bool_]  # mask over the recording's samples
    statements: list[str]
    where: list[dict]
    ground: dict = field(default_factory=dict)  # airborne_mask's account of dropped samples


def ground_height_m(rec: Recording) -> float | None:
    """The ground height (world z, m) a recording's metadata gives, or None."""
    for d in (rec.meta, rec.meta.get("extra") or {}):
        v = d.get("ground_height_m") if isinstance(d, dict) else None
        if isinstance(v, int | float) and not isinstance(v, bool) and np.isfinite(v):
            return float(v)
    return None


def airborne_mask(rec: Recording) -> tuple[NDArray[np.bool_], float, dict]:
    """Airborne samples, the ground height (world z, m) and an account of what was dropped.

    With a ``contact`` column: airborne where contact < 0.5; the ground height is the median
    z while in contact (or the metadata's ``ground_height_m``). Without: the ground is at the
    metadata's ``ground_height_m`` (default z = 0, ENU) and a sample is airborne when its
    height above it exceeds 0.3 m. Returns ``(air, ground_z, info)``; ``info["message"]``
    says how many samples were dropped and why.
    """
    z = rec.vec("p_W_m")[:, 2]
    meta_z = ground_height_m(rec)
    n = len(z)
    if "contact" in rec.columns:
        c = rec.columns["contact"]
        air = c < 0.5
        on = ~air
        ground_z = float(np.median(z[on])) if on.any() else (meta_z if meta_z is not None else 0.0)
        why = "on the ground by the recording's contact column"
        if rec.meta.get("extra", {}).get("contact"):
            why += f" ({rec.meta['extra']['contact']})"
    else:
        ground_z = meta_z if meta_z is not None else 0.0
        air = z - ground_z > GROUND_CLEARANCE_M
        src = "the metadata's ground_height_m" if meta_z is not None else "ground at z = 0 (ENU)"
        why = f"within {GROUND_CLEARANCE_M} m of the ground ({src}, no contact column)"
    n_drop = int(n - air.sum())
    info = {
        "samples": n,
        "airborne": int(air.sum()),
        "dropped_ground": n_drop,
        "ground_z_m": ground_z,
        "reason": why,
        "message": f"{n_drop} of {n} samples dropped: {why}",
    }
    return air, ground_z, info


def _rotor_input(
    rec: Recording, model: NominalModel, group: str, v_air_B: NDArray[np.float64], dt_s: float
) -> NDArray[np.float64]:
    """The rotor input the model's loads take: measured speeds, or the model's own
    response to logged commands (``model.rotor_from_input``)."""
    x = rec.per_rotor(group) if group != "rotor_cmd" else rec.indexed("rotor_cmd")
    conv = getattr(model, "rotor_from_input", None)
    return conv(x, group, v_air_B, dt_s) if conv is not None else x


def noise_levels(r: NDArray[np.float64], dt_s: float):
    """Per-sample noise floor and the noise level of the low-passed residual, per axis.

    The noise is neither white (the aeroelastic AR(1) noise (17) is correlated over ~20 ms)
    nor stationary (it scales with dynamic pressure), so the level of the low-passed noise
    is measured, not derived: the high-pass residual is multiplied by random signs in
    0.1 s blocks (which keeps its local level and short correlation and destroys any slow
    content), low-passed, and its RMS averaged over 8 draws of a fixed-seed generator.
    """
    lp = lowpass(r, dt_s)
    hp = r - lp
    floor = np.maximum(np.sqrt(np.mean((hp - hp.mean(axis=0)) ** 2, axis=0)), 1e-12)
    rng = np.random.default_rng(0)
    nb = max(1, round(0.1 / dt_s))
    nblk = (r.shape[0] + nb - 1) // nb
    acc = np.zeros(r.shape[1])
    draws = 8
    for _ in range(draws):
        signs = np.repeat(rng.choice([-1.0, 1.0], size=nblk), nb)[: r.shape[0]]
        acc += np.mean(lowpass(hp * signs[:, None], dt_s) ** 2, axis=0)
    lp_noise = np.maximum(np.sqrt(acc / draws), 1e-12)
    return floor, lp_noise, lp


def build_context(
    rec: Recording,
    model: NominalModel,
    wind_known: bool = True,
    wind_offset_W: NDArray[np.float64] | None = None,
) -> tuple[Context, NDArray[np.bool_]]:
    """Nominal components, prediction and implied loads for ``rec``'s airborne samples, and
    the mask of those samples. ``wind_offset_W``: a steady wind added to the recorded one
    (the ``steady_wind`` refinement)."""
    group = check_contract(rec)
    bind = getattr(model, "bind", None)
    if bind is not None:  # models that read inputs beyond the contract (delta: elevons)
        bind(rec)
    t = rec.t_s
    dt = float(np.median(np.diff(t)))
    v = rec.vec("v_W_mps")
    q = rec.quat("q_WB")
    w = rec.vec("w_B_radps")
    p = rec.vec("p_W_m")
    wind = rec.vec("wind_W_mps") if (wind_known and rec.has_vec("wind_W_mps")) else np.zeros_like(v)
    if wind_offset_W is not None:
        wind = wind + np.asarray(wind_offset_W)[None, :]
    from sim.rotations import quat_to_rotmat

    R = quat_to_rotmat(q)
    v_AB_B = np.einsum("nji,nj->ni", R, wind - v)
    rotor = _rotor_input(rec, model, group, v_AB_B, dt)
    rotor_s = smooth(rotor, dt)
    # duties become rotor speeds only if the model maps them (the twin's own motor model)
    is_speed = group != "rotor_cmd" or bool(getattr(model, "maps_duty_to_speed", False))
    acc = rec.vec("acc_B_mps2") if rec.has_vec("acc_B_mps2") else None
    air, ground_z, _ = airborne_mask(rec)
    height = np.maximum(p[:, 2] - ground_z + getattr(model, "rest_height_m", 0.0), 0.0)
    implied, dw, src = implied_loads(
        mass_kg=model.mass_kg, J_B_kgm2=model.J_B_kgm2, J_P_kgm2=model.J_P_kgm2,
        spin=model.spin, g_mps2=model.g_mps2, dt_s=dt, v_W=v, q_WB=q, w_B=w,
        omega=rotor if is_speed else None, acc_B=acc,
    )  # fmt: skip
    # the implied moments (and forces without an IMU) come through the Savitzky-Golay
    # derivative filter: pass the model's loads through the same-window smoother so both
    # sides of the residual have the same bandwidth (a fast rate doublet would otherwise
    # leave filter mismatch, not physics, in the residual)
    smooth_axes = slice(3, 6) if acc is not None and np.all(np.isfinite(acc)) else slice(0, 6)

    def comps(rot, wnd):
        Ck = model.components(v, q, w, rot, wnd, height)
        if Ck.shape[0] > sg_window(dt):
            Ck[:, :, smooth_axes] = smooth(Ck[:, :, smooth_axes], dt)
        return Ck

    C = comps(rotor, wind)
    W = model.weights()
    pred = np.einsum("ncj,c->nj", C, W)
    com = getattr(model, "com_offset_m", None)
    if com is not None and np.any(com):
        pred[:, 3:] += np.cross(pred[:, :3], com)
    # latency / lag regressor: -(pred(Omega_s(t)) - pred(Omega_s(t - dt))) / dt
    Cs = comps(rotor_s, wind)
    rotor_prev = np.vstack([rotor_s[:1], rotor_s[:-1]])
    Cp = comps(rotor_prev, wind)
    rate_term = -(np.einsum("ncj,c->nj", Cs, W) - np.einsum("ncj,c->nj", Cp, W)) / dt
    dwind = np.empty((len(t), 6, 3))
    eps = 0.1
    for j in range(3):
        wj = wind.copy()
        wj[:, j] += eps
        dwind[:, :, j] = (np.einsum("ncj,c->nj", comps(rotor, wj), W)
                          - pred) / eps  # fmt: skip
    # envelope variables
    V = np.linalg.norm(v_AB_B, axis=1)
    alpha = np.arccos(np.clip(-v_AB_B[:, 2] / np.maximum(V, 1e-9), -1.0, 1.0))
    alpha_dot = derivative(np.unwrap(alpha), dt)
    alpha_dot[V < 1.0] = 0.0
    R_rot = getattr(model, "rotor_radius_m", 0.1)
    om_mean = np.maximum(np.abs(rotor).mean(axis=1) if is_speed else 1.0, 1e-6)
    tip = om_mean * R_rot
    a_W = derivative(v, dt)
    env = {
        "airspeed_mps": V,
        "alpha_deg": np.degrees(alpha),
        "climb_ratio": -v_AB_B[:, 2] / tip if is_speed else -v_AB_B[:, 2],
        "advance_ratio": np.linalg.norm(v_AB_B[:, :2], axis=1) / tip
        if is_speed
        else np.linalg.norm(v_AB_B[:, :2], axis=1),
        "rotor_radps": np.abs(rotor).mean(axis=1),
        "height_m": height,
        "accel_z_sign": np.sign(a_W[:, 2]),
        "rate_x_sign": np.sign(w[:, 0]),
        "rate_y_sign": np.sign(w[:, 1]),
        "rate_z_sign": np.sign(w[:, 2]),
    }
    edge = sg_window(dt, 1.0, 2)
    used = air.copy()
    used[:edge] = False
    used[-edge:] = False
    # drop a second after every take-off / before touch-down (contact transients)
    k1 = round(1.0 / dt)
    trans = np.flatnonzero(np.diff(air.astype(int)) != 0)
    for i in trans:
        used[max(0, i - k1) : i + k1] = False
    used &= np.all(np.isfinite(implied), axis=1) & np.all(np.isfinite(pred), axis=1)
    bat = rec.columns.get("battery_V")
    bat_A = rec.columns.get("battery_A")
    v_ref = getattr(model, "battery_V_nominal", None)
    if v_ref is None and bat is not None:
        v_ref = float(np.max(bat))  # estimate: the resting (least loaded) voltage
    return Context(
        t_s=t[used],
        dt_s=dt,
        mass_kg=model.mass_kg,
        J_B=np.asarray(model.J_B_kgm2),
        w_B=w[used],
        dw_B=dw[used],
        C=C[used],
        weights=W,
        pred=pred[used],
        implied=implied[used],
        rotor_rate_term=rate_term[used],
        dpred_dwind=dwind[used],
        alpha_dot=alpha_dot[used],
        battery_V=None if bat is None else bat[used],
        battery_A=None if bat_A is None else bat_A[used],
        battery_V_ref=v_ref,
        rotor_source=group,
        has_wing=model.has_wing,
        has_hforce=model.has_hforce,
        force_source=src,
        envelope={k: x[used] for k, x in env.items()},
        R_WB=R[used],
        v_AB_B=v_AB_B[used],
    ), used


def _fmt(x: float) -> str:
    return f"{x:.3g}"


def envelope_label(ctx: Context, name: str) -> tuple[str, str]:
    """Printed name and unit of envelope variable ``name`` for this recording's input kind:
    with normalised commands (0..1, not mapped to rotor speed) the rotor variable is a
    command without unit and the advance/climb ratios are airspeeds in m/s (there is no tip
    speed to divide by)."""
    rot = ctx.envelope.get("rotor_radps")
    is_cmd = ctx.rotor_source == "rotor_cmd" and (rot is None or float(np.max(rot)) <= 1.5)
    if is_cmd:
        cmd_labels = {"rotor_radps": ("rotor command", ""),
                      "advance_ratio": ("horizontal airspeed", "m/s"),
                      "climb_ratio": ("climb airspeed", "m/s")}  # fmt: skip
        if name in cmd_labels:
            return cmd_labels[name]
    u = ENVELOPE_UNITS.get(name, "")
    return (name.rsplit("_", 1)[0] if u else name), u


def whereabouts(ctx: Context, r_lp_axis: NDArray[np.float64]) -> dict:
    """Where |low-passed residual| concentrates: best envelope bin and time span."""
    total = float(np.sqrt(np.mean(r_lp_axis**2)))
    best: list[tuple[float, str, str]] = []
    for name, x in ctx.envelope.items():
        if not np.all(np.isfinite(x)) or np.ptp(x) == 0:
            continue
        if name.endswith("_sign"):
            for s_ in (-1.0, 1.0):
                m = x == s_
                if m.sum() > 0.1 * len(x):
                    rms = float(np.sqrt(np.mean(r_lp_axis[m] ** 2)))
                    word = "negative" if s_ < 0 else "positive"
                    best.append((rms / max(total, 1e-12), name, f"{name[:-5]} {word}"))
            continue
        qs = np.quantile(x, [0.0, 0.2, 0.4, 0.6, 0.8, 1.0])
        for b in range(5):
            m = (x >= qs[b]) & (x <= qs[b + 1])
            if m.sum() < 0.1 * len(x):
                continue
            rms = float(np.sqrt(np.mean(r_lp_axis[m] ** 2)))
            lab, u = envelope_label(ctx, name)
            if b == 0:
                desc = f"{lab} < {_fmt(qs[1])} {u}".strip()
            elif b == 4:
                desc = f"{lab} > {_fmt(qs[4])} {u}".strip()
            else:
                desc = f"{_fmt(qs[b])} < {lab} < {_fmt(qs[b + 1])} {u}".strip()
            best.append((rms / max(total, 1e-12), name, desc))
    best.sort(reverse=True)
    t = ctx.t_s
    e = r_lp_axis**2
    c = np.cumsum(e) / max(float(e.sum()), 1e-30)
    t_lo = float(t[min(len(t) - 1, int(np.searchsorted(c, 0.1)))])
    t_hi = float(t[min(len(t) - 1, int(np.searchsorted(c, 0.9)))])
    return {
        "concentration": [
            {"variable": b[1], "where": b[2], "rms_ratio": round(b[0], 3)} for b in best[:3]
        ],
        "time_span_s": [t_lo, t_hi],
    }


def locate(
    rec: Recording,
    model: NominalModel,
    wind_known: bool = True,
    wind_offset_W: NDArray[np.float64] | None = None,
) -> Located:
    """Residuals, noise floor, significance and plain-language statements."""
    ctx, used = build_context(rec, model, wind_known, wind_offset_W)
    _, _, ground = airborne_mask(rec)
    r = ctx.implied - ctx.pred
    floor, lp_noise, r_lp = noise_levels(r, ctx.dt_s)
    rms_lp = np.sqrt(np.mean(r_lp**2, axis=0))
    z = rms_lp / lp_noise
    statements = []
    where = []
    for a in range(6):
        wa = whereabouts(ctx, r_lp[:, a])
        wa["axis"] = AXES[a]
        where.append(wa)
        if z[a] > Z_SIGNIFICANT:
            conc = [c["where"] for c in wa["concentration"][:2] if c["rms_ratio"] > 1.2]
            tail = (" concentrated at " + " and ".join(conc)) if conc else " spread over the flight"
            statements.append(
                f"{AXIS_WORDS[a]} residual of {_fmt(rms_lp[a])} {AXIS_UNITS[a]} RMS, "
                f"{z[a]:.1f}x its noise level ({_fmt(lp_noise[a])} {AXIS_UNITS[a]}),{tail}"
            )
    ground["dropped_transitions"] = int(ground["airborne"] - used.sum())
    ground["message"] += (f"; {ground['dropped_transitions']} more around take-off/touch-down and"
                          " at the record's edges (filter transients)")  # fmt: skip
    return Located(ctx, r, r_lp, floor, lp_noise, z, used, statements, where, ground)
