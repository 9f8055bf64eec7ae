"""Nominal loads of a user-described multirotor or tail-sitter (airframe file ``kind:
multirotor``), so the diagnosis works on vehicles that are not the twin's.

File (JSON/YAML, docs/diagnosis.md §The multirotor airframe file)::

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
    wing:                            # optional flat wing
      {area_m2: 0.3, cl_alpha_per_rad: 3.5, cd0: 0.05, cd_alpha2: 1.0,
       chord_B: [1, 0, 0], span_B: [0, 1, 0], position_B_m: [0, 0, 0]}   # optional axes
    surfaces:                        # optional control surfaces (elevons, flaps)
      - {channel: 0, trim: 0.5, max_deflection_rad: 0.35,      # logged output -> deflection
         force_B_m2_per_rad: [0, 0, -0.02], moment_B_m3_per_rad: [0, 0.004, 0],
         wash_rotor: 2}              # optional: the rotor whose slipstream it sits in
    effects: {}                      # fitted corrections (catalogue / sim.effects.layout names)

Loads (body B), with ``x_i`` the rotor input and ``v`` the air velocity relative to the
body (``R^T (w - v)``, eq. (1) of seed 000):

- rotors: thrust ``T_i = k_i x_i^e`` along ``a_i`` with moment ``p_i x T_i a_i`` and
  reaction torque ``-s_i k_m T_i a_i``. Unit regressors for the catalogue: rotor drag
  ``sum_i |x_i| v_perp,i`` (``v_perp`` the hub air velocity across ``a_i``; split per body
  axis for the anisotropic coefficient), the flapping-type moment ``sum_i |x_i| a_i x
  v_perp,i`` (blade flapping tilts the disc away from the edgewise flow: a pitching/rolling
  moment proportional to rotor speed times in-plane speed, e.g. Mahony, Kumar & Corke 2012,
  IEEE RAM 19(3)), per-rotor thrust loads, the thrust moments (arm-length error) and
  ``T_i ln(x_i / x_med)`` (``dT/de`` of the thrust exponent, ``x_med`` the median input);
- wing (optional): a flat plate with chord axis ``c`` and span axis ``s`` (``n = c x s``
  the normal; default the body x-z plane, a tail-sitter's wing in the body y-z plane is
  ``chord_B: [0, 0, 1]``): ``alpha = atan2(u.n, u.c)`` of the body's velocity through the
  air ``u = -v`` (clipped at +-15 deg), lift ``1/2 rho V^2 S cl_alpha alpha`` along
  ``i_A x s``, drag ``1/2 rho V^2 S (cd0 + cd_alpha2 alpha^2)`` along ``i_A = v / V``, at
  ``position_B_m`` (moment ``r x F``);
- control surfaces: deflection ``delta = max_deflection_rad (x_channel - trim) / (1 - trim)``
  from the logged output on the importer's 0..1 scale (``(PWM - PWM_MIN) / (PWM_MAX -
  PWM_MIN)``: with trim 0.5 the servo centre 1500 us of a 1000-2000 us range is 0 and the
  ends are +-max_deflection_rad), or ``elevon_rad_<channel>`` when the recording has it;
  loads ``q_eff delta (force_B_m2_per_rad, moment_B_m3_per_rad)`` with ``q_eff = 1/2 rho
  V^2 + T_j / (pi R^2)`` (momentum theory: the far-wake slipstream's dynamic pressure is
  the disc loading) when the surface sits in rotor ``j``'s wash, else ``1/2 rho V^2``.

rho = 1.225 kg/m^3. Every bad key or value raises :class:`GenericFileError` with one line
naming the field path and the reason.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sim.diagnosis import components as cm
from sim.effects.layout import PLANT_EFFECTS, RECORDING_EFFECTS
from sim.rotations import quat_to_rotmat

RHO = 1.225
ALPHA_MAX_RAD = np.radians(15.0)

TOP_KEYS = {
    "format", "version", "kind", "name", "mass_kg", "J_B_kgm2", "rotor_radius_m",
    "rotor_inertia_kgm2", "rotors", "thrust", "torque", "wing", "surfaces", "effects",
    "recording", "comment", "notes", "estimates",
}  # fmt: skip
ROTOR_KEYS = {"position_B_m", "axis_B", "spin", "k_N", "comment"}
WING_REQUIRED = ("area_m2", "cl_alpha_per_rad", "cd0", "cd_alpha2")
WING_KEYS = {*WING_REQUIRED, "chord_B", "span_B", "position_B_m", "comment"}
SURFACE_KEYS = {"channel", "trim", "max_deflection_rad", "force_B_m2_per_rad",
                "moment_B_m3_per_rad", "wash_rotor", "comment"}  # fmt: skip
GENERIC_EFFECTS: dict[str, tuple[str, ...]] = {
    "rotor_flapping_moment": ("k_f",),
    "rotor_drag_per_axis": ("k_x", "k_y"),
    "arm_length_error": ("delta",),
    "thrust_exponent_error": ("d_exponent",),
    "rotor_thrust_error": tuple(f"delta_{i}" for i in range(cm.MAX_ROTORS)),
    "surface_effectiveness_error": ("delta",),
}
"""Correction effects only the multirotor file knows (parameter names in order)."""


class GenericFileError(ValueError):
    """Bad multirotor airframe file (message names the field)."""


def _num(d: dict[str, Any], key: str, where: str, positive: bool = False,
         default: float | None = None) -> float:  # fmt: skip
    v = d.get(key, default)
    if isinstance(v, bool) or not isinstance(v, int | float) or not np.isfinite(v):
        raise GenericFileError(f"{where}: field '{key}': value {v!r} is not a number")
    if positive and v <= 0:
        raise GenericFileError(f"{where}: field '{key}': value {v!r} must be > 0")
    return float(v)


def _vec3(v: Any, where: str, key: str, nonzero: bool = False) -> NDArray[np.float64]:
    ok = isinstance(v, list | tuple) and len(v) == 3
    ok = ok and all(isinstance(x, int | float) and not isinstance(x, bool) for x in v)
    if not ok or not np.all(np.isfinite(np.asarray(v, dtype=float))):
        raise GenericFileError(f"{where}: field '{key}': value {v!r} must be a list of 3 numbers")
    a = np.asarray(v, dtype=np.float64)
    if nonzero and np.linalg.norm(a) == 0:
        raise GenericFileError(f"{where}: field '{key}': value {v!r} must be non-zero")
    return a


def _unknown(d: dict[str, Any], allowed: set[str], where: str, path: str) -> None:
    for k in d:
        if k not in allowed:
            raise GenericFileError(
                f"{where}: field '{path}{k}': unknown key (known: {', '.join(sorted(allowed))})"
            )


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
    wing: dict[str, Any] | None = None
    surfaces: list[dict[str, Any]] = field(default_factory=list)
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
        self._elevon: NDArray[np.float64] | None = None

    def bind(self, rec: Any) -> None:
        """Read the surfaces' logged deflections (``elevon_rad_<channel>``) when present."""
        if not self.surfaces:
            return
        cols = getattr(rec, "columns", {})
        k = max(s["channel"] for s in self.surfaces) + 1
        if all(f"elevon_rad_{i}" in cols for i in range(k)):
            self._elevon = np.stack([cols[f"elevon_rad_{i}"] for i in range(k)], 1)
        else:
            self._elevon = None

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
        if x.shape[1] < self.n_rotors:
            raise GenericFileError(
                f"field 'rotors': the file has {self.n_rotors} rotors but the recording "
                f"{x.shape[1]} rotor inputs"
            )
        return np.asarray(x, dtype=np.float64)

    def deflections(self, rotor: NDArray[np.float64]) -> NDArray[np.float64]:
        """(N, n_surfaces) surface deflections (rad), see the module docstring."""
        N = rotor.shape[0]
        out = np.zeros((N, len(self.surfaces)))
        for j, s in enumerate(self.surfaces):
            ch = s["channel"]
            if self._elevon is not None and self._elevon.shape[0] == N:
                out[:, j] = self._elevon[:, ch]
            elif ch < rotor.shape[1]:
                out[:, j] = s["max_deflection_rad"] * (rotor[:, ch] - s["trim"]) / (1 - s["trim"])
            else:
                raise GenericFileError(
                    f"field 'surfaces[{j}].channel': value {ch} has no logged output "
                    f"(the recording has {rotor.shape[1]}) and no elevon_rad_{ch} column"
                )
        return out

    def components(self, v_W, q_WB, w_B, rotor, wind_W, height_m) -> NDArray[np.float64]:
        N = v_W.shape[0]
        C = np.zeros((N, cm.NC, 6))
        R = quat_to_rotmat(q_WB)
        v_AB_B = np.einsum("nji,nj->ni", R, wind_W - v_W)
        x = np.abs(rotor[:, : self.n_rotors])
        T = self.k_T[None, :] * x**self.exponent  # (N, n)
        x_rot = x * (self.k_T > 0)[None, :]  # outputs with k_N = 0 are not rotors (servos)
        pos_x = x[x > 0]
        x_med = float(np.median(pos_x)) if pos_x.size else 1.0
        lnx = np.log(np.maximum(x, 1e-6) / x_med)
        h = np.maximum(height_m, self.rotor_radius_m)
        gg = (self.rotor_radius_m / (4.0 * h)) ** 2
        ex = np.array([1.0, 0.0, 0.0])
        ey = np.array([0.0, 1.0, 0.0])
        for i in range(self.n_rotors):
            a = self.axis[i]
            r = self.pos[i]
            Fi = T[:, i : i + 1] * a[None, :]
            Mi = np.cross(r, Fi)
            Qi = -self.spin[i] * self.k_m * Fi
            C[:, cm.C_THRUST, :3] += Fi
            C[:, cm.C_THRUST, 3:] += Mi
            C[:, cm.C_TORQUE, 3:] += Qi
            C[:, cm.C_ARM_UNIT, 3:] += Mi
            if i < cm.MAX_ROTORS:
                C[:, cm.C_ROTOR_THRUST_0 + i, :3] = Fi
                C[:, cm.C_ROTOR_THRUST_0 + i, 3:] = Mi + Qi
            L = lnx[:, i : i + 1]
            C[:, cm.C_THRUST_LOG_UNIT, :3] += L * Fi
            C[:, cm.C_THRUST_LOG_UNIT, 3:] += L * (Mi + Qi)
            v_hub = v_AB_B - np.cross(w_B, r)
            v_perp = v_hub - (v_hub @ a)[:, None] * a[None, :]
            Frd = x_rot[:, i : i + 1] * v_perp
            C[:, cm.C_ROTOR_DRAG_UNIT, :3] += Frd
            C[:, cm.C_ROTOR_DRAG_UNIT, 3:] += np.cross(r, Frd)
            for c, e in ((cm.C_ROTOR_DRAG_X_UNIT, ex), (cm.C_ROTOR_DRAG_Y_UNIT, ey)):
                Fe = (Frd @ e)[:, None] * e[None, :]
                C[:, c, :3] += Fe
                C[:, c, 3:] += np.cross(r, Fe)
            C[:, cm.C_FLAP_UNIT, 3:] += x_rot[:, i : i + 1] * np.cross(a[None, :], v_perp)
            Fg = (T[:, i] * gg)[:, None] * a[None, :]
            C[:, cm.C_GROUND_UNIT, :3] += Fg
            C[:, cm.C_GROUND_UNIT, 3:] += np.cross(r, Fg)
        V = np.linalg.norm(v_AB_B, axis=1)
        C[:, cm.C_BODY_DRAG_UNIT, :3] = 0.5 * RHO * V[:, None] * v_AB_B
        q_free = 0.5 * RHO * V**2
        if self.wing is not None:
            self._wing_loads(C, v_AB_B, V, q_free)
        if self.surfaces:
            dfl = self.deflections(rotor)
            for j, s in enumerate(self.surfaces):
                q_eff = q_free.copy()
                wr = s.get("wash_rotor")
                if wr is not None:
                    q_eff = q_eff + T[:, wr] / (np.pi * self.rotor_radius_m**2)
                k = (q_eff * dfl[:, j])[:, None]
                C[:, cm.C_SURFACE, :3] += k * s["force_B_m2_per_rad"][None, :]
                C[:, cm.C_SURFACE, 3:] += k * s["moment_B_m3_per_rad"][None, :]
        return C

    def _wing_loads(self, C, v_AB_B, V, q_free) -> None:
        wg = self.wing
        assert wg is not None
        c_ax, s_ax, n_ax, r = wg["chord_B"], wg["span_B"], wg["normal_B"], wg["position_B_m"]
        u = -v_AB_B  # the body's velocity through the air
        alpha = np.clip(np.arctan2(u @ n_ax, u @ c_ax), -ALPHA_MAX_RAD, ALPHA_MAX_RAD)
        q = q_free * wg["area_m2"]
        i_A = v_AB_B / np.maximum(V, 1e-9)[:, None]
        k_A = np.cross(i_A, s_ax[None, :])
        FL = (q * wg["cl_alpha_per_rad"] * alpha)[:, None] * k_A
        FD = (q * (wg["cd0"] + wg["cd_alpha2"] * alpha**2))[:, None] * i_A
        FS = (q * wg["cl_alpha_per_rad"])[:, None] * k_A
        for c, F in ((cm.C_WING_LIFT, FL), (cm.C_WING_DRAG, FD), (cm.C_LIFT_SLOPE, FS)):
            C[:, c, :3] = F
            C[:, c, 3:] = np.cross(r[None, :], F)

    def weights(self) -> NDArray[np.float64]:
        e = self.effects
        w = np.zeros(cm.NC)
        w[[cm.C_THRUST, cm.C_TORQUE, cm.C_WING_LIFT, cm.C_WING_DRAG, cm.C_SURFACE]] = 1.0
        w[cm.C_THRUST] *= 1.0 + e.get("thrust_coefficient_error", {}).get("delta", 0.0)
        w[cm.C_TORQUE] *= 1.0 + e.get("torque_coefficient_error", {}).get("delta", 0.0)
        w[cm.C_WING_LIFT] *= 1.0 + e.get("wing_lift_error", {}).get("delta", 0.0)
        w[cm.C_WING_DRAG] *= 1.0 + e.get("wing_drag_error", {}).get("delta", 0.0)
        w[cm.C_SURFACE] *= 1.0 + e.get("surface_effectiveness_error", {}).get("delta", 0.0)
        w[cm.C_ROTOR_DRAG_UNIT] = e.get("rotor_drag", {}).get("k_Ns_per_m_rad", 0.0)
        rd = e.get("rotor_drag_per_axis", {})
        w[cm.C_ROTOR_DRAG_X_UNIT] = rd.get("k_x", 0.0)
        w[cm.C_ROTOR_DRAG_Y_UNIT] = rd.get("k_y", 0.0)
        w[cm.C_FLAP_UNIT] = e.get("rotor_flapping_moment", {}).get("k_f", 0.0)
        w[cm.C_ARM_UNIT] = e.get("arm_length_error", {}).get("delta", 0.0)
        w[cm.C_THRUST_LOG_UNIT] = e.get("thrust_exponent_error", {}).get("d_exponent", 0.0)
        rt = e.get("rotor_thrust_error", {})
        for i in range(cm.MAX_ROTORS):
            w[cm.C_ROTOR_THRUST_0 + i] = rt.get(f"delta_{i}", 0.0)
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


def _parse_rotors(d: dict[str, Any], where: str):
    rotors = d.get("rotors")
    if not isinstance(rotors, list) or not rotors:
        raise GenericFileError(f"{where}: field 'rotors': must be a non-empty list")
    pos, axis, spin, k_rotor = [], [], [], []
    for i, r in enumerate(rotors):
        f = f"rotors[{i}]"
        if not isinstance(r, dict):
            raise GenericFileError(f"{where}: field '{f}': must be a mapping")
        _unknown(r, ROTOR_KEYS, where, f + ".")
        if "position_B_m" not in r:
            raise GenericFileError(f"{where}: field '{f}.position_B_m': missing")
        pos.append(_vec3(r["position_B_m"], where, f + ".position_B_m"))
        a = _vec3(r.get("axis_B", [0.0, 0.0, 1.0]), where, f + ".axis_B", nonzero=True)
        axis.append(a / np.linalg.norm(a))
        s = r.get("spin")
        if s not in (1, -1) or isinstance(s, bool):
            raise GenericFileError(f"{where}: field '{f}.spin': value {s!r} must be 1 or -1")
        spin.append(float(s))
        k_rotor.append(None if "k_N" not in r else _num(r, "k_N", f"{where} {f}"))
        if k_rotor[-1] is not None and k_rotor[-1] < 0:
            raise GenericFileError(f"{where}: field '{f}.k_N': value {r['k_N']!r} must be >= 0")
    return pos, axis, spin, k_rotor


def _parse_wing(wing: Any, where: str) -> dict[str, Any] | None:
    if wing is None:
        return None
    if not isinstance(wing, dict):
        raise GenericFileError(f"{where}: field 'wing': must be a mapping")
    _unknown(wing, WING_KEYS, where, "wing.")
    out: dict[str, Any] = {}
    for k in WING_REQUIRED:
        if k not in wing:
            raise GenericFileError(f"{where}: field 'wing.{k}': missing")
        out[k] = _num(wing, k, f"{where} wing", positive=(k == "area_m2"))
    c = _vec3(wing.get("chord_B", [1.0, 0.0, 0.0]), where, "wing.chord_B", nonzero=True)
    s = _vec3(wing.get("span_B", [0.0, 1.0, 0.0]), where, "wing.span_B", nonzero=True)
    c, s = c / np.linalg.norm(c), s / np.linalg.norm(s)
    if abs(float(c @ s)) > 1e-6:
        raise GenericFileError(f"{where}: field 'wing.span_B': must be perpendicular to chord_B")
    out.update(chord_B=c, span_B=s, normal_B=np.cross(c, s),
               position_B_m=_vec3(wing.get("position_B_m", [0.0, 0.0, 0.0]), where,
                                  "wing.position_B_m"))  # fmt: skip
    return out


def _parse_surfaces(surf: Any, where: str, n_rotors: int) -> list[dict[str, Any]]:
    if surf is None:
        return []
    if not isinstance(surf, list):
        raise GenericFileError(f"{where}: field 'surfaces': must be a list")
    out = []
    for j, s in enumerate(surf):
        f = f"surfaces[{j}]"
        if not isinstance(s, dict):
            raise GenericFileError(f"{where}: field '{f}': must be a mapping")
        _unknown(s, SURFACE_KEYS, where, f + ".")
        ch = s.get("channel")
        if isinstance(ch, bool) or not isinstance(ch, int) or ch < 0:
            raise GenericFileError(
                f"{where}: field '{f}.channel': value {ch!r} must be an integer >= 0"
            )
        trim = _num(s, "trim", f"{where} {f}", default=0.5)
        if not 0.0 <= trim < 1.0:
            raise GenericFileError(f"{where}: field '{f}.trim': value {trim!r} must be in [0, 1)")
        wr = s.get("wash_rotor")
        if wr is not None and (isinstance(wr, bool) or not isinstance(wr, int)
                               or not 0 <= wr < n_rotors):  # fmt: skip
            raise GenericFileError(
                f"{where}: field '{f}.wash_rotor': value {wr!r} must be a rotor index "
                f"0..{n_rotors - 1}"
            )
        out.append({
            "channel": ch, "trim": trim, "wash_rotor": wr,
            "max_deflection_rad": _num(s, "max_deflection_rad", f"{where} {f}", True, 0.35),
            "force_B_m2_per_rad": _vec3(s.get("force_B_m2_per_rad", [0, 0, 0]), where,
                                        f + ".force_B_m2_per_rad"),
            "moment_B_m3_per_rad": _vec3(s.get("moment_B_m3_per_rad", [0, 0, 0]), where,
                                         f + ".moment_B_m3_per_rad"),
        })  # fmt: skip
    return out


def _parse_effects(eff: Any, where: str) -> dict[str, dict[str, float]]:
    if eff is None:
        return {}
    if not isinstance(eff, dict):
        raise GenericFileError(f"{where}: field 'effects': must be a mapping")
    known = {k: v[1] for k, v in PLANT_EFFECTS.items() if k != "bent_rotor_axis"}
    known.update(RECORDING_EFFECTS)
    known.update(GENERIC_EFFECTS)
    known["rotor_drag"] = ("k_Ns_per_m_rad",)
    out: dict[str, dict[str, float]] = {}
    for k, v in eff.items():
        if k not in known:
            raise GenericFileError(f"{where}: field 'effects.{k}': unknown effect")
        if not isinstance(v, dict):
            raise GenericFileError(f"{where}: field 'effects.{k}': must be a mapping")
        out[k] = {}
        for n in v:
            if n not in known[k]:
                raise GenericFileError(
                    f"{where}: field 'effects.{k}.{n}': unknown parameter "
                    f"(known: {', '.join(known[k])})"
                )
            out[k][n] = _num(v, n, f"{where} effects.{k}")
    return out


def parse_generic(d: dict[str, Any], where: str) -> GenericNominal:
    """Validate a ``kind: multirotor`` airframe file (module docstring); one line per bad
    key or value, naming its field path."""
    _unknown(d, TOP_KEYS, where, "")
    pos, axis, spin, k_rotor = _parse_rotors(d, where)
    th = d.get("thrust")
    if not isinstance(th, dict):
        raise GenericFileError(f"{where}: field 'thrust': must be a mapping with input and k_N")
    _unknown(th, {"input", "k_N", "exponent", "comment"}, where, "thrust.")
    if th.get("input") not in ("rotor_cmd", "rotor_radps"):
        raise GenericFileError(f"{where}: field 'thrust.input': value {th.get('input')!r} must "
                               "be rotor_cmd or rotor_radps")  # fmt: skip
    J = d.get("J_B_kgm2")
    if not isinstance(J, list) or len(J) != 3:
        raise GenericFileError(f"{where}: field 'J_B_kgm2': value {J!r} must be a list of 3")
    Jv = _vec3(J, where, "J_B_kgm2")
    if np.any(Jv <= 0):
        raise GenericFileError(f"{where}: field 'J_B_kgm2': value {J!r} must be > 0")
    torque = d.get("torque") or {"k_m": 0.0}
    if not isinstance(torque, dict):
        raise GenericFileError(f"{where}: field 'torque': must be a mapping with k_m")
    _unknown(torque, {"k_m", "comment"}, where, "torque.")
    k_default = None
    if any(k is None for k in k_rotor):
        k_default = _num(th, "k_N", where + " thrust", True)
    exponent = _num(th, "exponent", where + " thrust", True, 2.0)
    n = len(spin)
    return GenericNominal(
        name=str(d.get("name", "multirotor")),
        mass_base_kg=_num(d, "mass_kg", where, True),
        J_base=(float(Jv[0]), float(Jv[1]), float(Jv[2])),
        rotor_radius_m=_num(d, "rotor_radius_m", where, True),
        pos=np.array(pos), axis=np.array(axis), spin=np.array(spin),
        thrust_input=th["input"],
        k_T=np.array([k_default if k is None else k for k in k_rotor], dtype=np.float64),
        exponent=exponent,
        k_m=_num(torque, "k_m", where + " torque", default=0.0),
        J_P_kgm2=_num(d, "rotor_inertia_kgm2", where, default=0.0),
        wing=_parse_wing(d.get("wing"), where),
        surfaces=_parse_surfaces(d.get("surfaces"), where, n),
        effects=_parse_effects(d.get("effects"), where),
        source=d,
    )  # fmt: skip
