"""Nominal models the diagnosis compares a recording with.

:class:`AnnularNominal` wraps the twin's own compiled annular-wing loads
(:mod:`sim.diagnosis.nominal_annular`) for ``white``/``blue`` or an override / correction
file (its plant effects become part of the nominal model, so a corrected model can be
diagnosed again). User vehicles are :class:`sim.diagnosis.nominal_generic.GenericNominal`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from sim.annular.model import pack
from sim.diagnosis.components import (
    C_BODY_DRAG_UNIT,
    C_GROUND_UNIT,
    C_ROTOR_DRAG_UNIT,
    C_SLIPSTREAM_UNIT,
    nominal_weights,
)
from sim.diagnosis.nominal_annular import compute_components
from sim.effects.layout import (
    FX_BODY_DRAG,
    FX_CP,
    FX_DRAG,
    FX_GROUND,
    FX_HFORCE,
    FX_LIFT,
    FX_MOTOR_LAG,
    FX_PITCH,
    FX_ROLL,
    FX_ROTOR_DRAG,
    FX_SLIP,
    FX_THRUST,
    FX_TORQUE,
    NFX,
)
from sim.effects.override import AirframeSpec


class NominalModel(Protocol):
    name: str
    mass_kg: float
    J_B_kgm2: tuple[float, ...]
    J_P_kgm2: float
    spin: NDArray[np.float64]
    g_mps2: float
    n_rotors: int
    has_wing: bool
    has_hforce: bool
    rotor_radius_m: float

    def components(self, v_W, q_WB, w_B, rotor, wind_W, height_m) -> NDArray[np.float64]: ...

    def weights(self) -> NDArray[np.float64]: ...

    def rotor_from_input(
        self, x: NDArray[np.float64], group: str, v_air_B: NDArray[np.float64], dt_s: float
    ) -> NDArray[np.float64]: ...


@dataclass
class AnnularNominal:
    spec: AirframeSpec

    J_B_kgm2: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        p = self.spec.params
        fx = self.spec.fx()
        self.name = self.spec.name
        self.M = pack(p)
        self.fx = np.zeros(NFX) if fx is None else fx
        d_mass = self.fx[0]
        dJ = self.fx[1:4]
        self.mass_kg = p.mass_kg * (1.0 + d_mass)
        self.J_B_kgm2 = tuple(float(j * (1.0 + d)) for j, d in zip(p.J_B_kgm2, dJ, strict=True))
        self.J_P_kgm2 = p.J_P_kgm2
        self.spin = np.asarray(p.rotor_spin, dtype=np.float64)
        self.g_mps2 = p.g_mps2
        self.n_rotors = p.n_rotors
        self.has_wing = True
        self.has_hforce = p.rotor.c_PH_mu != 0.0
        self.rotor_radius_m = p.rotor_radius_m
        self.com_offset_m = self.fx[14:17].copy()
        self.rest_height_m = p.rest_height_m
        self.battery_V_nominal = p.battery_V
        self.maps_duty_to_speed = True
        from sim.annular.params import DEFAULT_GAINS

        self._k_p = DEFAULT_GAINS.k_p_omega
        self._k_i = DEFAULT_GAINS.k_i_omega

    def rotor_from_input(self, x, group: str, v_air_B, dt_s: float):
        """Rotor speeds of the nominal motor and speed loop for logged commands
        (:mod:`sim.diagnosis.rotor_input`); a corrected model's ``motor_lag`` is applied
        as a first-order lag on top."""
        from sim.diagnosis.rotor_input import nominal_speeds

        om = nominal_speeds(self.M, self._k_p, self._k_i, x, group, v_air_B, dt_s)
        tau = self.fx[FX_MOTOR_LAG]
        if group != "rotor_radps" and tau > 0.0:
            from scipy.signal import lfilter

            a = 1.0 - np.exp(-dt_s / tau)
            om = lfilter([a], [1.0, a - 1.0], om - om[0], axis=0) + om[0]
        return om

    def components(self, v_W, q_WB, w_B, rotor, wind_W, height_m):
        return compute_components(self.M, v_W, q_WB, w_B, rotor, wind_W, height_m)

    def weights(self) -> NDArray[np.float64]:
        """Nominal weights, including the file's own plant effects (a corrected model)."""
        w = nominal_weights(self.M.cp_a)
        fx = self.fx
        w[0] *= 1.0 + fx[FX_DRAG]
        w[1] *= 1.0 + fx[FX_LIFT]
        w[2] += fx[FX_CP]
        w[3] *= 1.0 + fx[FX_THRUST]
        w[4] *= 1.0 + fx[FX_HFORCE]
        w[5] *= 1.0 + fx[FX_ROLL]
        w[6] *= 1.0 + fx[FX_PITCH]
        w[7] *= 1.0 + fx[FX_TORQUE]
        w[C_ROTOR_DRAG_UNIT] = fx[FX_ROTOR_DRAG]
        w[C_BODY_DRAG_UNIT] = fx[FX_BODY_DRAG]
        w[C_GROUND_UNIT] = fx[FX_GROUND] * (1.0 + fx[FX_THRUST])
        w[C_SLIPSTREAM_UNIT] = fx[FX_SLIP]
        return w


def load_model(name_or_file: str) -> tuple[NominalModel, AirframeSpec | None]:
    """A built-in airframe, an override/correction file (annular) or a ``kind: multirotor``
    file; returns the model and, for annular airframes, the spec (for corrections/re-flights)."""
    import json
    from pathlib import Path

    import yaml

    from sim.airframes import airframe_names, get_airframe
    from sim.effects.override import load_airframe

    if name_or_file in airframe_names():
        model: NominalModel
        model, spec = get_airframe(name_or_file).diagnosis_model()
        return model, spec
    p = Path(name_or_file)
    if p.exists():
        d = (
            json.loads(p.read_text())
            if p.suffix.lower() == ".json"
            else yaml.safe_load(p.read_text())
        )
        if isinstance(d, dict) and d.get("kind") == "multirotor":
            from sim.diagnosis.nominal_generic import parse_generic

            if d.get("format") != "twin-airframe":
                raise ValueError(
                    f"{p}: field 'format': value {d.get('format')!r}, expected 'twin-airframe'"
                )
            return parse_generic(d, str(p)), None
    spec = load_airframe(name_or_file)
    return AnnularNominal(spec), spec
