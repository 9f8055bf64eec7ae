"""Camera model: FOV, range and incidence limits on hand-placed patches."""

from __future__ import annotations

import math

import numpy as np

from sim.turbine.camera import CameraModel, imaged_mask, optical_axis_W
from sim.turbine.surface import SurfacePatches


def _patches(p: list[list[float]], n: list[list[float]]) -> SurfacePatches:
    k = len(p)
    z = np.zeros(k, dtype=np.int16)
    return SurfacePatches(np.array(p), np.array(n), np.ones(k), z, z, z, z, 0.1)


def test_fov_range_and_incidence() -> None:
    # GIVEN a camera at the origin looking along +x and patches facing it
    cam = CameraModel()
    pts = _patches(
        [[8.0, 0.0, 0.0], [8.0, 8.0 * math.tan(math.radians(30.0)), 0.0], [25.0, 0.0, 0.0],
         [8.0, 0.0, 0.0], [8.0, 0.0, 0.0]],
        [[-1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [1.0, 0.0, 0.0],
         [-math.cos(math.radians(70.0)), math.sin(math.radians(70.0)), 0.0]],
    )  # fmt: skip
    seen = imaged_mask(pts, np.zeros((1, 3)), np.array([[1.0, 0.0, 0.0]]), cam)
    # THEN: in view; outside the 22 deg cone; beyond 20 m; back face; 70 deg incidence
    assert seen.tolist() == [True, False, False, False, False]


def test_stabilised_gimbal_keeps_elevation_when_the_body_tilts() -> None:
    tilt = math.radians(25.0)  # pitch about body j: i_B tilts up
    R = np.array(
        [
            [
                [math.cos(tilt), 0.0, math.sin(tilt)],
                [0.0, 1.0, 0.0],
                [-math.sin(tilt), 0.0, math.cos(tilt)],
            ]
        ]
    )
    R = np.transpose(R, (0, 2, 1))  # i_B = (cos, 0, sin) up by 25 deg
    for g in ("pitch", "pitch-roll"):
        a = optical_axis_W(R, np.array([math.radians(-10.0)]), g)[0]
        assert (
            math.degrees(math.asin(a[2])) == np.float64(-10.0).round(6)
            or abs(math.degrees(math.asin(a[2])) + 10.0) < 1e-6
        )


def test_pan_gimbal_takes_the_commanded_azimuth_within_its_range() -> None:
    # GIVEN a level body whose look axis i_B heads east (ENU azimuth 0) and a commanded
    # azimuth of 120 deg (north-west), elevation -20 deg
    R = np.eye(3)[None]
    el = np.array([math.radians(-20.0)])
    az = np.array([math.radians(120.0)])
    ce, se = math.cos(el[0]), math.sin(el[0])
    # WHEN the gimbal pans all round THEN the axis is (cos el cos 120, cos el sin 120, sin el)
    a = optical_axis_W(R, el, "pitch-roll", azimuth_rad=az, pan_max_rad=math.pi)[0]
    want = [ce * math.cos(math.radians(120.0)), ce * math.sin(math.radians(120.0)), se]
    assert np.allclose(a, want, atol=1e-12)
    # WHEN it pans at most 45 deg THEN it stops at azimuth 45 deg
    a = optical_axis_W(R, el, "pitch-roll", azimuth_rad=az, pan_max_rad=math.radians(45.0))[0]
    assert np.allclose(a, [ce * math.sqrt(0.5), ce * math.sqrt(0.5), se], atol=1e-12)
    # the other way round the circle: commanded -170 deg from +170 deg of heading is a
    # 20 deg pan (not 340 deg), reached with a 30 deg range
    yaw = math.radians(170.0)
    Rz = np.array([[[math.cos(yaw), -math.sin(yaw), 0.0], [math.sin(yaw), math.cos(yaw), 0.0],
                    [0.0, 0.0, 1.0]]])  # fmt: skip
    a = optical_axis_W(Rz, el, "pitch-roll", azimuth_rad=np.array([math.radians(-170.0)]),
                       pan_max_rad=math.radians(30.0))[0]  # fmt: skip
    assert abs(math.degrees(math.atan2(a[1], a[0])) + 170.0) < 1e-9
    # WHEN no azimuth is commanded (NaN) or the gimbal has no pan axis THEN the axis
    # follows the look axis' heading (east)
    for kw in ({"azimuth_rad": np.array([math.nan]), "pan_max_rad": math.pi},
               {"azimuth_rad": az, "pan_max_rad": 0.0}):  # fmt: skip
        a = optical_axis_W(R, el, "pitch-roll", **kw)[0]  # type: ignore[arg-type]
        assert np.allclose(a, [ce, 0.0, se], atol=1e-12)
