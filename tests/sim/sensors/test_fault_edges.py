"""A sensor fault's edges on the control grid (the table of sim/sensors/params.py and
sim/sensors/kernels.py ``active_fault``): ``start_s <= t < start_s + duration_s`` decided the
same way whatever the last bit of ``k dt`` and of the edges."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.sensors.kernels import active_fault
from sim.sensors.params import FAULT_KINDS, SENSOR_IDS, SensorFault, SensorSuite, pack_sensors

RATE_HZ = 500.0


def _nudge(x: float, n: int) -> float:
    for _ in range(abs(n)):
        x = float(np.nextafter(x, math.inf if n > 0 else -math.inf))
    return x


@pytest.mark.parametrize("n_ulps", [-3, -1, 0, 1, 3])
@pytest.mark.parametrize(("start_s", "duration_s"), [(20.0, 10.0), (0.3, 0.1), (7.1, 2.9)])
def test_a_fault_covers_the_step_at_its_start_and_not_the_step_at_its_end(
    n_ulps: int, start_s: float, duration_s: float
) -> None:
    # GIVEN a GPS dropout from start_s for duration_s at 500 Hz control (dt = 2 ms), with the
    # edges a few ulps off; THEN, as the steps k dt with k = 500 start_s ... are counted by
    # hand, the step at start_s is faulted, the one before is not, the last faulted step is
    # the one before start_s + duration_s
    dt = 1.0 / RATE_HZ
    fault = SensorFault("gps", "dropout", _nudge(start_s, n_ulps), _nudge(duration_s, -n_ulps))
    _a, table = pack_sensors(SensorSuite(faults=(fault,)), RATE_HZ)
    k0 = round(start_s * RATE_HZ)
    k1 = round((start_s + duration_s) * RATE_HZ)
    gps = SENSOR_IDS["gps"]
    kind = [active_fault(table, gps, k * dt)[0] for k in (k0 - 1, k0, k1 - 1, k1)]
    assert kind == [-1, FAULT_KINDS["dropout"], FAULT_KINDS["dropout"], -1]
    # the other sensors are untouched
    assert active_fault(table, SENSOR_IDS["mag"], k0 * dt)[0] == -1
