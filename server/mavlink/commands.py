"""COMMAND_LONG / COMMAND_INT handling: every command gets one COMMAND_ACK.

Supported (anything else is acknowledged ``MAV_RESULT_UNSUPPORTED``):

- ``COMPONENT_ARM_DISARM`` (400): arm / disarm (disarm in the air is denied);
- ``MISSION_START`` (300), ``DO_SET_MODE`` (176) to PX4-style AUTO.MISSION (MAVSDK's
  ``start_mission``): start a live flight of the uploaded plan through the service;
- ``DO_PAUSE_CONTINUE`` (193), ``DO_SET_MODE`` to AUTO.LOITER: pause / continue
  (the service freezes and resumes the flight's clock; during a farm, the whole farm's);
- ``DO_FLIGHTTERMINATION`` (185, param1 > 0.5): abort the flight, or the farm, now;
- a farm (a turbine-inspection plan with ``MIS_FARM_VEH`` >= 2) is started by
  ``MISSION_START`` as a flight is; during it, land and re-plans of system 1 are
  ``DENIED`` (its sorties are systems 2, 3, ...: command those), and so is disarming;
- ``NAV_LAND`` (21), ``NAV_VTOL_LAND`` (85): the service's land-now (smooth stop and a
  vertical landing where the vehicle is);
- ``SET_MESSAGE_INTERVAL`` (511), ``REQUEST_MESSAGE`` (512), the older
  ``REQUEST_AUTOPILOT_CAPABILITIES`` (520) and ``REQUEST_PROTOCOL_VERSION`` (519);
- ``NAV_RETURN_TO_LAUNCH`` (20), ``DO_REPOSITION`` (192), ``DO_ORBIT`` (34): re-plan the
  rest of the flight (:mod:`server.mavlink.divert`): smooth stop, fly home / to the point /
  the orbit (param1 radius, > 0 clockwise; param2 speed; param4 laps, default 1), hover,
  land there (a flight's length is fixed at its start: every re-plan ends on the ground);
  position from COMMAND_INT x/y (degE7, frame for z) or COMMAND_LONG param5/6 (deg) and
  param7 (AMSL); lat = lon = 0: here; NaN altitude: keep;
- ``NAV_TAKEOFF`` (22), ``NAV_VTOL_TAKEOFF`` (84): when armed and on the ground, a live
  flight that climbs vertically where the vehicle stands to param7 (COMMAND_LONG: AMSL;
  COMMAND_INT: z in its frame; NaN: ``MIS_TKO_ALT``), hovers ``MIS_TKO_HOVER_S`` and then
  lands there unless re-planned first (:meth:`Vehicle.takeoff`); a take-off position more
  than 1 m from where the vehicle stands is ``DENIED``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace
from typing import Any, Final

from pymavlink.dialects.v20 import ardupilotmega as mav

from server.mavlink.divert import Limits, Tail, go_to_then_land, orbit_then_land
from server.mavlink.mission_items import AMSL_FRAMES
from server.mavlink.protocol_version import MSG_ID as PROTOCOL_VERSION_ID
from server.mavlink.vehicle import Vehicle

PX4_MAIN_AUTO: Final = 4
PX4_SUB_LOITER: Final = 3
PX4_SUB_MISSION: Final = 4
INT32_MAX: Final = 2**31 - 1

TAKEOFF_COMMANDS: Final = frozenset({mav.MAV_CMD_NAV_TAKEOFF, mav.MAV_CMD_NAV_VTOL_TAKEOFF})
TAKEOFF_POS_TOL_M: Final = 1.0
"""A take-off position farther than this from where the vehicle stands is refused, m."""


class CommandHandler:
    """Executes commands on one vehicle.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    set_interval : callable
        ``set_interval(msg_id, interval_us) -> bool`` (SET_MESSAGE_INTERVAL semantics).
    send_now : callable
        ``send_now(msg_id, peer) -> bool``: send one message now (REQUEST_MESSAGE).
    note : callable
        ``note(text, severity)``: STATUSTEXT.
    """

    def __init__(
        self,
        vehicle: Vehicle,
        set_interval: Callable[[int, float], bool],
        send_now: Callable[[int, Any], bool],
        note: Callable[[str, int], None],
    ) -> None:
        self.vehicle = vehicle
        self.set_interval = set_interval
        self.send_now = send_now
        self.note = note

    def handle(self, m: Any, peer: Any) -> int:
        """Run one COMMAND_LONG or COMMAND_INT; returns the MAV_RESULT for its ACK."""
        cmd = int(m.command)
        p = [float(m.param1), float(m.param2), float(m.param3), float(m.param4)]
        v = self.vehicle
        if cmd == mav.MAV_CMD_COMPONENT_ARM_DISARM:
            if p[0] not in (0.0, 1.0):
                return mav.MAV_RESULT_DENIED
            return v.arm(p[0] == 1.0)
        if cmd == mav.MAV_CMD_MISSION_START:
            return self._result(v.start_mission())
        if cmd == mav.MAV_CMD_DO_SET_MODE:
            main, sub = round(p[1]), round(p[2])
            if main == PX4_MAIN_AUTO and sub == PX4_SUB_MISSION:
                if v.flying:  # a flight or a farm: continue it
                    return self._result(v.pause(False))
                return self._result(v.start_mission())
            if main == PX4_MAIN_AUTO and sub == PX4_SUB_LOITER:
                return self._result(v.pause(True))
            return mav.MAV_RESULT_UNSUPPORTED
        if cmd == mav.MAV_CMD_DO_PAUSE_CONTINUE:
            return self._result(v.pause(p[0] == 0.0))
        if cmd == mav.MAV_CMD_DO_FLIGHTTERMINATION:
            if p[0] <= 0.5:
                return mav.MAV_RESULT_ACCEPTED  # "do not terminate": nothing to do
            return self._result(v.terminate())
        if cmd in (mav.MAV_CMD_NAV_LAND, mav.MAV_CMD_NAV_VTOL_LAND):
            return self._result(v.land())
        if cmd == mav.MAV_CMD_SET_MESSAGE_INTERVAL:
            if not math.isfinite(p[0]) or not math.isfinite(p[1]):
                return mav.MAV_RESULT_DENIED
            ok = self.set_interval(int(p[0]), p[1])
            return mav.MAV_RESULT_ACCEPTED if ok else mav.MAV_RESULT_DENIED
        if cmd == mav.MAV_CMD_REQUEST_MESSAGE:
            if not math.isfinite(p[0]):
                return mav.MAV_RESULT_DENIED
            ok = self.send_now(int(p[0]), peer)
            return mav.MAV_RESULT_ACCEPTED if ok else mav.MAV_RESULT_UNSUPPORTED
        if cmd == mav.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES:
            self.send_now(mav.MAVLINK_MSG_ID_AUTOPILOT_VERSION, peer)
            return mav.MAV_RESULT_ACCEPTED
        if cmd == mav.MAV_CMD_REQUEST_PROTOCOL_VERSION:
            self.send_now(PROTOCOL_VERSION_ID, peer)
            return mav.MAV_RESULT_ACCEPTED
        if cmd == mav.MAV_CMD_NAV_RETURN_TO_LAUNCH:
            return self._result(v.divert(lambda lim: go_to_then_land((0.0, 0.0), None, lim, 0.0)))
        if cmd in (mav.MAV_CMD_DO_REPOSITION, mav.MAV_CMD_DO_ORBIT):
            return self._reposition_or_orbit(m, cmd, p)
        if cmd in TAKEOFF_COMMANDS:
            xy, h = self._target(m)
            here = v.view().p()[:2]
            if xy is not None and math.dist(xy, here) > TAKEOFF_POS_TOL_M:
                return self._result(
                    (mav.MAV_RESULT_DENIED, "takeoff: the vehicle takes off where it stands")
                )
            return self._result(v.takeoff(h))
        return mav.MAV_RESULT_UNSUPPORTED

    def _target(self, m: Any) -> tuple[tuple[float, float] | None, float | None]:
        """Horizontal target (ENU, m; None: here) and height above home (None: keep)."""
        home = self.vehicle.home
        if m.get_type() == "COMMAND_INT":
            x, y, z, amsl = int(m.x), int(m.y), float(m.z), m.frame in AMSL_FRAMES
            xy = None if (x == 0 and y == 0) or INT32_MAX in (x, y) else home.to_enu(x, y)
        else:
            lat, lon, z, amsl = float(m.param5), float(m.param6), float(m.param7), True
            ok = math.isfinite(lat) and math.isfinite(lon) and (lat, lon) != (0.0, 0.0)
            xy = home.to_enu(round(lat * 1e7), round(lon * 1e7)) if ok else None
        h = None if not math.isfinite(z) else (z - home.alt_m if amsl else z)
        return xy, h

    def _reposition_or_orbit(self, m: Any, cmd: int, p: list[float]) -> int:
        v = self.vehicle
        xy, h = self._target(m)
        here = v.view().p()[:2]
        if cmd == mav.MAV_CMD_DO_REPOSITION:
            goal = xy if xy is not None else (here[0], here[1])
            speed = p[0]

            def tail(lim: Limits) -> Tail:
                if math.isfinite(speed) and speed > 0:
                    lim = replace(lim, speed_mps=speed)
                return go_to_then_land(goal, h, lim, 0.0)

            return self._result(v.divert(tail))
        radius, speed, laps = p[0], p[1], p[3]
        center = xy if xy is not None else (here[0], here[1])
        n = int(laps) if math.isfinite(laps) and laps >= 1 else 1

        def orbit(lim: Limits) -> Tail:
            if math.isfinite(speed) and speed > 0:
                lim = replace(lim, speed_mps=speed)
            return orbit_then_land(center, radius, h, n, lim, 0.0)

        return self._result(v.divert(orbit))

    def _result(self, r: tuple[int, str]) -> int:
        """The result code; its text as STATUSTEXT (a refusal's reason as a warning, an
        accepted command's deferred action, e.g. "landing after the back-transition, at
        t = 23.4 s", as info)."""
        code, text = r
        if text:
            sev = (
                mav.MAV_SEVERITY_INFO
                if code == mav.MAV_RESULT_ACCEPTED
                else mav.MAV_SEVERITY_WARNING
            )
            self.note(text[:50], sev)
        return code
