"""The console's camera footprint, estimator status line, campaign histogram and report
links (no browser).

The footprint is checked against the camera model it reuses: at a blade pass flown on
the reference (hover attitude, body i axis along psi_ref), every drawn patch lies within
the camera's range, field of view and incidence limit, on a blade; outside the imaging
activities nothing is drawn."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from missions.schema import load_mission
from missions.turbine_plan import plan_mission
from sim.flight import get_airframe
from sim.turbine.surface import PART_BLADE, PART_TOWER
from web.console import estimator_line
from web.results import ResultsPanel, histogram_steps
from web.turbines import IMAGING_KINDS, Footprint, view_cone


@pytest.fixture(scope="module")
def footprint() -> Footprint:
    m = load_mission("missions/turbine_inspection.json")
    return Footprint(plan_mission(m, get_airframe("white").envelope))  # type: ignore[arg-type]


def _on_reference(fp: Footprint, t_s: float) -> tuple[np.ndarray, list[float]]:
    ref = fp.plan.reference
    k = round(t_s * ref.rate_hz)
    psi = float(ref.psi_rad[k])  # hover: k_B up, i_B (the camera) at heading psi
    return ref.p_W_m[k], [math.cos(psi / 2), 0.0, 0.0, math.sin(psi / 2)]


def _mid_activity(fp: Footprint, kind: str) -> float:
    a = next(a for a in fp.plan.activities if a.kind == kind)
    i = fp.plan.activities.index(a)
    return 0.5 * (a.t0_s + fp.plan.activities[i + 1].t0_s)


@pytest.mark.parametrize("kind, part", [("blade_pass", PART_BLADE), ("tower_scan", PART_TOWER)])
def test_footprint_obeys_the_camera_model(footprint: Footprint, kind: str, part: int) -> None:
    t = _mid_activity(footprint, kind)
    p, q = _on_reference(footprint, t)
    got = footprint.imaged(t, p, q)
    assert got is not None
    pts, nrm, axis = got
    cam = footprint.camera
    assert len(pts) >= 20  # an 8 m standoff images a few metres of surface
    ray = pts - p
    dist = np.linalg.norm(ray, axis=1)
    u = ray / dist[:, None]
    assert dist.max() <= cam.range_m + 1e-9
    assert np.degrees(np.arccos(np.clip(u @ axis, -1, 1))).max() <= math.degrees(
        cam.half_fov_rad) + 1e-9  # fmt: skip
    assert (-np.sum(u * nrm, axis=1)).min() >= math.cos(cam.incidence_max_rad) - 1e-9
    # the patch is on the part being inspected, around the standoff (8 m)
    near = footprint._tree.query(pts)[1]
    assert np.mean(footprint.patches.part[near] == part) > 0.9
    assert 4.0 < float(np.median(dist)) < 14.0


def test_no_footprint_outside_the_imaging_activities(footprint: Footprint) -> None:
    for kind in ("transit", "reposition", "aim"):
        t = _mid_activity(footprint, kind)
        assert kind not in IMAGING_KINDS
        p, q = _on_reference(footprint, t)
        assert footprint.imaged(t, p, q) is None


def test_view_cone_rays_open_at_the_half_field_of_view() -> None:
    cam = SimpleNamespace(half_fov_rad=math.radians(22.0))
    c, a = np.array([1.0, 2.0, 3.0]), np.array([0.0, 1.0, 0.0])
    segs = view_cone(c, a, 8.0, cam)
    rays = segs[:12, 1] - segs[:12, 0]
    ang = np.degrees(np.arccos(rays @ a / np.linalg.norm(rays, axis=1)))
    assert np.allclose(ang, 22.0, atol=1e-4)
    assert np.allclose(segs[-1, 1], c + 8.0 * a)


def test_histogram_outline_has_the_counts_and_is_sorted() -> None:
    v = np.array([0.1, 0.12, 0.2, 0.21, 0.22, 0.5, np.nan])
    x, y = histogram_steps(v)
    assert np.all(np.diff(x) >= 0) and y[0] == 0 and y[-1] == 0
    counts = y[1:-1:2]  # each bin's height, once
    assert counts.sum() == 6 and len(counts) == math.ceil(math.sqrt(6))
    assert histogram_steps(np.array([np.nan]))[0].size == 0


def test_report_links_are_relative_to_the_api_port_that_serves_the_console() -> None:
    items = [{"id": "rec-1", "report_available": True, "state": "done", "summary": "ok"}]
    page = ResultsPanel.diagnoses_html(SimpleNamespace(base_url=""), items)  # type: ignore[arg-type]
    assert "href='/api/v1/diagnoses/rec-1/report'" in page


def test_estimator_line_reads_the_health() -> None:
    assert estimator_line("truth", None) == "estimator: truth (true state)"
    assert "no estimate yet" in estimator_line("ekf", {"estimator": None})
    h = {"status": "ok", "est_error_m": 0.031, "nees_nav": 7.26, "nees_in_bounds_fraction": 0.94,
         "nees_window_s": 5.0, "gps": "ok", "gps_fix_age_s": 0.29}  # fmt: skip
    line = estimator_line("ekf", {"estimator": h})
    assert line == ("EKF ok, est. error 0.03 m, NEES 7.3 (94 % in bounds, 5 s), "
                    "GPS ok (fix 0.3 s old)")  # fmt: skip
    lost = estimator_line("ekf", {"estimator": {**h, "status": "gps_lost", "gps": "lost"}})
    assert lost.startswith("EKF on IMU only") and "GPS lost" in lost
