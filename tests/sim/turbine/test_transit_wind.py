"""Turbine transits timed in the forecast mean wind (issue 20: every `turbine-kaimal` flight
of the annular wing lost the return transit, 17.8 m/s of air needed at 10.8 m/s over the
ground into a 7 m/s headwind, beyond the 14.4 m/s cruise limit of docs/envelope.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.turbine.planner import PlanError, transit_ground_speed_mps


def test_transit_ground_speed_by_hand() -> None:
    # straight into a 6.8 m/s headwind with 10.8 m/s of air allowed: 10.8 - 6.8 = 4 m/s
    assert transit_ground_speed_mps(np.array([-1.0, 0.0]), 10.8, (6.8, 0.0), 10.8) == (
        pytest.approx(4.0)
    )
    # 6 m/s straight across, 10 m/s of air: the ground speed is the other leg of the
    # triangle, sqrt(10^2 - 6^2) = 8 m/s
    assert transit_ground_speed_mps(np.array([1.0, 0.0]), 10.0, (0.0, 6.0), 10.0) == (
        pytest.approx(8.0)
    )
    # downwind: the planned speed (the air is slower than the limit)
    assert transit_ground_speed_mps(np.array([1.0, 0.0]), 10.8, (6.8, 0.0), 10.8) == 10.8
    # still air: the planned speed
    assert transit_ground_speed_mps(np.array([0.6, 0.8]), 10.8, (0.0, 0.0), 10.8) == 10.8
    with pytest.raises(PlanError, match="forecast wind"):
        transit_ground_speed_mps(np.array([1.0, 0.0]), 10.0, (0.0, 11.0), 10.0)


def test_turbine_plan_in_kaimal_keeps_the_transit_airspeed() -> None:
    from missions.scenarios import load_scenario
    from missions.schema import load_mission
    from sim import airframes
    from sim.airframes.annular import transit_wind_W_mps

    m = load_mission("missions/turbine_inspection.json")
    af = airframes.get_airframe("white")
    wind = load_scenario("turbine-kaimal")
    w = np.array(transit_wind_W_mps(wind, m.altitude_m))
    # power law 0.2 from 8 m/s at 90 m, toward +x: 8 (40/90)^0.2 at the 40 m transits
    assert w == pytest.approx([8.0 * (40.0 / 90.0) ** 0.2, 0.0])
    plan = af.plan(m, wind)
    ins = plan.inspection
    t = ins.reference.t_s
    transit = ins.kinds(t) == "transit"
    v = ins.reference.v_W_mps[transit][:, :2]
    air = np.linalg.norm(v - w, axis=1)
    assert air.max() <= 0.9 * af.envelope.max_speed_mps + 1e-6  # the still-air 10.8 m/s
    # the calm plan flies the same legs at 10.8 m/s of ground speed, so faster somewhere
    calm = af.plan(m, None).inspection
    tc = calm.reference.t_s
    vc = calm.reference.v_W_mps[calm.kinds(tc) == "transit"][:, :2]
    assert np.linalg.norm(vc - w, axis=1).max() > 14.4  # beyond the cruise limit
    assert math.isclose(np.linalg.norm(vc, axis=1).max(), 10.8, rel_tol=1e-3)
