"""The farm planner on the fast 2 x 2 tower-only farm, its refusals and the energy estimate."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from missions.errors import MissionError
from missions.farm_plan import plan_farm_mission
from missions.farm_schema import load_farm_mission
from sim.trajectory.reference import PHASE_HOVER, hold, sample_segments
from sim.turbine.farm_planner import PowerCurve, package_costs, reference_energy_Wh

ROOT = Path(__file__).resolve().parents[3]
FAST = ROOT / "missions" / "farm_inspection_fast.json"


def test_energy_of_a_hover_is_power_times_time() -> None:
    # 100 s of hover at P(0) = 80 W: 80 * 100 / 3600 Wh
    ref = sample_segments([hold((0.0, 0.0, 10.0), 100.0, PHASE_HOVER, 0.0)], 500.0)
    curve = PowerCurve((0.0, 10.0), (80.0, 120.0))
    assert reference_energy_Wh(ref, curve) == pytest.approx(80.0 * 100.0 / 3600.0, rel=1e-3)
    assert float(curve(np.array([5.0]))[0]) == pytest.approx(100.0)  # linear between the points


def test_fast_farm_one_turbine_each_every_package_once_within_the_pack() -> None:
    m = load_farm_mission(FAST)
    plan = plan_farm_mission(m, "white")
    # two identical turbines, two vehicles: one each (doing both alone takes longer)
    assert sorted(v.turbines for v in plan.vehicles) == [(0,), (1,)]
    done = sorted(p for v in plan.vehicles for s in v.sorties for p in s.packages)
    assert done == [(0, "tower"), (1, "tower")]
    usable = m.pack_Wh * (1 - m.energy_reserve_fraction)
    for i, v in enumerate(plan.vehicles):
        assert v.layer_altitude_m == pytest.approx(m.altitude_m + i * m.transit_layer_step_m)
        for s in v.sorties:
            assert s.energy_Wh <= usable
            assert s.plan.proved_clearance_m >= m.standoff_m - m.clearance_margin_m
            # the sortie climbs to its own layer (the highest point of a tower scan aside)
            assert s.plan.settings.altitude_m == pytest.approx(v.layer_altitude_m)
    assert plan.separation.min_m >= m.min_separation_m + m.separation_margin_m
    assert plan.makespan_s < plan.single_vehicle_time_s
    costs = package_costs(plan.vehicles[0].sorties[0].plan, PowerCurve((0.0,), (80.0,)))
    total = plan.vehicles[0].sorties[0].duration_s
    # every block counted once (up to the 500 Hz sampling of each block end)
    assert sum(c.time_s for c in costs.values()) == pytest.approx(total, abs=0.01)


def test_a_package_over_the_pack_is_refused_naming_pack_wh() -> None:
    m = load_farm_mission(FAST).model_copy(update={"pack_Wh": 5.0})
    with pytest.raises(MissionError, match="'pack_Wh'"):
        plan_farm_mission(m, "white")


def test_a_layer_above_the_ceiling_is_refused_naming_the_step() -> None:
    # 40 m + 1 x 100 m = 140 m > the white wing's 120 m ceiling
    m = load_farm_mission(FAST).model_copy(update={"transit_layer_step_m": 100.0})
    with pytest.raises(MissionError, match="'transit_layer_step_m'"):
        plan_farm_mission(m, "white")


def test_the_delta_wing_has_no_power_model_for_the_planner() -> None:
    with pytest.raises(MissionError, match="'airframe'"):
        plan_farm_mission(load_farm_mission(FAST), "delta")


_REFERENCE_SHA256 = """
import hashlib, sys
import numpy as np
from missions.schema import load_mission
from missions.turbine_plan import plan_mission
from sim.airframes import get_airframe
r = plan_mission(load_mission(sys.argv[1]), get_airframe("white").envelope).reference
h = hashlib.sha256()
for a in (r.p_W_m, r.v_W_mps, r.a_W_mps2, r.psi_rad, r.phase):
    h.update(np.ascontiguousarray(a).tobytes())
print(h.hexdigest())
"""


def test_shipped_single_vehicle_reference_unchanged_by_the_sortie_refactor() -> None:
    # sha256 of the shipped turbine_inspection reference computed on main before
    # plan_inspection became the all-packages case of plan_sortie. Bit-identity is promised
    # on one machine only (docs/recording-format.md "Determinism": numpy's dispatched SIMD
    # sin/cos round differently on an AVX-512 host), so the pin is taken in the portable
    # configuration of scripts/alt_numerics_env.py (no dispatched SIMD, generic-CPU numba),
    # in a subprocess: the same digest on every x86-64 host.
    import subprocess
    import sys

    from tests.alt_numerics import alt_numerics_env

    env = {**os.environ, **alt_numerics_env()}
    mission = str(ROOT / "missions" / "turbine_inspection.json")
    out = subprocess.run(
        [sys.executable, "-c", _REFERENCE_SHA256, mission],
        env=env, capture_output=True, text=True, check=True, cwd=ROOT,
    )  # fmt: skip
    assert out.stdout.strip() == "b38001677566fc887e52109763ad425113a65afd680026d29a92217f6ed1535c"
