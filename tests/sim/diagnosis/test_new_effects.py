"""Diagnosis of the dynamic plant effects, excitation flights, logs without rotor-speed
telemetry, the delta wing and a user VTOL airframe file (docs/diagnosis.md).

Hand-derived expectations: the nominal motor model driven by a constant duty settles where
(9) holds with Omega' = 0, ``u = K_m Omega + R_m Q / K_m``; a concealed effect flown on the
flight that excites it is named first and its magnitude recovered; a clean flight gives no
finding; on a flight that cannot separate two effects the tool warns and names the
manoeuvre.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sim.annular.model import pack
from sim.annular.params import white
from sim.diagnosis.proof import Case, run_case
from sim.diagnosis.rotor_input import nominal_speeds

ULG = (
    Path(__file__).resolve().parents[3]
    / ".."
    / "shared"
    / "data"
    / "real-logs"
    / "sample_log_small.ulg"
)
VTOL = (
    Path(__file__).resolve().parents[3] / "missions" / "airframes" / "px4-standard-vtol-8out.yaml"
)


def test_constant_duty_settles_at_the_holding_speed_of_the_motor() -> None:
    M = pack(white())
    d = np.full((300, 4), 0.5)
    om = nominal_speeds(M, 0.02, 1.0, d, "rotor_cmd", np.zeros((300, 3)), 0.01)
    o = om[-1, 0]
    Q = M.k_rot * M.cQ0 * (o * M.R) ** 2 * M.R
    assert M.K_m * o + M.R_m * Q / M.K_m == pytest.approx(0.5 * M.V_batt, rel=1e-6)


def test_speed_command_step_is_followed_with_the_speed_loop_lag() -> None:
    # a step of the speed command: the nominal loop follows within a few time constants
    # tau = J_P R_m / (K_m (K_m + k_p)) ~ 8 ms and has no steady-state error (PI)
    M = pack(white())
    cmd = np.full((100, 1), 300.0)
    cmd[10:] = 350.0
    om = nominal_speeds(M, 0.02, 1.0, cmd, "rotor_cmd_radps", np.zeros((100, 3)), 0.01)
    assert om[9, 0] == pytest.approx(300.0, abs=0.5)
    assert 300.0 < om[11, 0] < 350.0  # 10 ms after the step: still rising
    assert om[-1, 0] == pytest.approx(350.0, abs=0.5)


@pytest.mark.parametrize(
    "case",
    [
        Case("white", "doublets", None, {"torque_coefficient_error": {"delta": 0.3}}),
        Case("white", "doublets", None, {"motor_lag": {"tau_s": 0.04}}, rotor_log="command"),
        Case("white", "doublets", None, {"battery_sag": {"R_int_ohm": 0.15}}, rotor_log="duty"),
        Case("blue", "circle", "light", {"slipstream_on_wing": {"k": 0.3}}),
        Case("delta", "line", None, {"thrust_coefficient_error": {"delta": 0.06}}),
    ],
    ids=lambda c: f"{c.airframe}-{c.concealed}",
)
def test_dynamic_and_delta_effects_are_named_first(case: Case) -> None:
    row = run_case(case)
    assert row["ok"], row
    src = case.effects[case.concealed]
    for k, v in src.items():
        # motor_lag / battery_sag regressors are first-order: within 20 %
        assert row["fitted"][k] == pytest.approx(v, rel=0.2)
    assert row["nrmse_reduction"] > 0.5


@pytest.mark.parametrize(
    "case",
    [
        Case("delta", "thesis/level_20_to_25mps", None, seed=5, kind="clean"),
        Case("white", "doublets", None, seed=6, kind="clean", rotor_log="command"),
    ],
    ids=["delta-level", "white-doublets-command"],
)
def test_clean_flights_give_no_finding(case: Case) -> None:
    assert run_case(case)["ok"]


def test_inseparable_effects_are_warned_with_the_manoeuvre() -> None:
    # in the delta's steady hover the thrust axis force of a mass error is a constant: an
    # accelerometer bias along x_B explains it equally (R^2 ~ 1)
    from missions.schema import load_any_mission
    from sim.diagnosis.diagnose import diagnose
    from sim.diagnosis.nominal_delta import DeltaNominal
    from sim.diagnosis.proof import MISSIONS_DIR
    from sim.effects.delta import fly_delta_spec

    m = load_any_mission(MISSIONS_DIR / "thesis" / "hover_roll_45deg.json")
    rec, _ = fly_delta_spec(m, {"mass_error": {"delta": 0.08}}, {}, seed=1)
    r = diagnose(rec, DeltaNominal()).result
    sep = [s for s in r["separability"] if s["effect"] == r["findings"][0]["effect"]]
    assert sep and sep[0]["manoeuvre"]
    assert {r["findings"][0]["effect"], sep[0]["confused_with"]} == {"mass_error", "imu_bias"}


@pytest.mark.skipif(not ULG.exists(), reason="real logs not present")
def test_real_vtol_ulog_is_refused_as_ground_time_by_its_land_detector(tmp_path: Path) -> None:
    """The VTOL ULog never leaves the ground by its own land detector (0.5 s of spin-up
    airborne); its airframe file parses, and the diagnosis refuses the log with one line
    naming the airborne time instead of fitting ground contact as flight."""
    from server.cli.diagnose import run_diagnose

    with pytest.raises(ValueError, match=r"field 'recording': .* 0\.\d s airborne"):
        run_diagnose(ULG, str(VTOL), [], tmp_path, quiet=True, resim=False)
