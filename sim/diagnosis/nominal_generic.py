"""Nominal loads of a user-described multirotor or tail-sitter (airframe file ``kind:
multirotor``), so the diagnosis works on vehicles that are not the twin's.

File (JSON/YAML, docs/diagnosis.md §Airframe files)::

    format: twin-airframe
    version: 1
    kind: multirotor
    name: my-quad
    mass_kg: 1.2
    J_B_kgm2: [0.011, 0.011, 0.021]
    rotor_radius_m: 0.12
    rotor_inertia_kgm2: 0.0          # J_P (optional)
    rotors:                          # body FLU (x forward, y left, z up = thrust side)
      - {position_B_m: [0.16, -0.16, 0.0], axis_B: [0, 0, 1], spin: 1}   # spin +1: CCW from above
      - {position_B_m: [0.0, 0.0, 0.0], axis_B: [1, 0, 0], spin: 1, k_N: 0.0}   # optional
        # per-output k_N (default thrust.k_N); 0 for a logged output that is not a rotor
        # (a servo channel of a VTOL log)
    thrust: {input: rotor_cmd, k_N: 38.0, exponent: 2.0}   # T_i = k x_i^e (x: command 0..1
                                                          # or rotor_radps)
    torque: {k_m: 0.016}             # drag torque Q_i = k_m T_i (m), reaction -spin Q_i axis
    wing: {area_m2: 0.3, cl_alpha_per_rad: 3.5, cd0: 0.05, cd_alpha2: 1.0}   # optional flat wing
    effects: {}                      # fitted corrections (same names as sim.effects.layout)

Loads (body B): thrust ``sum T_i a_i`` with moments ``p_i x T_i a_i`` and reaction torques
``-s_i Q_i a_i``; the optional wing is a thin-airfoil lift/drag pair in the body x-z plane
(alpha = atan2(-v_z, v_x) of the air velocity), lift ``1/2 rho V^2 S cl_alpha alpha``
(clipped at +-15 deg), drag ``1/2 rho V^2 S (cd0 + cd_alpha2 alpha^2)``. rho = 1.225.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sim.diagnosis import components as cm
from sim.effects.layout import PLANT_EFFECTS
from sim.rotations import quat_to_rotmat

RHO = 1.225


class GenericFileError(ValueError):
    """Bad multirotor airframe file (message names the field)."""


def _num(d: dict[str, Any], key: str, where: str, positive: bool = False) -> float:
    v = d.get(key)
    if isinstance(v, bool) or not isinstance(v, int | float) or not np.isfinite(v):
        raise GenericFileError(f"{where}: field '{key}': value {v!r} is not a number")
    if positive and v <= 0:
        raise GenericFileError(f"{where}: field '{key}': value {v!r} must be > 0")
    return float(v)


@dataclass
class GenericNominal:
    name: str
    mass_base_kg: float
    J_base: tuple[float, float, float]
    rotor_radius_m: float
    pos: NDArray[np.float64]
    axis: NDArray[np.float64]
    spin: NDArray[np.float64]
    thrust_input: str
    k_T: NDArray[np.float64]  # (n,) per-rotor thrust constant, N
    exponent: float
    k_m: float
    J_P_kgm2: float = 0.0
    wing: dict[str, float] | None = None
    effects: dict[str, dict[str, float]] = field(default_factory=dict)
    source: dict[str, Any] = field(default_factory=dict)
    g_mps2: float = 9.81

    def __post_init__(self) -> None:
        e = self.effects
        self.mass_kg = self.mass_base_kg * (1.0 + e.get("mass_error", {}).get("delta", 0.0))
        dJ = e.get("inertia_error", {})
        self.J_B_kgm2 = tuple(
            float(j * (1.0 + dJ.get(f"delta_{c}", 0.0)))
            for j, c in zip(self.J_base, "xyz", strict=True)
        )
        self.n_rotors = len(self.spin)
        self.has_wing = self.wing is not None
        self.has_hforce = False
        co = e.get("com_offset", {})
        self.com_offset_m = np.array([co.get(f"r_{c}_m", 0.0) for c in "xyz"])

    def rotor_from_input(
        self, x: NDArray[np.float64], group: str, v_air_B: NDArray[np.float64], dt_s: float
    ) -> NDArray[np.float64]:
        """The logged rotor input as the thrust map's input (``v_air_B``, ``dt_s`` unused:
        the file's map is static)."""
        if group == "rotor_cmd" and self.thrust_input != "rotor_cmd":
            raise GenericFileError(
                f"field 'thrust.input': the file maps {self.thrust_input!r} but the recording "
                "has only rotor_cmd_<i>"
            )
        return np.asarray(x, dtype=np.float64)

    def components(self, v_W, q_WB, w_B, rotor, wind_W, height_m) -> NDArray[np.float64]:
        N = v_W.shape[0]
        C = np.zeros((N, cm.NC, 6))
        R = quat_to_rotmat(q_WB)
        v_AB_B = np.einsum("nji,nj->ni", R, wind_W - v_W)
        x = np.abs(rotor)
        T = self.k_T[None, :] * x**self.exponent  # (N, n)
        h = np.maximum(height_m, self.rotor_radius_m)
        gg = (self.rotor_radius_m / (4.0 * h)) ** 2
        for i in range(self.n_rotors):
            a = self.axis[i]
            r = self.pos[i]
            Fi = T[:, i : i + 1] * a[None, :]
            C[:, cm.C_THRUST, :3] += Fi
            C[:, cm.C_THRUST, 3:] += np.cross(r, Fi)
            C[:, cm.C_TORQUE, 3:] += -self.spin[i] * self.k_m * Fi
            v_hub = v_AB_B - np.cross(w_B, r)
            v_perp = v_hub - (v_hub @ a)[:, None] * a[None, :]
            Frd = x[:, i : i + 1] * v_perp
            C[:, cm.C_ROTOR_DRAG_UNIT, :3] += Frd
            C[:, cm.C_ROTOR_DRAG_UNIT, 3:] += np.cross(r, Frd)
            Fg = (T[:, i] * gg)[:, None] * a[None, :]
            C[:, cm.C_GROUND_UNIT, :3] += Fg
            C[:, cm.C_GROUND_UNIT, 3:] += np.cross(r, Fg)
        V = np.linalg.norm(v_AB_B, axis=1)
        C[:, cm.C_BODY_DRAG_UNIT, :3] = 0.5 * RHO * V[:, None] * v_AB_B
        if self.wing is not None:
            wg = self.wing
            alpha = np.arctan2(-v_AB_B[:, 2], -v_AB_B[:, 0])
            alpha = np.clip(alpha, -np.radians(15), np.radians(15))
            q = 0.5 * RHO * V**2 * wg["area_m2"]
            i_A = v_AB_B / np.maximum(V, 1e-9)[:, None]
            k_A = np.cross(i_A, np.array([0.0, 1.0, 0.0]))
            C[:, cm.C_WING_LIFT, :3] = (q * wg["cl_alpha_per_rad"] * alpha)[:, None] * k_A
            C[:, cm.C_WING_DRAG, :3] = (q * (wg["cd0"] + wg["cd_alpha2"] * alpha**2))[:, None] * i_A
            C[:, cm.C_LIFT_SLOPE, :3] = (q * wg["cl_alpha_per_rad"])[:, None] * k_A
        return C

    def weights(self) -> NDArray[np.float64]:
        e = self.effects
        w = np.zeros(cm.NC)
        w[[cm.C_THRUST, cm.C_TORQUE, cm.C_WING_LIFT, cm.C_WING_DRAG]] = 1.0
        w[cm.C_THRUST] *= 1.0 + e.get("thrust_coefficient_error", {}).get("delta", 0.0)
        w[cm.C_TORQUE] *= 1.0 + e.get("torque_coefficient_error", {}).get("delta", 0.0)
        w[cm.C_WING_LIFT] *= 1.0 + e.get("wing_lift_error", {}).get("delta", 0.0)
        w[cm.C_WING_DRAG] *= 1.0 + e.get("wing_drag_error", {}).get("delta", 0.0)
        w[cm.C_ROTOR_DRAG_UNIT] = e.get("rotor_drag", {}).get("k_Ns_per_m_rad", 0.0)
        w[cm.C_BODY_DRAG_UNIT] = e.get("body_drag", {}).get("CdA_m2", 0.0)
        w[cm.C_GROUND_UNIT] = e.get("ground_effect", {}).get("k", 0.0)
        return w

    def correction_dict(self, fitted: dict[str, dict[str, float]]) -> dict[str, Any]:
        d = dict(self.source)
        eff = {k: dict(v) for k, v in (d.get("effects") or {}).items()}
        for k, v in fitted.items():
            cur = eff.setdefault(k, {})
            for n, x in v.items():
                cur[n] = cur.get(n, 0.0) + x
        d.update({"kind": "multirotor", "name": f"{self.name}-corrected", "effects": eff})
        return d


WING_KEYS = ("area_m2", "cl_alpha_per_rad", "cd0", "cd_alpha2")


def _wing(wing: Any, where: str) -> dict[str, float] | None:
    """The optional flat-wing block: one line naming a missing or bad key."""
    if wing is None:
        return None
    if not isinstance(wing, dict):
        raise GenericFileError(
            f"{where}: field 'wing': must be a mapping with {', '.join(WING_KEYS)}"
        )
    for k in WING_KEYS:
        if k not in wing:
            raise GenericFileError(f"{where}: field 'wing.{k}': missing (the wing block needs "
                                   f"{', '.join(WING_KEYS)})")  # fmt: skip
    return {k: _num(wing, k, f"{where} wing") for k in WING_KEYS}


def parse_generic(d: dict[str, Any], where: str) -> GenericNominal:
    """Validate a ``kind: multirotor`` airframe file."""
    rotors = d.get("rotors")
    if not isinstance(rotors, list) or not rotors:
        raise GenericFileError(f"{where}: field 'rotors': must be a non-empty list")
    pos, axis, spin, k_rotor = [], [], [], []
    for i, r in enumerate(rotors):
        if not isinstance(r, dict):
            raise GenericFileError(f"{where}: field 'rotors[{i}]': must be a mapping")
        p = np.asarray(r.get("position_B_m"), dtype=np.float64)
        a = np.asarray(r.get("axis_B", [0.0, 0.0, 1.0]), dtype=np.float64)
        if p.shape != (3,) or a.shape != (3,) or np.linalg.norm(a) == 0:
            raise GenericFileError(f"{where}: field 'rotors[{i}]': position_B_m and axis_B must "
                                   "be 3-vectors (axis non-zero)")  # fmt: skip
        s = r.get("spin")
        if s not in (1, -1):
            raise GenericFileError(
                f"{where}: field 'rotors[{i}].spin': value {s!r} must be 1 or -1"
            )
        pos.append(p)
        axis.append(a / np.linalg.norm(a))
        spin.append(float(s))
        k_rotor.append(r.get("k_N"))
    th = d.get("thrust") or {}
    if th.get("input") not in ("rotor_cmd", "rotor_radps"):
        raise GenericFileError(f"{where}: field 'thrust.input': value {th.get('input')!r} must "
                               "be rotor_cmd or rotor_radps")  # fmt: skip
    J = d.get("J_B_kgm2")
    if not isinstance(J, list) or len(J) != 3:
        raise GenericFileError(f"{where}: field 'J_B_kgm2': value {J!r} must be a list of 3")
    eff = d.get("effects") or {}
    for k in eff:
        if k not in PLANT_EFFECTS and k not in ("imu_bias", "sensor_latency", "steady_wind"):
            raise GenericFileError(f"{where}: field 'effects.{k}': unknown effect")
    wing = d.get("wing")
    return GenericNominal(
        name=str(d.get("name", "multirotor")),
        mass_base_kg=_num(d, "mass_kg", where, True),
        J_base=(float(J[0]), float(J[1]), float(J[2])),
        rotor_radius_m=_num(d, "rotor_radius_m", where, True),
        pos=np.array(pos), axis=np.array(axis), spin=np.array(spin),
        thrust_input=th["input"],
        k_T=np.array([_num(th, "k_N", where + " thrust", True) if k is None
                      else _num({"k_N": k}, "k_N", f"{where} rotors[{i}]")
                      for i, k in enumerate(k_rotor)]),
        exponent=float(th.get("exponent", 2.0)),
        k_m=_num(d.get("torque") or {"k_m": 0.0}, "k_m", where + " torque"),
        J_P_kgm2=float(d.get("rotor_inertia_kgm2", 0.0)),
        wing=_wing(wing, where),
        effects={k: {n: float(x) for n, x in v.items()} for k, v in eff.items()},
        source=d,
    )  # fmt: skip
