"""The vehicle's MAVLink parameter set: the twin's tunables, read and written by name.

Two kinds of parameters (names at most 16 characters, MAVLink ``PARAM_VALUE`` ids):

- **writable** ones take effect on what the MAVLink vehicle does next: the airframe and
  options of the next flight (or farm) it starts (``TWIN_AIRFRAME``, ``TWIN_WIND``,
  ``TWIN_SPEED_FAC``, ``TWIN_SEED``, ``TWIN_NOISE``, ``TWIN_ALLOC``), the defaults the
  mission converter fills in where a MAVLink plan says nothing (cruise speed, climb and
  descent rates, acceleration, hover time at each stop), what a turbine-inspection plan
  becomes (``MIS_FARM_VEH`` vehicles: 1 one flight, 2..8 a ``farm_inspection`` fleet;
  ``MIS_TURB_SURF`` the surfaces to inspect), and the height and hover time of a live
  NAV_TAKEOFF command. Out-of-range values are refused.
- **read-only** ones publish the controller gains of seed 000 Section 3
  (:data:`sim.annular.params.DEFAULT_GAINS`) and the flight envelope of the selected
  airframe, so a ground station sees the real numbers. A ``PARAM_SET`` on them is
  answered with the unchanged value (the MAVLink way of saying "not taken").

All values are sent as ``MAV_PARAM_TYPE_REAL32``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Final

from missions.farm_schema import FarmInspectionMission
from missions.scenarios import scenario_names
from missions.schema import INSPECTION_SURFACES
from sim import airframes
from sim.airframes import Airframe
from sim.annular.params import DEFAULT_GAINS

AIRFRAMES: Final = tuple(dict.fromkeys(("white", "blue", *airframes.airframe_names())))
"""Airframes the MAVLink vehicle can fly, indexed by ``TWIN_AIRFRAME`` (0 white, 1 blue,
then the other registered airframes by name: 2 delta)."""
ALLOCATIONS: Final = ("algorithm1", "hover")
"""Allocations, indexed by ``TWIN_ALLOC``."""
WINDS: Final = tuple(dict.fromkeys(("calm", *scenario_names())))
"""Wind scenarios, indexed by ``TWIN_WIND`` (0 calm, then ``missions/scenarios/`` by name)."""
ALL_SURFACES: Final = (1 << len(INSPECTION_SURFACES)) - 1
"""``MIS_TURB_SURF`` of every surface: bit i is :data:`missions.schema.INSPECTION_SURFACES`
[i] (1 leading edge, 2 trailing edge, 4 pressure side, 8 suction side, 16 tower)."""
FARM_MAX_VEHICLES: Final = int(
    next(c.le for c in FarmInspectionMission.model_fields["vehicles"].metadata if hasattr(c, "le"))
)
"""Largest ``MIS_FARM_VEH``: the ``farm_inspection`` schema's ``vehicles`` bound (8)."""


@functools.cache
def airframe_of(name: str) -> Airframe:
    """The airframe named ``name`` (:mod:`sim.airframes`), built once: building its
    parameters costs ~80 ms."""
    return airframes.get_airframe(name)


@dataclass
class Param:
    """One parameter: value, bounds, whether a ground station may change it."""

    name: str
    value: float
    lo: float
    hi: float
    writable: bool
    integer: bool = False
    doc: str = ""


class ParamSet:
    """Ordered parameter table of one vehicle.

    Parameters
    ----------
    airframe : str
        Initial airframe (one of :data:`AIRFRAMES`).
    speed_factor : float
        Initial speed factor of flights started over MAVLink.
    """

    def __init__(self, airframe: str = "white", speed_factor: float = 1.0) -> None:
        idx = AIRFRAMES.index(airframe) if airframe in AIRFRAMES else 0
        g = DEFAULT_GAINS
        rows = [
            Param(
                "TWIN_AIRFRAME",
                idx,
                0,
                len(AIRFRAMES) - 1,
                True,
                True,
                "airframe of the next flight: "
                + ", ".join(f"{i} {n}" for i, n in enumerate(AIRFRAMES)),
            ),
            Param(
                "TWIN_SPEED_FAC",
                speed_factor,
                0.1,
                10.0,
                True,
                False,
                "sim seconds per wall second of the next flight",
            ),
            Param(
                "TWIN_WIND",
                0,
                0,
                len(WINDS) - 1,
                True,
                True,
                "wind of the next flight or farm: "
                + ", ".join(f"{i} {n}" for i, n in enumerate(WINDS)),
            ),
            Param("TWIN_SEED", 0, 0, 2**24, True, True, "scenario seed of the next flight"),
            Param("TWIN_NOISE", 1, 0, 1, True, True, "aeroelastic noise (17)-(18) on/off"),
            Param(
                "TWIN_ALLOC",
                0,
                0,
                len(ALLOCATIONS) - 1,
                True,
                True,
                "allocation: 0 Algorithm 1, 1 hover allocation (61)",
            ),
            Param(
                "MIS_CRUISE_MPS",
                5.0,
                0.5,
                30.0,
                True,
                False,
                "speed of legs without DO_CHANGE_SPEED, m/s",
            ),
            Param("MIS_CLIMB_MPS", 2.0, 0.1, 10.0, True, False, "take-off climb rate, m/s"),
            Param("MIS_DESC_MPS", 1.0, 0.1, 10.0, True, False, "landing descent rate, m/s"),
            Param("MIS_ACC_MPS2", 3.0, 0.1, 20.0, True, False, "path acceleration limit, m/s^2"),
            Param(
                "MIS_HOLD_S",
                1.0,
                0.0,
                3600.0,
                True,
                False,
                "hover at each stop when the item's hold time is 0, s",
            ),
            Param("MIS_JERK_S", 1.0, 0.05, 60.0, True, False, "jerk pulse T_j of (70), s"),
            Param(
                "MIS_FARM_VEH",
                1,
                1,
                FARM_MAX_VEHICLES,
                True,
                True,
                "vehicles of the next turbine-inspection plan: 1 one flight, 2.. a farm",
            ),
            Param(
                "MIS_TURB_SURF",
                ALL_SURFACES,
                1,
                ALL_SURFACES,
                True,
                True,
                "surfaces of the next turbine-inspection plan (bits): 1 leading edge, "
                "2 trailing edge, 4 pressure side, 8 suction side, 16 tower",
            ),
            Param("MIS_TKO_ALT", 5.0, 0.5, 120.0, True, False, "NAV_TAKEOFF height if unset, m"),
            Param(
                "MIS_TKO_HOVER_S",
                300.0,
                1.0,
                3000.0,
                True,
                False,
                "after a NAV_TAKEOFF command: hover this long, then land, s",
            ),
            Param("POS_K_P", g.k_pp, g.k_pp, g.k_pp, False, doc="(36) P gain, 1/s^2"),
            Param("POS_K_I", g.k_pi, g.k_pi, g.k_pi, False, doc="(36) I gain, 1/s^3"),
            Param("POS_K_D", g.k_pd, g.k_pd, g.k_pd, False, doc="(36) D gain, 1/s"),
            Param("ATT_K_TILT", g.k_p_tilt, g.k_p_tilt, g.k_p_tilt, False, doc="(48) N m"),
            Param("ATT_K_TWIST", g.k_p_psi, g.k_p_psi, g.k_p_psi, False, doc="(48) N m"),
            *(
                Param(f"ATT_K_D_{ax}", v, v, v, False, doc="(48) K_D, N m s")
                for ax, v in zip("XYZ", g.K_D_Nms, strict=True)
            ),
            Param("MOT_K_P", g.k_p_omega, g.k_p_omega, g.k_p_omega, False, doc="(69) V s/rad"),
            Param("MOT_K_I", g.k_i_omega, g.k_i_omega, g.k_i_omega, False, doc="(69) V/rad"),
            Param("CTL_RATE_HZ", g.control_rate_hz, 0, 1e4, False, doc="controller rate"),
        ]
        self._rows: dict[str, Param] = {p.name: p for p in rows}
        self._add_envelope()

    def _add_envelope(self) -> None:
        p = airframe_of(self.airframe).params
        env = p.envelope
        for name, v in (
            ("ENV_SPD_MAX", env.max_speed_mps),
            ("ENV_ACC_MAX", env.max_accel_mps2),
            ("ENV_CLIMB_MAX", env.max_climb_rate_mps),
            ("ENV_ALT_MAX", env.max_altitude_m),
            ("ENV_REST_H", env.rest_height_m),
            ("AIR_MASS_KG", float(p.mass_kg)),
        ):
            self._rows[name] = Param(name, float(v), float(v), float(v), False)

    # ------------------------------------------------------------------ access
    @property
    def names(self) -> list[str]:
        return list(self._rows)

    def __len__(self) -> int:
        return len(self._rows)

    def index(self, name: str) -> int:
        return self.names.index(name)

    def get(self, name: str) -> Param | None:
        return self._rows.get(name)

    def by_index(self, i: int) -> Param | None:
        names = self.names
        return self._rows[names[i]] if 0 <= i < len(names) else None

    def set(self, name: str, value: float) -> bool:
        """Set a writable parameter; returns whether the value was taken."""
        p = self._rows.get(name)
        if p is None or not p.writable or not math.isfinite(value):
            return False
        if p.integer:
            if value != round(value):
                return False
            value = float(round(value))
        if not p.lo <= value <= p.hi:
            return False
        p.value = float(value)
        if name == "TWIN_AIRFRAME":
            self._add_envelope()
        return True

    def value(self, name: str) -> float:
        return self._rows[name].value

    # ------------------------------------------------------------------ typed views
    @property
    def airframe(self) -> str:
        return AIRFRAMES[int(self._rows["TWIN_AIRFRAME"].value)]

    @property
    def allocation(self) -> str:
        return ALLOCATIONS[int(self._rows["TWIN_ALLOC"].value)]

    @property
    def wind_scenario(self) -> str:
        return WINDS[int(self._rows["TWIN_WIND"].value)]

    @property
    def farm_vehicles(self) -> int:
        """``MIS_FARM_VEH``: 1 flies a turbine-inspection plan as one flight, 2.. as a farm."""
        return int(self._rows["MIS_FARM_VEH"].value)

    @property
    def surfaces(self) -> tuple[str, ...]:
        """``MIS_TURB_SURF`` as surface names, in :data:`INSPECTION_SURFACES` order."""
        bits = int(self._rows["MIS_TURB_SURF"].value)
        return tuple(s for i, s in enumerate(INSPECTION_SURFACES) if bits >> i & 1)
