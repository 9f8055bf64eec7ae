"""Nominal loads of the delta wing (seed 001) for recorded states and inputs.

The recording is in the twin's frames (ENU world, FLU body, :mod:`sim.delta.simulate`); the
loads are the compiled listing-A.2 loads :func:`sim.delta.model.loads` evaluated in the
thesis frames (NED, FRD) at the recorded attitude, air velocity (recorded wind, if any),
body rates, elevon deflections and propeller commands ``w = rotor_radps / k_omega``,
minus gravity, and returned in FLU. Named components (:mod:`sim.diagnosis.components`):

- ``thrust``: ``d loads / d C_prop`` at the nominal ``C_prop`` (the thrust (2.46) with what it
  drives: the slipstream (2.52)-(2.57) over the elevons), per unit relative change;
- ``wing_lift`` / ``wing_drag``: loads minus the loads with the lift constants ``c1, c2`` /
  the drag slope ``C_D_alpha`` set to zero (both enter linearly);
- ``wing_moment_unit``: the pitching moment per unit ``C_m_alpha`` (loads minus loads with
  ``C_m_alpha = 0``, over ``C_m_alpha``);
- ``drag_torque``: the propeller torque (2.48) (loads minus loads with ``k_T_p = 0``);
- ``other``: everything else of the nominal loads (side force, damping and control
  derivatives), and the product-of-inertia terms ``-(J_xz dw/dt + w x J_xz w)`` that the
  implied moment (diagonal J, :mod:`sim.diagnosis.signals`) leaves out.

Nominal prediction = ``other + thrust + wing_lift + wing_drag + drag_torque +
C_m_alpha wing_moment_unit``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sim.delta.model import loads, pack
from sim.delta.params import DeltaParams
from sim.diagnosis import components as cm
from sim.diagnosis.signals import derivative
from sim.jit import kernel
from sim.rotations import quat_to_rotmat

_P = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # ENU <-> NED
_D = np.array([1.0, -1.0, -1.0])  # FLU <-> FRD
EPS_THRUST = 1e-4


@kernel
def _loads_series(M, R_ob, va_b, w_b, u, out) -> None:
    """Aerodynamic + propulsive loads (gravity removed), FRD, per sample: out (N, 6)."""
    for k in range(R_ob.shape[0]):
        R = (R_ob[k, 0], R_ob[k, 1], R_ob[k, 2], R_ob[k, 3], R_ob[k, 4], R_ob[k, 5],
             R_ob[k, 6], R_ob[k, 7], R_ob[k, 8])  # fmt: skip
        F, tau, _aux = loads(M, R, (va_b[k, 0], va_b[k, 1], va_b[k, 2]),
                             (w_b[k, 0], w_b[k, 1], w_b[k, 2]),
                             (u[k, 0], u[k, 1], u[k, 2], u[k, 3]))  # fmt: skip
        mg = M.m * M.g
        out[k, 0] = F[0] - R[2] * mg
        out[k, 1] = F[1] - R[5] * mg
        out[k, 2] = F[2] - R[8] * mg
        out[k, 3] = tau[0]
        out[k, 4] = tau[1]
        out[k, 5] = tau[2]


@dataclass
class DeltaNominal:
    """The delta wing as a diagnosis model (see module docstring)."""

    params: DeltaParams = field(default_factory=DeltaParams)
    name: str = "delta"

    def __post_init__(self) -> None:
        p = self.params
        self.M = pack(p)
        self.mass_kg = p.mass_kg
        self.J_B_kgm2: tuple[float, ...] = (p.Ixx_kgm2, p.Iyy_kgm2, p.Izz_kgm2)
        self.J_P_kgm2 = 0.0  # the thesis model has no rotor inertia
        self.spin = np.array([1.0, -1.0])
        self.g_mps2 = p.g_mps2
        self.n_rotors = 2
        self.has_wing = True
        self.has_hforce = False
        self.rotor_radius_m = float(np.sqrt(p.S_prop_m2 / np.pi))
        self.rest_height_m = p.rest_height_m
        self.com_offset_m = np.zeros(3)
        self._elevon: NDArray[np.float64] | None = None
        self._dw: NDArray[np.float64] | None = None

    def bind(self, rec: Any) -> None:
        """Read the inputs beyond the contract's rotor columns: elevons, and dw/dt for the
        product-of-inertia terms."""
        if "elevon_rad_0" not in rec.columns or "elevon_rad_1" not in rec.columns:
            raise ValueError(
                f"field 'elevon_rad_0': missing in {rec.source}; the delta wing's model needs "
                "elevon_rad_0 (left) and elevon_rad_1 (right)"
            )
        self._elevon = np.stack([rec.columns["elevon_rad_0"], rec.columns["elevon_rad_1"]], 1)
        dt = float(np.median(np.diff(rec.t_s)))
        self._dw = derivative(rec.vec("w_B_radps"), dt)

    def rotor_from_input(self, x, group: str, v_air_B, dt_s: float):
        """Propeller input: the recorded rotor speeds ``k_omega w`` (rad/s) or commands."""
        if group == "rotor_cmd":
            return np.asarray(x, dtype=np.float64) * self.params.k_omega_radps
        return np.asarray(x, dtype=np.float64)

    def _series(self, M, R_ob, va_b, w_frd, u) -> NDArray[np.float64]:
        out = np.empty((R_ob.shape[0], 6))
        _loads_series(M, R_ob, va_b, w_frd, u, out)
        return out

    def components(self, v_W, q_WB, w_B, rotor, wind_W, height_m) -> NDArray[np.float64]:
        if self._elevon is None or self._dw is None:
            raise ValueError("DeltaNominal.components: call bind(recording) first")
        N = v_W.shape[0]
        R_enu_flu = quat_to_rotmat(q_WB)
        R_ned_frd = np.einsum("ij,njk,k->nik", _P, R_enu_flu, _D)
        R_ob = np.ascontiguousarray(np.transpose(R_ned_frd, (0, 2, 1)).reshape(N, 9))
        v_rel_ned = (v_W - wind_W) @ _P.T
        va_b = np.ascontiguousarray(np.einsum("nji,nj->ni", R_ned_frd, v_rel_ned))
        w_frd = np.ascontiguousarray(w_B * _D)
        u = np.ascontiguousarray(
            np.concatenate([self._elevon, np.asarray(rotor) / self.params.k_omega_radps], 1)
        )
        M = self.M
        tot = self._series(M, R_ob, va_b, w_frd, u)
        thr = (self._series(M._replace(C_prop=M.C_prop * (1 + EPS_THRUST)), R_ob, va_b, w_frd, u)
               - tot) / EPS_THRUST  # fmt: skip
        lift = tot - self._series(M._replace(c1=0.0, c2=0.0), R_ob, va_b, w_frd, u)
        drag = tot - self._series(M._replace(C_D_alpha=0.0), R_ob, va_b, w_frd, u)
        mom = (tot - self._series(M._replace(C_m_alpha=0.0), R_ob, va_b, w_frd, u)) / M.C_m_alpha
        torq = tot - self._series(M._replace(k_T_p=0.0), R_ob, va_b, w_frd, u)
        C = np.zeros((N, cm.NC, 6))
        D6 = np.concatenate([_D, _D])
        C[:, cm.C_THRUST] = thr * D6
        C[:, cm.C_WING_LIFT] = lift * D6
        C[:, cm.C_WING_DRAG] = drag * D6
        C[:, cm.C_WING_MOMENT_UNIT] = mom * D6
        C[:, cm.C_TORQUE] = torq * D6
        other = tot - thr - lift - drag - M.C_m_alpha * mom - torq
        C[:, cm.C_OTHER] = other * D6
        # product of inertia (FLU: J_xz' = +I_xz of the FRD tensor [[Ixx,0,-Ixz],...])
        Jo = np.zeros((3, 3))
        Jo[0, 2] = Jo[2, 0] = self.params.Ixz_kgm2
        dw = self._dw[:N]
        C[:, cm.C_OTHER, 3:] -= dw @ Jo.T + np.cross(w_B, w_B @ Jo.T)
        V = np.linalg.norm(va_b, axis=1)
        v_flu = va_b * _D  # body velocity relative to the air; the air relative to the body:
        C[:, cm.C_BODY_DRAG_UNIT, :3] = -0.5 * self.params.rho_kgpm3 * V[:, None] * v_flu
        return C

    def weights(self) -> NDArray[np.float64]:
        w = np.zeros(cm.NC)
        w[[cm.C_THRUST, cm.C_WING_LIFT, cm.C_WING_DRAG, cm.C_TORQUE, cm.C_OTHER]] = 1.0
        w[cm.C_WING_MOMENT_UNIT] = self.M.C_m_alpha
        return w
