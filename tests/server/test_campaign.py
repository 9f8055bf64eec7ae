"""Monte Carlo campaigns: statistics, local workers, resume after Ctrl-C / kill -9, Dask."""

import json
import os
import signal
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from server.campaign.stats import aggregate, clopper_pearson, paired
from tests.tools import require_tool
from tests.waiting import wait_until

TWIN = [sys.executable, "-m", "server.cli"]


def test_clopper_pearson_known_values():
    # 0 of n: upper bound 1 - 0.025^(1/n) (= 3.62 % for n = 100, "about 3/N")
    lo, hi = clopper_pearson(0, 100)
    assert lo == 0.0 and hi == pytest.approx(1 - 0.025 ** (1 / 100), rel=1e-9)
    # n of n: lower bound 0.025^(1/n)
    lo, hi = clopper_pearson(20, 20)
    assert hi == 1.0 and lo == pytest.approx(0.025 ** (1 / 20), rel=1e-9)
    # 5 of 50: the tabulated exact interval 3.33 % - 21.8 %
    lo, hi = clopper_pearson(5, 50)
    assert lo == pytest.approx(0.0333, abs=5e-4) and hi == pytest.approx(0.2181, abs=5e-4)


def _row(seed, rms, crashed=False, variant="a"):
    return {"variant": variant, "seed": seed, "rms_position_error_m": rms, "crashed": crashed,
            "max_position_error_m": 2 * rms, "max_tilt_deg": 80.0, "energy_Wh": 1.0,
            "flight_time_s": 50.0}  # fmt: skip


def test_aggregate_and_paired_comparison():
    a = [_row(s, 0.1 + 0.01 * s) for s in range(20)]
    b = [_row(s, 0.2 + 0.01 * s, crashed=(s == 3), variant="b") for s in range(20)]
    g = aggregate(b)
    # rms = 0.20..0.39: median 0.295, p95 (linear interpolation) 0.3805
    assert g["runs"] == 20 and g["crashes"] == 1
    assert g["rms_position_error_m_median"] == pytest.approx(0.295)
    assert g["rms_position_error_m_p95"] == pytest.approx(0.3805)
    assert g["vehicle_seconds"] == 1000.0
    c = paired(a, b)
    assert c["paired_seeds"] == 20 and c["rms_diff_m_mean"] == pytest.approx(0.1)
    assert c["fraction_b_worse"] == 1.0 and c["wilcoxon_p"] < 1e-3
    assert (c["crash_only_a"], c["crash_only_b"]) == (0, 1)


def test_aggregate_of_turbine_rows_reports_the_worst_clearance():
    """GIVEN three inspection runs with min clearances 5.9, 3.2 and 2.5 m (the last below
    the 3 m the metrics require) and one line run without a clearance WHEN aggregated THEN
    the worst is 2.5 m, the median of the three 3.2 m and one run broke the clearance."""
    rows = [_row(s, 0.1) for s in range(4)]
    for r, c in zip(rows, (5.9, 3.2, 2.5), strict=False):
        r.update(min_clearance_m=c, clearance_required_m=3.0, clearance_violation=c < 3.0)
    g = aggregate(rows)
    assert g["min_clearance_m_min"] == pytest.approx(2.5)
    assert g["min_clearance_m_median"] == pytest.approx(3.2)
    assert g["clearance_violations"] == 1
    assert "min_clearance_m_min" not in aggregate(rows[3:])  # a line campaign: no clearance


def test_aggregate_counts_runs_that_ended_in_the_air():
    """GIVEN five runs: two landed, one crashed (its row also says not on the ground), one
    still in the air at the end, one stored before the key existed WHEN aggregated THEN
    one run ended in the air (the crash is a crash, the old row counts as landed)."""
    rows = [_row(s, 0.1) for s in range(5)]
    for r, on_ground in zip(rows, (True, True, False, False), strict=False):
        r["ended_on_ground"] = on_ground
    rows[2]["crashed"] = True
    g = aggregate(rows)
    assert g["crashes"] == 1 and g["runs_ended_in_air"] == 1


def _campaign(out: Path, seeds: int, *extra: str, **kw) -> subprocess.Popen:
    args = ["campaign", "missions/line.json", "--airframe", "white", "--wind", "paper-outdoor",
            "--seeds", str(seeds), "--workers", "2", "--out", str(out), "--json",
            *extra]  # fmt: skip
    return subprocess.Popen(
        TWIN + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        start_new_session=True, **kw,
    )  # fmt: skip


def _lines(path: Path) -> list[str]:
    return path.read_text().splitlines() if path.exists() else []


def _wait_rows(path: Path, n: int, proc: subprocess.Popen, timeout_s: float = 240.0) -> None:
    def enough() -> bool:
        assert proc.poll() is None, proc.communicate()
        return len(_lines(path)) >= n

    wait_until(enough, timeout_s, f"{n} rows", poll_s=0.05)


@pytest.mark.slow
def test_campaign_cli_json_report_and_paired_allocation(tmp_path: Path):
    p = _campaign(tmp_path, 4, "--compare-allocation", "hover")
    out, err = p.communicate(timeout=300)
    assert p.returncode == 0, err
    s = json.loads(out.strip().splitlines()[-1])
    for k in ("runs", "crashes", "crash_rate_ci95", "rms_position_error_m_p95",
              "vehicle_seconds_per_wall_second"):  # fmt: skip
        assert k in s
    assert s["runs"] == 4 and s["new_runs"] == 8
    cmp = s["comparisons"]["white/hover vs white/algorithm1"]
    # the hover allocation (61) tracks worse than Algorithm 1 on every paired seed
    assert cmp["paired_seeds"] == 4 and cmp["fraction_b_worse"] == 1.0
    assert s["worst_replay_identical"] is True
    for f in ("runs.jsonl", "aggregate.json", "rms_distribution.png", "worst_runs.png"):
        assert (tmp_path / f).exists(), f
    assert "<img" in (tmp_path / "report.html").read_text()
    # a second run resumes: nothing is flown again, same aggregate
    p = _campaign(tmp_path, 4, "--compare-allocation", "hover")
    out2, _ = p.communicate(timeout=300)
    s2 = json.loads(out2.strip().splitlines()[-1])
    assert s2["new_runs"] == 0 and s2["resumed_runs"] == 8
    assert s2["rms_position_error_m_p95"] == s["rms_position_error_m_p95"]


def _interruptible() -> None:
    """In the campaign's child before exec: SIGINT back to its default action. A test
    session started as a background job of a non-interactive shell (``scripts/test.sh &``)
    inherits SIGINT ignored, and Python then installs no KeyboardInterrupt handler: the
    campaign would rightly ignore the Ctrl-C this test sends, as a background job should."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT])
def test_interrupted_campaign_keeps_rows_and_resumes(tmp_path: Path, sig):
    runs = tmp_path / "runs.jsonl"
    p = _campaign(tmp_path, 16, preexec_fn=_interruptible)
    _wait_rows(runs, 3, p)
    os.killpg(p.pid, sig)  # the whole group: the command and its workers
    _out, err = p.communicate(timeout=120)
    if sig == signal.SIGINT:
        assert p.returncode == 130, err
        assert "resume" in err
    before = _lines(runs)
    rows = [json.loads(ln) for ln in before]  # every kept line is a complete row
    assert 3 <= len(rows) < 16
    p = _campaign(tmp_path, 16)
    out, err = p.communicate(timeout=300)
    assert p.returncode == 0, err
    s = json.loads(out.strip().splitlines()[-1])
    # finished rows were not flown again and are unchanged at the head of the file
    assert s["resumed_runs"] == len(rows) and s["new_runs"] == 16 - len(rows)
    after = _lines(runs)
    assert after[: len(before)] == before and len(after) == 16
    assert sorted(json.loads(ln)["seed"] for ln in after) == list(range(16))


@pytest.mark.slow
def test_dask_backend_on_a_local_cluster_gives_the_same_rows(tmp_path: Path):
    distributed = require_tool("distributed")
    from missions.scenarios import load_scenario
    from missions.schema import load_mission
    from server.campaign.runner import run_campaign
    from server.campaign.spec import CampaignSpec, Variant

    spec = CampaignSpec(
        mission=load_mission("missions/line.json").model_dump(mode="json"),
        mission_file="missions/line.json",
        wind=load_scenario("paper-outdoor").model_dump(mode="json"),
        variants=(Variant("white"),),
        seeds=(0, 1, 2),
        software_version="test",
    )
    result: dict = {}

    def go():
        with distributed.LocalCluster(
            n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1",
            dashboard_address=None, silence_logs=40,
        ) as cluster:  # fmt: skip
            result["dask"] = run_campaign(
                spec, tmp_path / "dask", backend="dask", scheduler=cluster.scheduler_address
            )

    th = threading.Thread(target=go, daemon=True)
    th.start()
    th.join(timeout=300)
    assert not th.is_alive(), "Dask campaign did not finish in 300 s"
    run_campaign(spec, tmp_path / "local", backend="local", workers=1)
    assert result["dask"]["runs"] == 3 and result["dask"]["backend"] == "dask"

    def rows(d):
        keep = ("seed", "rms_position_error_m", "max_position_error_m", "crashed", "energy_Wh")
        return sorted(tuple(json.loads(ln)[k] for k in keep) for ln in _lines(d / "runs.jsonl"))

    # the same seeds give bit-identical results on the cluster and on local workers
    assert rows(tmp_path / "dask") == rows(tmp_path / "local")


@pytest.mark.parametrize(
    "extra,needles",
    [
        (["--wind", "BADFILE"], ("bad.yaml", "gusts[0].amplitude_mps", "> 0")),
        (["--seeds", "0"], ("seeds", "0")),
        (["--backend", "dask"], ("scheduler",)),
        (["--backend", "ray"], ("backend", "ray")),
        (["--airframe", "green"], ("airframe", "green")),
    ],
)
def test_campaign_bad_input_is_one_line_exit_2(tmp_path: Path, extra, needles):
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "version: 1\nname: b\ngusts:\n  - {amplitude_mps: -2, length_m: 5, start_s: 1}\n"
    )
    extra = [str(bad) if a == "BADFILE" else a for a in extra]
    r = subprocess.run(
        [*TWIN, "campaign", "missions/line.json", "--out", str(tmp_path / "o"), *extra],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert r.returncode == 2, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    for n in needles:
        assert n in lines[0], lines[0]


@pytest.mark.parametrize(
    "mission,airframe,kind",
    [
        ("missions/thesis/hover_roll_45deg.json", "white", "hover_roll"),
        ("missions/circle.json", "delta", "circle"),
    ],
)
def test_campaign_of_a_kind_the_airframe_does_not_fly_is_one_line_exit_2(
    tmp_path: Path, mission: str, airframe: str, kind: str
):
    r = subprocess.run(
        [*TWIN, "campaign", mission, "--airframe", airframe, "--out", str(tmp_path / "o")],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert r.returncode == 2, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    assert "field 'airframe'" in lines[0] and repr(kind) in lines[0], lines[0]
    assert not (tmp_path / "o").exists()  # refused before anything was written


def test_campaign_flies_a_thesis_scenario_on_the_delta(tmp_path: Path):
    # GIVEN the thesis's 4 -> 8 m hover climb (a Chapter 5 scenario, delta only) in still air
    # WHEN campaigned over 2 seeds; THEN both fly it without a crash, and its reference ends
    # in the air (at 8 m), so no run counts as "ended in the air" (nothing to land)
    out = tmp_path / "climb"
    r = subprocess.run(
        [*TWIN, "campaign", "missions/thesis/climb_4_to_8m.json", "--airframe", "delta",
         "--seeds", "2", "--workers", "1", "--out", str(out), "--json"],
        capture_output=True, text=True, timeout=900,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout.strip().splitlines()[-1])
    assert s["runs"] == 2 and s["crashes"] == 0 and s["runs_ended_in_air"] == 0
    rows = [json.loads(ln) for ln in _lines(out / "runs.jsonl")]
    assert [r["ended_on_ground"] for r in rows] == [None, None]
    # 60 s scenario: the flight time is the scenario's duration
    climb = json.loads(Path("missions/thesis/climb_4_to_8m.json").read_text())
    assert all(abs(r["flight_time_s"] - climb.get("duration_s", 60.0)) < 0.05 for r in rows)
