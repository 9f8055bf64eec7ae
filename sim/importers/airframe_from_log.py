"""A starting ``kind: multirotor`` airframe file from an imported flight log.

What the log knows goes in as data, what it cannot know goes in as marked estimates:

- rotors (count, positions, thrust axes, spins), in the order of the recording's
  ``rotor_cmd_<i>``:

  * PX4 with control allocation: ``CA_ROTOR<i>_P{X,Y,Z}`` / ``A{X,Y,Z}`` (FRD, converted to
    FLU by the importer) and the sign of ``CA_ROTOR<i>_KM`` (> 0: counter-clockwise seen from
    above, spin +1 about FLU z);
  * ArduPilot: ``FRAME_CLASS`` / ``FRAME_TYPE`` and AP_MotorsMatrix's standard tables
    (angle from the nose, positive to the right, and spin of each motor number) on an arm of
    ``arm_m`` (an estimate);
  * PX4 mixer logs without ``CA_*``: the outputs that carry the hover (servo channels sit at
    their trim on the ground, idle motors stay near zero) on PX4's quad-X order (motor 1
    front-right CCW, 2 rear-left CCW, 3 front-left CW, 4 rear-right CW); other outputs get
    ``k_N: 0`` (not a lift rotor);

- thrust map ``T_i = k_N x_i^2`` calibrated on the log's hover: over the airborne samples
  (``contact`` = 0) with |v| < 1 m/s and |w| < 0.5 rad/s (all airborne samples if fewer than
  2 s), ``k_N = m mean(f_z) / mean(sum_lift x_i^2)`` (f_z: body-z specific force, so that
  thrust = m g at the hover command); without airborne samples, from the hover-throttle
  parameter (``MPC_THR_HOVER`` / ``MOT_THST_HOVER``, marked as such);
- estimates: mass (``mass_kg``, default 1.5 kg; k_N scales with it), inertia
  ``J = m L^2 (0.2, 0.2, 0.4)`` (L: mean arm length; a 450-class quad of 1.5 kg, L = 0.225 m
  gives 0.015 / 0.030 kg m^2), rotor radius 0.55 L, torque ratio ``k_m`` (PX4 |KM| when
  logged, else 0.016 m).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from sim.recording import Recording

# ArduPilot AP_MotorsMatrix::setup_quad_matrix: (angle from nose in deg, positive to the
# right; spin +1 = CCW seen from above) per motor number 1..4
ARDUPILOT_FRAMES: dict[tuple[int, int], tuple[str, list[tuple[float, int]]]] = {
    (1, 0): ("QUAD/PLUS", [(90.0, 1), (-90.0, 1), (0.0, -1), (180.0, -1)]),
    (1, 1): ("QUAD/X", [(45.0, 1), (-135.0, 1), (-45.0, -1), (135.0, -1)]),
    (1, 3): ("QUAD/H", [(45.0, -1), (-135.0, -1), (-45.0, 1), (135.0, 1)]),
}
PX4_QUAD_X = [(45.0, 1), (-135.0, 1), (-45.0, -1), (135.0, -1)]  # PX4 quad_x mixer order
DEFAULT_MASS_KG = 1.5
DEFAULT_ARM_M = 0.225
DEFAULT_K_M = 0.016
EXPONENT = 2.0


class AirframeFromLogError(ValueError):
    """The log does not say enough to write an airframe file (message names the field)."""


def _ring(table: list[tuple[float, int]], arm_m: float) -> list[dict[str, Any]]:
    out = []
    for ang_deg, spin in table:
        a = np.radians(ang_deg)
        # FRD (cos, sin) at angle a to the right of the nose -> FLU (cos, -sin)
        out.append({"position_B_m": [round(arm_m * float(np.cos(a)), 4),
                                     round(-arm_m * float(np.sin(a)), 4), 0.0],
                    "axis_B": [0.0, 0.0, 1.0], "spin": spin})  # fmt: skip
    return out


def _lift_outputs(rec: Recording) -> list[int]:
    """Indices of the ``rotor_cmd`` outputs that carry the hover (see module docstring)."""
    x = rec.indexed("rotor_cmd")
    contact = rec.columns.get("contact")
    ground = contact > 0.5 if contact is not None else np.zeros(len(x), bool)
    armed_part = ~ground if (~ground).sum() > 10 else np.ones(len(x), bool)
    servo = [i for i in range(x.shape[1]) if ground.sum() > 10 and np.median(x[ground, i]) >= 0.3]
    cand = [i for i in range(x.shape[1]) if i not in servo]
    if not cand:
        return []
    # motors idle near zero on the ground and run while armed: 95th percentile of each
    # output against the busiest one (an idle pusher stays below 6 % all the time)
    run = np.percentile(x[armed_part], 95, axis=0)
    top_run = max(run[i] for i in cand)
    return [i for i in cand if run[i] >= 0.25 * top_run and run[i] > 0.06]


def _hover_mask(rec: Recording) -> tuple[np.ndarray, str]:
    from sim.diagnosis.locate import airborne_mask

    air, _, _ = airborne_mask(rec)
    v = np.linalg.norm(rec.vec("v_W_mps"), axis=1)
    w = np.linalg.norm(rec.vec("w_B_radps"), axis=1)
    hov = air & (v < 1.0) & (w < 0.5)
    dt = float(np.median(np.diff(rec.t_s)))
    if hov.sum() * dt >= 2.0:
        return hov, "airborne samples with |v| < 1 m/s and |w| < 0.5 rad/s"
    return air, "all airborne samples (less than 2 s of quasi-hover)"


def airframe_from_recording(
    rec: Recording, mass_kg: float | None = None, arm_m: float | None = None
) -> tuple[dict[str, Any], list[str]]:
    """The airframe dict and the comment lines that explain where each number came from.

    Raises
    ------
    AirframeFromLogError
        When the rotor geometry cannot be had from the log.
    """
    ex = rec.meta.get("extra") or {}
    fmt = str(ex.get("log_format", ""))
    params = ex.get("params") or {}
    n = rec.n_rotors
    if not rec.has_per_rotor("rotor_cmd"):
        raise AirframeFromLogError("field 'rotor_cmd_0': the log has no actuator outputs")
    m = float(mass_kg) if mass_kg is not None else DEFAULT_MASS_KG
    notes: list[str] = []
    k_m = DEFAULT_K_M
    k_m_note = f"torque ratio k_m = {DEFAULT_K_M} m: ESTIMATE (typical propeller), edit"
    rotors: list[dict[str, Any]]
    ca = ex.get("ca_rotors")
    if fmt == "px4-ulog" and ca:
        cr = ca["rotors"]
        rotors = []
        for i in range(n):
            if i < len(cr):
                r = cr[i]
                rotors.append({"position_B_m": [round(float(c), 4) for c in r["position_B_m"]],
                               "axis_B": [round(float(c), 4) for c in r["axis_B"]],
                               "spin": int(r["spin"])})  # fmt: skip
            else:
                rotors.append({"position_B_m": [0.0, 0.0, 0.0], "axis_B": [0.0, 0.0, 1.0],
                               "spin": 1, "k_N": 0.0})  # fmt: skip
        lift = [i for i in range(min(n, len(cr)))]
        kms = [abs(float(cr[i]["km"])) for i in lift if cr[i]["km"]]
        if kms:
            k_m = float(np.mean(kms))
            k_m_note = f"torque ratio k_m = {k_m:.4g} m from |CA_ROTOR<i>_KM|"
        notes.append(
            f"rotors: CA_ROTOR_COUNT = {ca['count']}, positions/axes from CA_ROTOR<i>_P*/A* "
            "(FRD -> FLU), spin from the sign of CA_ROTOR<i>_KM (> 0: CCW from above)"
        )
    elif fmt.startswith("ardupilot"):
        fc, ft = int(params.get("FRAME_CLASS", -1)), int(params.get("FRAME_TYPE", -1))
        if (fc, ft) not in ARDUPILOT_FRAMES:
            raise AirframeFromLogError(
                f"field 'FRAME_CLASS/FRAME_TYPE': value {fc}/{ft} has no standard geometry table "
                "here (QUAD PLUS 1/0, X 1/1, H 1/3); write the rotors by hand"
            )
        name, table = ARDUPILOT_FRAMES[(fc, ft)]
        if n != len(table):
            raise AirframeFromLogError(f"field 'rotor_cmd': {n} motor outputs, {name} has "
                                       f"{len(table)}")  # fmt: skip
        arm = float(arm_m) if arm_m is not None else DEFAULT_ARM_M
        rotors = _ring(table, arm)
        lift = list(range(n))
        notes.append(
            f"rotors: FRAME_CLASS {fc} / FRAME_TYPE {ft} = {name}, AP_MotorsMatrix motor "
            f"order and spins; arm length {arm} m is an ESTIMATE (--arm-m), edit"
        )
    else:
        lift = _lift_outputs(rec)
        if len(lift) != 4:
            raise AirframeFromLogError(
                f"field 'CA_ROTOR_COUNT': the log has no control-allocation geometry and "
                f"{len(lift)} outputs carry the hover (not 4, quad X); write the rotors by hand"
            )
        arm = float(arm_m) if arm_m is not None else DEFAULT_ARM_M
        ring = _ring(PX4_QUAD_X, arm)
        rotors = []
        j = 0
        for i in range(n):
            if i in lift:
                rotors.append(ring[j])
                j += 1
            else:
                rotors.append({"position_B_m": [0.0, 0.0, 0.0], "axis_B": [0.0, 0.0, 1.0],
                               "spin": 1, "k_N": 0.0})  # fmt: skip
        notes.append(f"rotors: no CA_* geometry in the log; outputs {lift} carry the hover and are "
                     f"ASSUMED PX4 quad X (motor 1 FR CCW, 2 RL CCW, 3 FL CW, 4 RR CW) on an "
                     f"arm of {arm} m (ESTIMATE, --arm-m); the other outputs (servos, idle "
                     "motors) have k_N 0")  # fmt: skip
    x = rec.indexed("rotor_cmd")
    mask, how = _hover_mask(rec)
    dt = float(np.median(np.diff(rec.t_s)))
    if mask.sum() * dt >= 1.0 and rec.has_vec("acc_B_mps2"):
        fz = float(np.mean(rec.vec("acc_B_mps2")[mask, 2]))
        sx = float(np.mean(np.sum(x[mask][:, lift] ** EXPONENT, axis=1)))
        hover_cmd = float(np.mean(x[mask][:, lift]))
        k_N = m * fz / sx
        notes.append(f"thrust: calibrated on {mask.sum() * dt:.1f} s of the log's hover ({how}): "
                     f"mean body-z specific force {fz:.3f} m/s^2, mean sum of squared lift "
                     f"commands {sx:.4g}, hover command {hover_cmd:.3f}; k_N = mass_kg * "
                     f"{fz:.3f} / {sx:.4g} (scale k_N with mass_kg if you edit it)")  # fmt: skip
    else:
        key = "MPC_THR_HOVER" if fmt == "px4-ulog" else "MOT_THST_HOVER"
        if key not in params:
            raise AirframeFromLogError(f"field 'contact': the log has no airborne hover and no "
                                       f"{key} parameter to calibrate the thrust on")  # fmt: skip
        hover_cmd = float(params[key])
        k_N = m * 9.80665 / (len(lift) * hover_cmd**EXPONENT)
        notes.append(
            f"thrust: the log has no airborne hover (by its land detector); k_N from the "
            f"hover-throttle parameter {key} = {hover_cmd:.3f} taken as the hover "
            "command (thrust = m g there): a ROUGH ESTIMATE, recalibrate on a flight"
        )
    L = (
        float(np.mean([np.linalg.norm(rotors[i]["position_B_m"][:2]) for i in lift]))
        or DEFAULT_ARM_M
    )
    J = [round(m * L**2 * f, 5) for f in (0.2, 0.2, 0.4)]
    notes.append(f"mass_kg {m} : ESTIMATE, edit (weigh the vehicle; --mass-kg)")
    notes.append(f"J_B_kgm2 {J} = m L^2 (0.2, 0.2, 0.4) with L = {L:.3f} m: ESTIMATE, edit")
    notes.append(f"rotor_radius_m = 0.55 L = {0.55 * L:.3f} m: ESTIMATE, edit")
    notes.append(k_m_note)
    d: dict[str, Any] = {
        "format": "twin-airframe",
        "version": 1,
        "kind": "multirotor",
        "name": f"{ex.get('source_file', 'log')}-from-log".replace(".", "-"),
        "mass_kg": m,
        "J_B_kgm2": J,
        "rotor_radius_m": round(0.55 * L, 4),
        "rotors": rotors,
        "thrust": {"input": "rotor_cmd", "k_N": round(float(k_N), 4), "exponent": EXPONENT},
        "torque": {"k_m": round(float(k_m), 5)},
    }
    return d, notes


def airframe_yaml(d: dict[str, Any], notes: list[str], source: str) -> str:
    """The airframe file text: the notes as YAML comments, then the keys."""
    import yaml

    head = [f"# Airframe file written by `twin airframe-from-log` from {source}.",
            "# Quantities marked ESTIMATE are not in the log: edit them before trusting a",
            "# diagnosis of mass, inertia or geometry."]  # fmt: skip
    import textwrap

    for line in notes:
        wrapped = textwrap.wrap(line, 92)
        head += [f"# - {wrapped[0]}"] + [f"#   {w}" for w in wrapped[1:]]
    rotors = d["rotors"]
    body = {k: v for k, v in d.items() if k != "rotors"}
    text = yaml.safe_dump({k: body[k] for k in ("format", "version", "kind", "name", "mass_kg",
                                                 "J_B_kgm2", "rotor_radius_m")},
                          sort_keys=False, default_flow_style=None)  # fmt: skip
    text += "rotors:\n"
    for i, r in enumerate(rotors):
        line = yaml.safe_dump(r, default_flow_style=True, sort_keys=False).strip()
        text += f"  - {line}   # rotor_cmd_{i}\n"
    text += yaml.safe_dump({k: body[k] for k in ("thrust", "torque")}, sort_keys=False,
                           default_flow_style=None)  # fmt: skip
    return "\n".join(head) + "\n" + text
