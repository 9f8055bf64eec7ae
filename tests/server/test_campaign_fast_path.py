"""The campaign's fast path changes no result: prepared missions, per-worker caches, the
bounded task window, replays on the workers, and single-threaded BLAS in the workers."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from missions.scenarios import load_scenario
from missions.schema import load_mission
from server.campaign.spec import CampaignSpec, Variant

WHITE = (Variant("white"),)


def _spec(seeds, variants=WHITE, wind="moderate"):
    return CampaignSpec(
        mission=load_mission("missions/line.json").model_dump(mode="json"),
        mission_file="missions/line.json",
        wind=load_scenario(wind).model_dump(mode="json"),
        variants=variants,
        seeds=tuple(seeds),
        software_version="test",
    )


@pytest.mark.slow
def test_prepared_flights_are_bit_identical_to_plain_ones():
    # GIVEN the line in moderate turbulence, compiled once and reused for two seeds
    from sim.flight import fly, prepare

    mission = load_mission("missions/line.json")
    wind = load_scenario("moderate")
    prep = prepare(mission, "white")
    for seed in (3, 4):
        # WHEN it is flown with and without the prepared mission
        a = fly(mission, "white", seed=seed, wind=wind)
        b = fly(mission, "white", seed=seed, wind=wind, prepared=prep)
        # THEN every recorded column and every metric is bit-identical
        assert a.result.columns.keys() == b.result.columns.keys()
        for k, col in a.result.columns.items():
            assert np.array_equal(col, b.result.columns[k], equal_nan=True), k
        for k, v in a.metrics.items():
            if k != "real_time_factor":  # wall-clock dependent
                assert v == b.metrics[k] or (v != v and b.metrics[k] != b.metrics[k]), k


@pytest.mark.slow
def test_worker_rows_equal_plain_flights_across_variants():
    # GIVEN a worker's caches filled by one variant, then used for another
    from server.campaign.worker import ROW_METRICS, replay_flight, run_flight
    from sim.flight import fly

    spec = _spec([5], variants=(Variant("white"), Variant("white", "hover")))
    mission = load_mission("missions/line.json")
    wind = load_scenario("moderate")
    for task in spec.tasks():
        row = run_flight(task)
        f = fly(mission, "white", allocation=task["allocation"], seed=5, wind=wind)
        # THEN the row holds exactly the plain flight's metrics, and a replay repeats them
        assert [row[k] for k in ROW_METRICS] == [f.metrics[k] for k in ROW_METRICS]
        rep = replay_flight(task)
        assert [rep[k] for k in ROW_METRICS] == [row[k] for k in ROW_METRICS]
        assert np.array_equal(rep["columns"]["p_W_m_x"], f.result.columns["p_W_m_x"])


@pytest.mark.slow
def test_local_backend_flies_every_task_once_and_replays_on_its_workers():
    # GIVEN more tasks than the submission window (2 per worker)
    from server.campaign.backends import IN_FLIGHT_PER_WORKER, LocalBackend
    from server.campaign.worker import ROW_METRICS

    spec = _spec(range(7), wind="paper-outdoor")
    tasks = spec.tasks()
    assert len(tasks) > IN_FLIGHT_PER_WORKER * 2
    be = LocalBackend(2)
    try:
        # WHEN they are flown on two workers
        rows = list(be.rows(tasks))
        # THEN every seed comes back exactly once
        assert sorted(r["seed"] for r in rows) == list(range(7))
        # AND seeds re-flown on the warm workers give bit-identical rows
        by_seed = {r["seed"]: r for r in rows}
        again = be.replay([tasks[6], tasks[0]])()
        for rep in again:
            assert [rep[k] for k in ROW_METRICS] == [by_seed[rep["seed"]][k] for k in ROW_METRICS]
    finally:
        be.close()


def test_workers_blas_is_limited_to_one_thread():
    # GIVEN a fresh process that has loaded numpy's and scipy's OpenBLAS
    code = (
        "import json, numpy, scipy.linalg\n"
        "from server.campaign.native_threads import blas_threads, limit_blas_threads\n"
        "print(json.dumps([blas_threads(), limit_blas_threads(1)]))\n"
    )
    env = {"PATH": "/usr/bin:/bin", "OPENBLAS_NUM_THREADS": "2"}
    r = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env,
        cwd=".",
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    before, after = json.loads(r.stdout.strip().splitlines()[-1])
    if not before:
        pytest.skip("no OpenBLAS found in /proc/self/maps (not Linux, or another BLAS)")
    # WHEN limited THEN every OpenBLAS found runs one thread (it had 2, or 1 on 1 core)
    assert set(before.values()) == {min(2, os.cpu_count() or 1)}
    assert after.keys() == before.keys() and set(after.values()) == {1}


@pytest.mark.slow
def test_the_forkserver_preload_leaves_every_openblas_it_loaded_at_one_thread():
    # GIVEN a fresh process doing what the forkserver does before forking workers: import the
    # twin and load the kernels (which maps scipy's OpenBLAS, numba's BLAS, into it)
    code = (
        "import json\n"
        "import server.campaign.preload\n"
        "from server.campaign.native_threads import blas_threads\n"
        "print(json.dumps(blas_threads()))\n"
    )
    env = {
        k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")
    }
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    threads = json.loads(r.stdout.strip().splitlines()[-1])
    if not threads:
        pytest.skip("no OpenBLAS found in /proc/self/maps (not Linux, or another BLAS)")
    # THEN numpy's and scipy's OpenBLAS are both there, each limited to one thread
    assert len(threads) >= 2 and set(threads.values()) == {1}, threads


def test_limit_blas_threads_refuses_zero():
    from server.campaign.native_threads import limit_blas_threads

    with pytest.raises(ValueError, match="n_threads"):
        limit_blas_threads(0)


def test_still_air_variant_flies_the_papers_allocation_on_the_same_seed():
    # GIVEN the circle in paper-outdoor gusts, seed 1, as a campaign with the still-air
    # comparison (twin campaign ... --compare-still-air)
    from server.campaign.worker import run_flight
    from sim.flight import fly

    spec = CampaignSpec(
        mission=load_mission("missions/circle.json").model_dump(mode="json"),
        mission_file="missions/circle.json",
        wind=load_scenario("paper-outdoor").model_dump(mode="json"),
        variants=(Variant("white"), Variant("white", wind_observer=False)),
        seeds=(1,),
        software_version="test",
    )
    tasks = spec.tasks()
    assert [t["variant"] for t in tasks] == ["white/algorithm1", "white/algorithm1/still-air"]
    # WHEN the worker flies both tasks
    rows = [run_flight(t) for t in tasks]
    # THEN each row is the flight `fly` gives with that observer setting
    mission = load_mission("missions/circle.json")
    wind = load_scenario("paper-outdoor")
    for row, wo in zip(rows, (True, False), strict=True):
        m = fly(mission, "white", seed=1, wind=wind, wind_observer=wo).metrics
        assert row["rms_position_error_m"] == m["rms_position_error_m"]
    # and the paper's allocation tracks worse on this seed (0.79 m vs 0.12 m RMS)
    assert rows[1]["rms_position_error_m"] > 3.0 * rows[0]["rms_position_error_m"]


@pytest.mark.slow
def test_warm_pool_rows_equal_a_cold_flight_and_the_result_precedes_the_report(tmp_path):
    # GIVEN a campaign on two workers forked from the forkserver that preloaded the
    # kernels (server.campaign.preload: it flew a 4 m line in moderate turbulence first)
    from server.campaign.backends import PRELOAD
    from server.campaign.runner import run_campaign
    from sim.flight import fly

    assert "server.campaign.preload" in PRELOAD
    spec = _spec(range(3), wind="paper-outdoor")
    seen: list[dict] = []

    def on_summary(s: dict) -> None:
        # the result is complete when delivered, and the report is not yet drawn
        seen.append(dict(s))
        assert not (tmp_path / "report.html").exists()
        assert json.loads((tmp_path / "aggregate.json").read_text())["runs"] == 3

    # WHEN it runs
    s = run_campaign(spec, tmp_path, backend="local", workers=2, on_summary=on_summary)
    # THEN every row equals the same seed flown cold in this process, bit for bit
    mission = load_mission("missions/line.json")
    wind = load_scenario("paper-outdoor")
    rows = [json.loads(ln) for ln in (tmp_path / "runs.jsonl").read_text().splitlines()]
    assert sorted(r["seed"] for r in rows) == [0, 1, 2]
    for r in rows:
        m = fly(mission, "white", seed=r["seed"], wind=wind).metrics
        assert r["rms_position_error_m"] == m["rms_position_error_m"]
        assert r["flight_time_s"] == m["flight_time_s"]
    # AND the result came once, before the report, with its timing fields; the start-up
    # is at most the whole time to the result, and the report was then written
    assert len(seen) == 1 and seen[0]["worst_replay_identical"] is True
    assert 0.0 < s["pool_wait_s"] <= s["startup_s"] < s["result_wall_s"]
    assert s["startup_from"] in ("process start", "runner call")
    assert s["vehicle_seconds_per_wall_second"] == pytest.approx(
        sum(r["flight_time_s"] for r in rows) / s["result_wall_s"]
    )
    assert s["report_wall_s"] >= 0.0 and (tmp_path / "report.html").exists()
    assert (
        json.loads((tmp_path / "aggregate.json").read_text())["report_wall_s"]
        == (s["report_wall_s"])
    )


def test_process_start_is_before_now_and_after_the_boot():
    import time

    from server.campaign.process_clock import process_start_perf_counter

    t = process_start_perf_counter()
    if t is None:
        pytest.skip("no /proc/self/stat or CLOCK_BOOTTIME here")
    # this test process has run at least its imports, and less than since boot
    age = time.perf_counter() - t
    assert 0.0 < age < time.clock_gettime(time.CLOCK_BOOTTIME)


FRESH_FLIGHT = """
import sys
import numpy as np
from missions.scenarios import load_scenario
from missions.schema import LineMission
from sim.flight import fly
line = LineMission(kind="line", name="short", length_m=10.0, altitude_m=3.0, hover_s=0.5)
f = fly(line, "white", seed=7, wind=load_scenario("paper-outdoor"))
np.savez(sys.argv[1], **f.result.columns)
"""


@pytest.mark.slow
def test_a_flight_in_a_warm_worker_is_bit_identical_to_one_in_a_fresh_process(tmp_path):
    # GIVEN a process whose caches are warm: the parameters' tables, the discretised
    # turbulence filter (memory and memo directory) and the prepared plan, used by seed 3
    from missions.schema import LineMission
    from sim.flight import fly, prepare

    line = LineMission(kind="line", name="short", length_m=10.0, altitude_m=3.0, hover_s=0.5)
    wind = load_scenario("paper-outdoor")
    prep = prepare(line, "white", wind)
    fly(line, "white", seed=3, wind=wind, prepared=prep)
    warm = fly(line, "white", seed=7, wind=wind, prepared=prep)
    # WHEN seed 7 is flown in a fresh process with every cache cold and no memo directory
    out = tmp_path / "fresh.npz"
    env = {**os.environ, "TWIN_MEMO": "0"}
    subprocess.run([sys.executable, "-c", FRESH_FLIGHT, str(out)], check=True, env=env)
    fresh = np.load(out)
    # THEN every recorded column is the same, bit for bit
    assert sorted(fresh.files) == sorted(warm.result.columns)
    for k in fresh.files:
        assert fresh[k].tobytes() == np.ascontiguousarray(warm.result.columns[k]).tobytes(), k


def test_the_workers_import_of_the_twin_leaves_out_the_delta_planner_and_scipy_solvers():
    # GIVEN a fresh process importing what a campaign worker imports (its forkserver preload)
    code = (
        "import json, sys\n"
        "import sim.flight, server.campaign.worker\n"
        "print(json.dumps(sorted(m for m in ('scipy.linalg', 'scipy.optimize', 'sim.delta.plan')"
        " if m in sys.modules)))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    # THEN none of the modules only other airframes or a cold cache need is loaded
    assert json.loads(out.stdout.strip().splitlines()[-1]) == []
