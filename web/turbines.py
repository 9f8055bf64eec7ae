"""Turbines of a turbine-inspection mission, drawn from ``sim.turbine``'s own geometry.

For a mission of kind ``turbine_inspection`` or ``farm_inspection`` (a farm flown by a
live fleet: every sortie draws the whole farm), :func:`draw` places the farm with
``missions.turbine_plan.mission_farm`` and draws each :class:`~sim.turbine.geometry.
PlacedTurbine`: the tapered tower (NREL 5 MW diameters), the nacelle box, the hub sphere
and the three locked blades along their frames (``blade_frames``), with precone and shaft
tilt as that module computes them. If those modules are absent (older checkouts) nothing
is drawn.

:class:`Footprint` draws the camera footprint while the vehicle inspects: in an activity
where the coverage measure takes frames (:data:`IMAGING_KINDS`, as
``sim.turbine.metrics.camera_frames``), the optical axis of the stabilised gimbal from the
flown attitude and the plan's commanded elevation (``sim.turbine.camera.optical_axis_W``),
and the surface patches of the farm (``sim.turbine.metrics.farm_patches``) that this one
frame images under the camera model's range, field-of-view and incidence limits
(``sim.turbine.camera.imaged_mask`` with the default ``CameraModel``): they are drawn as
magenta points (a colour nothing else in the scene has) on the blade or tower surface,
with the view cone from the camera to them.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping
from typing import Any

import numpy as np
import viser

from web import geometry

log = logging.getLogger("twin.web")
TOWER_COLOR = (236, 236, 236)
BLADE_COLOR = (250, 250, 250)
FOOTPRINT_COLOR = (255, 0, 255)
IMAGING_KINDS = ("tower_scan", "blade_pass", "look")
"""Activities in which the camera takes frames (those of sim.turbine.metrics.camera_frames)."""
FOOTPRINT_LIFT_M = 0.15
"""Footprint points are drawn this far out along the surface normal, so that the tower
mesh does not hide them, m."""
FOOTPRINT_POINT_M = 0.45
"""Drawn size of one footprint point (about the 0.5 m patch spacing), m."""
CONE_RAYS = 12


def _wxyz_from_axes(axes: np.ndarray) -> tuple[float, float, float, float]:
    import viser.transforms as vtf

    return tuple(float(c) for c in vtf.SO3.from_matrix(np.asarray(axes)).wxyz)  # type: ignore[return-value]


DRAWN_KINDS = ("turbine_inspection", "farm_inspection")
"""Mission kinds whose turbines are drawn (a farm's sorties fly its mission's turbines)."""


def _farm(mission: Mapping[str, Any]) -> Any:
    try:
        from missions.turbine_plan import mission_farm
        from server.service.mission_upload import validate_stored_mission

        return mission_farm(validate_stored_mission(dict(mission)))  # type: ignore[arg-type]
    except Exception:  # another issue's modules: never break the console
        return None


class Footprint:
    """Camera footprint of one turbine-inspection mission flown by one airframe.

    Parameters
    ----------
    plan : InspectionPlan
        The mission's plan (``missions.turbine_plan.plan_mission``; the flight's reference
        time is the plan's time).
    camera : CameraModel, optional
        Camera limits (default: ``sim.turbine.camera.CameraModel()``, as the coverage
        measure uses).
    """

    def __init__(self, plan: Any, camera: Any = None) -> None:
        from scipy.spatial import cKDTree

        from sim.turbine.camera import CameraModel
        from sim.turbine.metrics import farm_patches

        self.plan = plan
        self.camera = camera if camera is not None else CameraModel()
        self.patches = farm_patches(plan)
        self._tree = cKDTree(self.patches.p_W_m)

    @staticmethod
    def for_mission(mission: Mapping[str, Any] | None, airframe: str) -> Footprint | None:
        """The footprint of a stored ``turbine_inspection`` mission, or ``None``."""
        if not mission or mission.get("kind") != "turbine_inspection":
            return None
        try:
            from missions.turbine_plan import plan_mission
            from server.service.mission_upload import validate_mission_data
            from sim.airframes import get_airframe

            m = validate_mission_data(dict(mission))
            return Footprint(plan_mission(m, get_airframe(airframe).envelope))  # type: ignore[arg-type]
        except Exception:  # drawing aid only: never break the console
            log.exception("no camera footprint for this mission")
            return None

    def imaged(
        self, t_s: float, p_W_m: Any, q_WB_wxyz: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """``(points (n, 3), normals (n, 3), optical axis (3,))`` of the surface patches
        imaged by a frame at time ``t_s`` from position ``p_W_m`` with attitude
        ``q_WB_wxyz``; ``None`` outside the imaging activities."""
        from sim.rotations import quat_to_rotmat
        from sim.turbine.camera import imaged_mask
        from sim.turbine.metrics import plan_optical_axis_W
        from sim.turbine.surface import SurfacePatches

        t = np.array([float(t_s)])
        if str(self.plan.kinds(t)[0]) not in IMAGING_KINDS:
            return None
        c = np.asarray(p_W_m, dtype=float).reshape(1, 3)
        R = quat_to_rotmat(np.asarray(q_WB_wxyz, dtype=float).reshape(1, 4))
        cam = self.camera
        a = plan_optical_axis_W(self.plan, t, R, cam)
        near = np.asarray(self._tree.query_ball_point(c[0], self.camera.range_m), dtype=int)
        if near.size == 0:
            return np.zeros((0, 3)), np.zeros((0, 3)), a[0]
        pt = self.patches
        sub = SurfacePatches(pt.p_W_m[near], pt.n_W[near], pt.area_m2[near],
                             pt.turbine[near], pt.part[near], pt.blade[near],
                             pt.surface[near], pt.spacing_m)  # fmt: skip
        mask = imaged_mask(sub, c, a, self.camera)
        return sub.p_W_m[mask], sub.n_W[mask], a[0]

    def draw(self, server: viser.ViserServer, snap: Mapping[str, Any] | None) -> int:
        """Draw (or clear) ``/turbines/footprint`` for a snapshot; returns the number of
        imaged patches drawn."""
        got = None
        if snap is not None:
            t, p, q = snap.get("t_s"), snap.get("p_W_m"), snap.get("q_WB_wxyz")
            if t is not None and p is not None and q is not None and None not in p + q:
                got = self.imaged(t, p, q)
        if got is None or len(got[0]) == 0:
            server.scene.remove_by_name("/turbines/footprint")
            return 0
        pts, nrm, axis = got
        assert snap is not None
        c = np.asarray(snap["p_W_m"], dtype=float)
        sc = server.scene
        sc.add_point_cloud("/turbines/footprint/patch",
                           (pts + FOOTPRINT_LIFT_M * nrm).astype(np.float32),
                           FOOTPRINT_COLOR, point_size=FOOTPRINT_POINT_M, precision="float32",
                           point_shape="circle")  # fmt: skip
        d = float(np.median((pts - c) @ axis))
        sc.add_line_segments("/turbines/footprint/cone", view_cone(c, axis, d, self.camera),
                             FOOTPRINT_COLOR, thickness=1.5)  # fmt: skip
        return len(pts)


def view_cone(c_W_m: np.ndarray, axis_W: np.ndarray, depth_m: float, camera: Any) -> np.ndarray:
    """Line segments (n, 2, 3) of the camera's view cone: :data:`CONE_RAYS` rays at the half
    field of view from ``c_W_m`` to the plane ``depth_m`` along the axis, their rim, and
    the axis itself."""
    a = np.asarray(axis_W, dtype=float)
    a = a / np.linalg.norm(a)
    u = np.cross(a, [0.0, 0.0, 1.0] if abs(a[2]) < 0.9 else [1.0, 0.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(a, u)
    r = depth_m * math.tan(camera.half_fov_rad)
    ang = np.linspace(0.0, 2.0 * math.pi, CONE_RAYS, endpoint=False)
    rim = c_W_m + depth_m * a + r * (np.cos(ang)[:, None] * u + np.sin(ang)[:, None] * v)
    rays = [[c_W_m, x] for x in rim]
    ring = [[rim[i], rim[(i + 1) % CONE_RAYS]] for i in range(CONE_RAYS)]
    return np.asarray([*rays, *ring, [c_W_m, c_W_m + depth_m * a]], dtype=np.float32)


def draw(server: viser.ViserServer, mission: Mapping[str, Any] | None) -> int:
    """Draw the mission's turbines under ``/turbines``; returns how many were drawn."""
    server.scene.remove_by_name("/turbines")
    if not mission or mission.get("kind") not in DRAWN_KINDS:
        return 0
    farm = _farm(mission)
    if farm is None:
        return 0
    sc = server.scene
    for i, t in enumerate(farm.turbines):
        p = t.params
        root = f"/turbines/t{i}"
        v, f = geometry.tower(0.5 * p.tower_base_diameter_m, 0.5 * p.tower_top_diameter_m,
                              p.tower_height_m)  # fmt: skip
        sc.add_mesh_simple(f"{root}/tower", v, f, color=TOWER_COLOR, position=tuple(t.base_W_m))
        centre, axes, half = t.nacelle_box()
        sc.add_box(f"{root}/nacelle", color=TOWER_COLOR, dimensions=tuple(2.0 * half),
                   position=tuple(centre), wxyz=_wxyz_from_axes(axes))  # fmt: skip
        sc.add_icosphere(f"{root}/hub", radius=p.hub_radius_m, color=TOWER_COLOR,
                         position=tuple(t.hub_W_m))  # fmt: skip
        segs = [[fr.root_W_m, fr.root_W_m + p.rotor_radius_m * fr.b_W] for fr in t.blade_frames()]
        sc.add_line_segments(f"{root}/blades", np.asarray(segs, dtype=np.float32), BLADE_COLOR,
                             thickness=2.5)  # fmt: skip
        top = t.tower_top_W_m + np.array([0.0, 0.0, 8.0])
        sc.add_label(f"{root}/label", t.name, position=tuple(top))
    return len(farm.turbines)
