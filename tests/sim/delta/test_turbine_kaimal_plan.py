"""The delta's turbine-inspection plan in ``turbine-kaimal``'s forecast (issue 20): the wing
keeps its span along the mean air through all its hover work, the camera's pan gimbal aims.

The hover's strong direction is edge-on (docs/delta-model.md "Wind"): with the air along
the span the wing's normal force, and with it the elevon moment that balances it, vanishes.
Before the pan gimbal the belly carried the camera and faced the tower across the 6.8-8 m/s
mean wind, and the plan's own elevon feedforward reached 28.4 deg of the 30 deg limit on the
tower scans and 29.9 deg on the blade passes (10/10 crashes in the campaign).

GIVEN missions/turbine_inspection.json planned for the delta in turbine-kaimal's mean wind
WHEN the plan's reference rows are read
THEN on every row of the hover work the mean air the vehicle meets, ``w - v_ref`` (NED),
     has almost no component along the belly normal z_B, also in the imaging work (in the
     turns at most the wind shear between two altitudes); every imaging
     activity commands a camera azimuth; and the elevon feedforward stays under half the
     deflection, so the plan carries no authority note (sim/delta/authority.py).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from missions.scenarios.schema import load_scenario
from missions.schema import load_mission
from sim import airframes
from sim.delta import closed_loop as cl
from sim.delta.turbine import wind_NED
from sim.turbine.planner import IMAGING_KINDS
from sim.wind.build import mean_parameters


@pytest.mark.slow
def test_the_kaimal_plan_flies_its_hover_work_edge_on_with_the_elevons_free() -> None:
    wind = load_scenario("turbine-kaimal")
    af = airframes.get_airframe("delta")
    fp = af.plan(load_mission("missions/turbine_inspection.json"), wind)
    ref, t = fp.native.ref, fp.native.t_s
    kinds = fp.inspection.kinds(t)
    # the hover work: all but the wing-borne legs and the time on the ground
    hover = ~np.isin(kinds, ("transit", "ground", "landed"))
    w = wind_NED(mean_parameters(wind), ref[:, cl.R_P : cl.R_P + 3])
    assert w is not None
    air = w - ref[:, cl.R_V : cl.R_V + 3]
    z_B = ref[:, cl.R_RBO : cl.R_RBO + 9].reshape(-1, 3, 3)[:, :, 2]  # belly normal, NED
    normal = np.abs(np.einsum("ni,ni->n", air, z_B))
    speed = np.linalg.norm(air[:, :2], axis=1)
    assert float(np.percentile(speed[hover], 50)) > 5.0  # the air is there: 6.8-8 m/s
    # edge-on: the normal component is a small part of it (face-on it would be all of it),
    # except in the turns (kind "aim"): those in the air mass after a flare drift with the
    # wind of the transit altitude (40 m) while the flare's top is higher, where the power
    # law's mean wind is up to ~0.8 m/s stronger, and the belly sweeps through it
    turns = kinds == "aim"
    assert float(normal[hover & ~turns].max()) < 0.5
    assert float(normal[hover & turns].max()) < 1.0
    imaging = np.isin(kinds, IMAGING_KINDS) & hover
    assert imaging.sum() > 0.2 * hover.sum()
    assert float(normal[imaging].max()) < 0.5
    for a in fp.inspection.activities:
        if a.kind in IMAGING_KINDS:
            assert math.isfinite(a.azimuth_rad), a.label
    # the elevons: the feedforward needs at most a fifth of the 30 deg
    ff = np.abs(ref[:, cl.R_UFF : cl.R_UFF + 2]).max()
    assert ff < 0.2 * af.params.elevon_max_rad
    assert not any("elevon feedforward" in n for n in fp.notes)
