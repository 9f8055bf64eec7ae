"""Issue 10: "GPS lost for 10 s in cruise (scenario fault): no crash, the position error
grows and recovers, and the report shows it" — flown from the scenario file, as
``twin fly missions/line.json --airframe white --wind paper-outdoor-gps-loss
--estimator ekf --seed 1`` flies it."""

import numpy as np
import pytest

from missions.scenarios import load_scenario
from missions.schema import load_mission
from sim.flight import fly
from sim.recording import read_recording

T0, T1 = 15.5, 25.5  # the scenario's GPS dropout (paper-outdoor-gps-loss.yaml)


@pytest.fixture(scope="module")
def flight():
    return fly(
        load_mission("missions/line.json"), "white", seed=1, estimator="ekf",
        wind=load_scenario("paper-outdoor-gps-loss"),
    )  # fmt: skip


@pytest.fixture(scope="module")
def recording(flight, tmp_path_factory):
    from server.cli.fly_annular import write_flight_recording

    return read_recording(write_flight_recording(flight, tmp_path_factory.mktemp("r") / "r.csv"))


def test_scenario_fault_removes_the_gps_samples_in_its_window(recording):
    # GIVEN the recording of the flight; THEN no fix arrives in [15.5, 25.5), the 5 Hz fixes
    # run before and after it, and the metadata names the fault window
    t = recording.t_s
    fix = recording.column("gps_new") > 0
    assert not fix[(t >= T0) & (t < T1)].any()
    before = fix[(t >= T0 - 5.0) & (t < T0)].sum()
    after = fix[(t >= T1) & (t < T1 + 5.0)].sum()
    assert before == pytest.approx(25, abs=1) and after == pytest.approx(25, abs=1)
    faults = recording.meta["extra"]["sensors"]["faults"]
    assert faults == [
        {"sensor": "gps", "kind": "dropout", "start_s": T0, "end_s": T1, "magnitude": 0.0}
    ]


def test_gps_loss_in_cruise_grows_and_recovers_without_crash(flight):
    m = flight.metrics
    # THEN no crash
    assert not m["crashed"]
    assert m["sensor_faults_applied"]
    assert (m["sensor_fault_start_s"], m["sensor_fault_end_s"]) == (T0, T1)
    # the estimation error grows several-fold while the EKF dead-reckons on IMU, baro, mag
    assert m["max_estimation_error_during_fault_m"] > 5.0 * m["estimation_error_before_fault_m"]
    # and the filter knows it: its 1-sigma position bound grows at least as much, and the
    # error stays within 3 of those sigmas (no over-confidence during the outage)
    assert m["max_position_std_during_fault_m"] > 10.0 * m["position_std_before_fault_m"]
    assert m["max_estimation_error_during_fault_m"] < 3.0 * m["max_position_std_during_fault_m"]
    # the fixes that return pull the estimate back within a second
    assert m["estimation_error_recovered_s"] <= 1.0
    # the position error (truth vs reference) grows with the drifting estimate, peaks in the
    # transient after the estimate snaps back, and returns to its pre-fault level
    assert m["max_position_error_during_fault_m"] > m["position_error_before_fault_m"]
    assert m["max_position_error_after_fault_m"] >= m["max_position_error_during_fault_m"]
    # (the pre-fault level is the hover's; the fixes return as the vehicle accelerates into
    # the return leg, whose transition alone tracks worse: measured 10.2 s with the wind
    # observer, 5.4 s with the paper's still-air allocation)
    assert m["position_error_recovered_s"] <= 12.0
    # over the rest of the flight the estimate is as good as before the outage
    c = flight.result.columns
    t = c["t_s"]
    d = np.stack([c[f"p_W_m_{a}"] - c[f"est_p_W_m_{a}"] for a in "xyz"], axis=1)
    e = np.linalg.norm(d, axis=1)
    assert e[t >= T1 + 1.0].max() < 2.0 * m["estimation_error_before_fault_m"]


def test_report_figure_shades_the_outage_and_shows_the_growing_bound(recording):
    from sim.report.fig_estimation import fault_windows, has_faults, plot_fault_response

    assert has_faults(recording)
    assert fault_windows(recording) == [("gps dropout", T0, T1)]
    fig = plot_fault_response(recording, "seed 1")
    ax = fig.axes[0]
    # the shaded span covers exactly the outage
    spans = [p for p in ax.patches if p.get_label() == "gps dropout"]
    assert len(spans) == 1
    x0, x1 = spans[0].get_x(), spans[0].get_x() + spans[0].get_width()
    assert (x0, x1) == pytest.approx((T0, T1))
    # the plotted 1-sigma bound at the end of the outage is >10x the one before it
    line = next(ln for ln in ax.get_lines() if ln.get_label().startswith("1 sigma"))
    tx, sy = line.get_xdata(), line.get_ydata()
    assert sy[(tx > T1 - 0.5) & (tx < T1)].min() > 10.0 * sy[(tx > T0 - 2.0) & (tx < T0)].max()


def test_truth_flight_with_the_scenario_records_no_sensors(tmp_path):
    # with --estimator truth the sensors are not simulated: no sensor columns, and the
    # summary says the scenario's faults were not applied
    f = fly(
        load_mission("missions/line.json"), "white", seed=1, estimator="truth",
        wind=load_scenario("paper-outdoor-gps-loss"),
    )  # fmt: skip
    assert "gps_new" not in f.result.columns
    assert f.metrics["sensor_faults_applied"] is False
    assert "max_estimation_error_during_fault_m" not in f.metrics
