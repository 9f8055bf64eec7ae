"""The scenario file's ``sensors`` block: validation (field + reason) and the suite it builds."""

import copy

import pytest

from missions.errors import MissionError
from missions.scenarios import load_scenario, parse_scenario
from sim.sensors.params import S_ENABLED, SENSOR_IDS, SensorFault, SensorSuite, pack_sensors
from sim.sensors.scenario import fault_records, suite_from_scenario, suite_from_section

BASE = {"version": 1, "name": "t", "mean": {"speed_mps": 1.0}}


def _with_sensors(block):
    d = copy.deepcopy(BASE)
    d["sensors"] = block
    return d


def _gps_dropout(**kw):
    return {"sensor": "gps", "kind": "dropout", "start_s": 10.0, "duration_s": 5.0, **kw}


def test_absent_block_keeps_dump_and_hash_of_the_file():
    # GIVEN a shipped scenario without a sensors block
    s = load_scenario("paper-outdoor")
    # THEN it has no suite, its dump has no sensors key (recordings' scenario_sha256 is
    # unchanged), and an explicit null block is the same content
    assert s.sensors is None and suite_from_scenario(s) is None
    d = s.model_dump(mode="json")
    assert "sensors" not in d
    d["sensors"] = None
    assert parse_scenario(d).content_sha256() == s.content_sha256()


def test_empty_block_is_the_default_suite():
    # an empty block changes nothing: the suite equals the datasheet suite, field by field,
    # so the flight is the same as without the block
    s = parse_scenario(_with_sensors({}))
    assert suite_from_scenario(s) == SensorSuite()


def test_gps_loss_scenario_is_paper_outdoor_plus_a_10s_gps_dropout():
    s = load_scenario("paper-outdoor-gps-loss")
    base = load_scenario("paper-outdoor")
    for block in ("mean", "turbulence", "gusts", "random_gusts"):
        assert getattr(s, block) == getattr(base, block)
    suite = suite_from_scenario(s)
    assert suite is not None
    assert suite.faults == (SensorFault("gps", "dropout", 15.5, 10.0, 0.0),)
    assert suite.enabled == tuple(SENSOR_IDS) and suite.gps_mode == "rtk"


def test_block_maps_onto_the_suite_and_the_kernel_table():
    # GIVEN switches, standard GPS and one fault of each kind (one by end_s)
    block = {
        "enabled": {"mag": False, "esc": False},
        "gps_mode": "standard",
        "faults": [
            _gps_dropout(),
            {"sensor": "baro", "kind": "frozen", "start_s": 2.0, "end_s": 3.5},
            {"sensor": "mag", "kind": "bias_step", "start_s": 1.0, "duration_s": 2.0,
             "bias_uT": -4.0},
            {"sensor": "gyro", "kind": "bias_step", "start_s": 0.0, "duration_s": 1.0,
             "bias_radps": 0.01},
        ],
    }  # fmt: skip
    sec = parse_scenario(_with_sensors(block)).sensors
    assert sec is not None
    suite = suite_from_section(sec)
    # THEN the disabled sensors are off, the GPS noise is the standard-mode one
    assert suite.enabled == ("gyro", "accel", "baro", "gps")
    assert suite.gps_sigmas() == (suite.gps_std_sigma_h_m, suite.gps_std_sigma_v_m)
    # and the fault table holds (id, kind, start, end, magnitude) in the sensor's unit
    S, table = pack_sensors(suite, 500.0)
    flags = {n: S[S_ENABLED + i] for n, i in SENSOR_IDS.items()}
    assert flags == {"gyro": 1, "accel": 1, "baro": 1, "mag": 0, "gps": 1, "esc": 0}
    assert table.tolist() == [
        [4, 0, 10.0, 15.0, 0.0],
        [2, 1, 2.0, 3.5, 0.0],
        [3, 2, 1.0, 3.0, -4.0],
        [0, 2, 0.0, 1.0, 0.01],
    ]
    rec = fault_records(suite)
    assert rec["gps_mode"] == "standard" and rec["faults"][1]["end_s"] == 3.5


@pytest.mark.parametrize(
    "block,field,reason",
    [
        ({"faults": [_gps_dropout(sensor="lidar")]}, "sensors.faults[0].sensor",
         "must be 'gyro', 'accel', 'baro', 'mag', 'gps' or 'esc'"),
        ({"enabled": {"imu": False}}, "sensors.enabled.imu", "unknown sensor (known: gyro"),
        ({"enabled": {"gps": "off"}}, "sensors.enabled.gps", "valid boolean"),
        ({"faults": [_gps_dropout(duration_s=-1.0)]}, "sensors.faults[0].duration_s",
         "must be > 0"),
        ({"faults": [_gps_dropout(start_s=-2.0)]}, "sensors.faults[0].start_s", "must be >= 0"),
        ({"faults": [_gps_dropout(kind="freeze")]}, "sensors.faults[0].kind",
         "must be 'dropout', 'frozen' or 'bias_step'"),
        ({"faults": [_gps_dropout(kind="bias_step")]}, "sensors.faults[0]",
         "a bias_step of gps needs its magnitude bias_m"),
        ({"faults": [_gps_dropout(kind="bias_step", bias_uT=1.0)]}, "sensors.faults[0]",
         "a bias_step of gps takes bias_m, not bias_uT"),
        ({"faults": [_gps_dropout(kind="bias_step", bias_m=0.0)]}, "sensors.faults[0]",
         "bias_m of a bias_step must be nonzero"),
        ({"faults": [_gps_dropout(bias_m=1.0)]}, "sensors.faults[0]",
         "bias_m applies to a bias_step fault only, not dropout"),
        ({"faults": [_gps_dropout(end_s=20.0)]}, "sensors.faults[0]",
         "give exactly one of duration_s or end_s"),
        ({"faults": [{"sensor": "gps", "kind": "dropout", "start_s": 1.0}]}, "sensors.faults[0]",
         "give exactly one of duration_s or end_s"),
        ({"faults": [{"sensor": "gps", "kind": "dropout", "start_s": 5.0, "end_s": 4.0}]},
         "sensors.faults[0]", "end_s 4 must be after start_s 5"),
        ({"faults": [_gps_dropout(), _gps_dropout(start_s=14.0)]}, "sensors",
         "faults[1] overlaps faults[0] on sensor gps"),
        ({"gps_mode": "dgps"}, "sensors.gps_mode", "must be 'rtk' or 'standard'"),
        ({"faults": [_gps_dropout(magnitude=1.0)]}, "sensors.faults[0].magnitude",
         "unknown field"),
    ],
)  # fmt: skip
def test_bad_sensor_blocks_name_the_field_and_the_reason(block, field, reason):
    with pytest.raises(MissionError) as ei:
        parse_scenario(_with_sensors(block), "s.yaml")
    msg = str(ei.value)
    assert f"field '{field}'" in msg
    assert reason in msg
    assert msg.startswith("s.yaml")


def test_faults_on_different_sensors_may_overlap():
    block = {"faults": [_gps_dropout(), _gps_dropout(sensor="baro", start_s=12.0)]}
    sec = parse_scenario(_with_sensors(block)).sensors
    assert sec is not None and len(sec.faults) == 2
