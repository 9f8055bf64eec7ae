"""Estimator health in the telemetry snapshot (server/service/estimator_health.py).

Hand-built windows check the rules (NEES bounds, error, GPS fix age); real EKF flights
check that a healthy flight reads ``ok`` and that a GPS dropout is reported as lost for
as long as it lasts; REST carries it in ``/telemetry`` (null on the true state)."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from fastapi.testclient import TestClient

from missions.compile import compile_mission
from missions.schema import load_mission
from server.app import create_app
from server.service.estimator_health import (
    DEFAULT_LIMITS,
    HealthLimits,
    estimator_health,
    run_estimator_health,
)
from server.settings import TwinSettings
from sim.annular.simulate import AnnularSession, FlightOptions
from sim.estimation.metrics import nees_bounds
from sim.flight import get_airframe
from sim.sensors.params import SensorFault, SensorSuite
from tests.waiting import wait_until

DT = 1.0 / 500.0
LO, HI = nees_bounds()


def _window(n: int = 500, nees: float = 9.0, err_m: float = 0.0, epoch_lag_s: float = 0.1):
    t = 10.0 + 0.01 * np.arange(n)
    c = {"t_s": t, "nees_nav": np.full(n, nees),
         "gps_epoch_step": np.round((t - epoch_lag_s) / DT)}  # fmt: skip
    for i, a in enumerate("xyz"):
        c[f"p_W_m_{a}"] = np.full(n, float(i))
        c[f"est_p_W_m_{a}"] = np.full(n, float(i) + (err_m if a == "x" else 0.0))
        c[f"est_p_std_m_{a}"] = np.full(n, 0.02)
    return c


def test_no_estimate_means_no_health() -> None:
    c = _window()
    for a in "xyz":
        del c[f"est_p_W_m_{a}"]
    assert estimator_health(c, DT) is None


def test_consistent_window_is_ok_with_the_error_and_fix_age() -> None:
    # GIVEN the estimate 3 cm off in x, NEES 9 (the dof) and a fix of 0.25 s age
    h = estimator_health(_window(err_m=0.03, epoch_lag_s=0.25), DT)
    assert h is not None
    # THEN ok, the error is the 3 cm, the fix age is t - epoch dt
    assert h["status"] == "ok" and h["warnings"] == []
    assert abs(h["est_error_m"] - 0.03) < 1e-12
    assert h["nees_in_bounds_fraction"] == 1.0 and h["nees_above_fraction"] == 0.0
    assert abs(h["gps_fix_age_s"] - 0.25) < DT and h["gps"] == "ok"
    assert h["nees_bounds"] == [LO, HI] and abs(LO - 2.70) < 0.01 and abs(HI - 19.02) < 0.01


def test_over_confident_filter_is_inconsistent_only_beyond_the_limit() -> None:
    c = _window()
    n = len(c["t_s"])
    k = int(DEFAULT_LIMITS.max_nees_above_fraction * n)
    c["nees_nav"][:k] = 40.0  # exactly the limit above the bound: still ok
    assert estimator_health(c, DT)["status"] == "ok"  # type: ignore[index]
    c["nees_nav"][: k + 5] = 40.0
    h = estimator_health(c, DT)
    assert h is not None and h["status"] == "inconsistent"
    assert "over-confident" in h["warnings"][0]
    # an under-confident filter (NEES below the lower bound) is not a hazard
    low = estimator_health(_window(nees=1.0), DT)
    assert low is not None and low["status"] == "ok" and low["nees_in_bounds_fraction"] == 0.0


def test_gps_lost_after_the_limit() -> None:
    lim = HealthLimits()
    ok = estimator_health(_window(epoch_lag_s=lim.gps_lost_after_s - 0.05), DT)
    lost = estimator_health(_window(epoch_lag_s=3.0), DT)
    assert ok is not None and ok["gps"] == "ok"
    assert lost is not None and lost["status"] == "gps_lost" and lost["gps"] == "lost"
    assert "GPS lost: no fix for 3.0 s" in lost["warnings"][0]


def _session(faults: tuple[SensorFault, ...] = ()) -> AnnularSession:
    params = get_airframe("white")
    ref = compile_mission(load_mission("missions/circle.json"), params.envelope)
    opts = FlightOptions(estimator="ekf", sensors=SensorSuite(faults=faults))
    return AnnularSession(params, ref, opts, np.random.default_rng(1))  # type: ignore[arg-type]


@pytest.mark.slow
def test_a_gps_dropout_in_flight_reads_lost_for_as_long_as_it_lasts() -> None:
    # GIVEN the circle on the EKF with the GPS out from 20 s to 30 s
    s = _session((SensorFault("gps", "dropout", 20.0, 10.0),))
    run = SimpleNamespace(session=s)
    seen: list[tuple[float, dict]] = []
    for t_end in (19.0, 24.0, 29.5, 31.5):
        s.step(round(t_end / s.dt_s) - s.k)
        h = run_estimator_health(run)
        assert h is not None
        seen.append((s.t_s, h))
    # THEN GPS ok before, lost during (the fix ages with flight time), ok after
    assert [h["gps"] for _, h in seen] == ["ok", "lost", "lost", "ok"]
    for t, h in seen[1:3]:  # the last fix arrived at 20 s: its epoch is 0.1 s older
        assert abs(h["gps_fix_age_s"] - (t - 19.9)) < 0.21, (t, h)
    assert seen[0][1]["status"] == "ok" and seen[0][1]["est_error_m"] < 0.1
    assert seen[2][1]["est_error_m"] > seen[0][1]["est_error_m"]  # dead reckoning drifts
    assert not s.crashed


@pytest.fixture()
def client(tmp_path: Path) -> Iterator[TestClient]:
    s = TwinSettings(data_dir=tmp_path / "data", default_mission_file=Path("missions/line.json"))
    with TestClient(create_app(s)) as c:
        assert c.app.state.service.wait_ready(240)  # type: ignore[attr-defined]
        yield c


@pytest.mark.slow
def test_rest_telemetry_carries_ekf_health_and_null_on_the_true_state(
    client: TestClient,
) -> None:
    truth = client.post("/api/v1/flights", json={"speed_factor": 5.0}).json()
    ekf = client.post("/api/v1/flights", json={"estimator": "ekf", "speed_factor": 5.0}).json()
    assert ekf["estimator"] == "ekf"
    tel = wait_until(
        lambda: (
            (t := client.get(f"/api/v1/flights/{ekf['id']}/telemetry").json())["t_s"]
            and t["t_s"] > 8.0
            and t
        ),
        120,
        "8 s of the EKF flight",
        poll_s=0.1,
    )
    h = tel["estimator"]
    assert h["status"] == "ok" and h["gps"] == "ok", json.dumps(h)
    assert 0.0 <= h["est_error_m"] < 0.2 and h["nees_dof"] == 9
    # 100 ms latency + up to one 200 ms period; the age is a difference of sample times,
    # so the latency bound holds to rounding (it read 0.09999999999999964 once)
    assert 0.1 - 1e-9 <= h["gps_fix_age_s"] <= 0.3 + 1e-9
    assert client.get(f"/api/v1/flights/{truth['id']}/telemetry").json()["estimator"] is None
    client.post("/api/v1/sim/reset")


def test_live_flight_takes_the_scenario_sensor_faults(tmp_path):
    # GIVEN a live flight on the EKF in the GPS-loss scenario (a 10 s GPS dropout)
    from server.service.flight_factory import FlightSpec, build_flight_run

    spec = FlightSpec(
        mission=load_mission("missions/line.json"),
        wind_scenario="paper-outdoor-gps-loss",
        estimator="ekf",
        seed=1,
    )
    run = build_flight_run(spec, "f1", tmp_path / "rec.csv", wall_s=0.0, flush_period_s=1.0)
    # THEN the session flies with the scenario's fault, as `twin fly` does
    suite = run.session.opts.sensors
    assert suite is not None
    assert [(f.sensor, f.kind) for f in suite.faults] == [("gps", "dropout")]
    assert suite.faults[0].end_s - suite.faults[0].start_s == pytest.approx(10.0)
