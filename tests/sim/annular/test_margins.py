"""Loop margins (sim.annular.margins, twin margins): the margin reader checked on loops whose
margins are known by hand, then the cascade's loops against the issue's >= 6 dB, >= 45 deg."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from sim.annular.margins import all_margins, hover_rotor_speed_radps, loop_margins
from sim.annular.params import DEFAULT_GAINS, blue, white


def test_margins_of_a_third_order_loop_by_hand() -> None:
    # L = K / (s (s + 1) (s + 2)): the phase is -180 deg where w^2 = 2 (the imaginary part of
    # the denominator -3 w^2 + j (2 w - w^3) changes sign), there |den| = 3 w^2 = 6, so the
    # gain margin is 6 / K. The gain crossover solves w^2 (w^2 + 1)(w^2 + 4) = K^2.
    for K in (0.5, 1.0, 2.0):
        m = loop_margins(np.array([K]), np.polymul([1.0, 0.0], np.polymul([1.0, 1.0], [1.0, 2.0])))
        assert m.gain_margin_dB == pytest.approx(20.0 * math.log10(6.0 / K), abs=0.01)
        x = max(r.real for r in np.roots([1.0, 5.0, 4.0, -K * K]) if abs(r.imag) < 1e-12)
        w_c = math.sqrt(x)
        pm = 180.0 - 90.0 - math.degrees(math.atan(w_c)) - math.degrees(math.atan(w_c / 2.0))
        assert m.phase_margin_deg == pytest.approx(pm, abs=0.05)
        assert m.crossover_radps == pytest.approx(w_c, rel=1e-3)
        assert math.isinf(m.gain_reduction_margin_dB)


def test_pd_on_a_double_integrator_by_hand() -> None:
    # L = (k_d s + k_p) / (J s^2): no phase crossover (inf gain margin); the gain crossover
    # solves J^2 w^4 = k_d^2 w^2 + k_p^2, the phase margin is atan(k_d w / k_p).
    J, kd, kp = 0.0163, 0.55, 6.0
    m = loop_margins(np.array([kd, kp]), np.array([J, 0.0, 0.0]))
    w2 = (kd**2 + math.sqrt(kd**4 + 4.0 * J**2 * kp**2)) / (2.0 * J**2)
    assert m.crossover_radps == pytest.approx(math.sqrt(w2), rel=1e-3)
    assert m.phase_margin_deg == pytest.approx(
        math.degrees(math.atan(kd * math.sqrt(w2) / kp)), abs=0.05
    )
    assert math.isinf(m.gain_margin_dB)


def test_hover_rotor_speed_is_the_papers() -> None:
    # seed 000 Sec. 3: the white vehicle hovers at 271 rad/s (Table 3 units)
    assert hover_rotor_speed_radps(white()) == pytest.approx(271.0, abs=1.0)


@pytest.mark.parametrize("make", [white, blue])
def test_every_loop_meets_6dB_and_45deg(make) -> None:  # type: ignore[no-untyped-def]
    for name, m in all_margins(make(), DEFAULT_GAINS).items():
        assert min(m.gain_margin_dB, m.gain_reduction_margin_dB) >= 6.0, name
        assert m.phase_margin_deg >= 45.0, name


def test_tilt_loop_margin_is_below_the_ideal_pd() -> None:
    # motor lag and the hold delay only take phase: the tilt loop's margin is below that of
    # the same PD on a pure inertia (hand formula above) and its crossover is near it
    g = DEFAULT_GAINS
    J = white().J_B_kgm2[0]
    kp, kd = 0.5 * g.k_p_tilt, g.K_D_Nms[0]
    w2 = (kd**2 + math.sqrt(kd**4 + 4.0 * J**2 * kp**2)) / (2.0 * J**2)
    ideal = math.degrees(math.atan(kd * math.sqrt(w2) / kp))
    m = all_margins(white(), g)["tilt"]
    assert 45.0 <= m.phase_margin_deg < ideal
    assert m.crossover_radps == pytest.approx(math.sqrt(w2), rel=0.3)


def test_twin_margins_command() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "server.cli", "margins", "--airframe", "white", "--json"],
        capture_output=True, text=True, check=True,
    )  # fmt: skip
    doc = json.loads(out.stdout.strip().splitlines()[-1])
    assert doc["all_meet_6dB_45deg"] is True
    assert set(doc["loops"]) == {
        "motor_speed", "tilt", "twist", "position_horizontal", "position_vertical"
    }  # fmt: skip
    bad = subprocess.run(
        [sys.executable, "-m", "server.cli", "margins", "--airframe", "nope"],
        capture_output=True, text=True,
    )  # fmt: skip
    assert bad.returncode == 2
    assert "field 'airframe'" in bad.stderr and "Traceback" not in bad.stderr
