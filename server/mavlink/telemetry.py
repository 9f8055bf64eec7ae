"""Telemetry messages of one vehicle from the service's snapshot (:mod:`server.realtime.snapshot`).

Each builder takes a :class:`VehicleView` (the snapshot plus the vehicle's state) and
returns one pymavlink message; :data:`DEFAULT_RATES_HZ` are the standard rates (PX4's
normal-link rates, rounded), changed per message by SET_MESSAGE_INTERVAL. Frame and unit
conversions are all in :mod:`server.mavlink.frames`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Final

import numpy as np
from pymavlink.dialects.v20 import ardupilotmega as mav

from server.mavlink.frames import Home, attitude_ned_frd, enu_to_ned, rates_frd
from sim.airframes import MavlinkIdentity

GROUND_PHASES: Final = frozenset({"ground", "landed", None})


@dataclass
class VehicleView:
    """What the telemetry builders read: snapshot + vehicle state (SI units, ENU)."""

    time_boot_ms: int
    snap: dict[str, Any]
    home: Home
    mav_type: int
    armed: bool
    flying_mission: bool
    n_rotors: int
    battery_V: float
    battery_remaining: float  # fraction 0..1
    consumed_mAh: float
    mission_seq: int
    mission_total: int
    rest_height_m: float

    # ---------------------------------------------------------------- derived
    def p(self) -> list[float]:
        p = self.snap.get("p_W_m")
        return [float(c or 0.0) for c in p] if p else [0.0, 0.0, self.rest_height_m]

    def v(self) -> list[float]:
        v = self.snap.get("v_W_mps")
        return [float(c or 0.0) for c in v] if v else [0.0, 0.0, 0.0]

    def q(self) -> list[float]:
        q = self.snap.get("q_WB_wxyz")
        if q and all(c is not None for c in q):
            return [float(c) for c in q]
        return [1.0, 0.0, 0.0, 0.0]

    def w(self) -> list[float]:
        w = self.snap.get("w_B_radps")
        return [float(c or 0.0) for c in w] if w else [0.0, 0.0, 0.0]

    def height_m(self) -> float:
        """Height of the body above its rest height (0 on the ground), m."""
        return self.p()[2] - self.rest_height_m

    def power_W(self) -> float:
        pw = self.snap.get("power_W")
        return float(pw) if pw is not None else 0.0

    def phase(self) -> str | None:
        ph = self.snap.get("phase")
        return str(ph) if ph is not None else None

    def tilt_rad(self) -> float:
        """Angle of the thrust axis k_B from vertical (0 hover, pi/2 wing-borne)."""
        _w, x, y, _z = self.q()
        kz = 1.0 - 2.0 * (x * x + y * y)
        return math.acos(max(-1.0, min(1.0, kz)))


def landed_state(v: VehicleView) -> int:
    ph = v.phase()
    if ph in GROUND_PHASES:
        return mav.MAV_LANDED_STATE_ON_GROUND
    if ph == "takeoff":
        return mav.MAV_LANDED_STATE_TAKEOFF
    if ph == "landing":
        return mav.MAV_LANDED_STATE_LANDING
    return mav.MAV_LANDED_STATE_IN_AIR


def vtol_state(v: VehicleView) -> int:
    """The flight's regime (snapshot ``regime``, from the airframe's session) as
    MAV_VTOL_STATE (:meth:`sim.airframes.base.MavlinkIdentity.vtol_state`); MC on the
    ground. Snapshots without a regime (replays): MC below 30 deg of tilt of k, FW above
    60 deg, in between a transition (towards FW above 5 m/s of horizontal speed)."""
    regime = v.snap.get("regime")
    if landed_state(v) == mav.MAV_LANDED_STATE_ON_GROUND:
        return mav.MAV_VTOL_STATE_MC
    if regime is not None:
        return MavlinkIdentity.vtol_state(str(regime))
    tilt = math.degrees(v.tilt_rad())
    if landed_state(v) == mav.MAV_LANDED_STATE_ON_GROUND or tilt < 30.0:
        return mav.MAV_VTOL_STATE_MC
    if tilt > 60.0:
        return mav.MAV_VTOL_STATE_FW
    speed = math.hypot(*v.v()[:2])
    return (
        mav.MAV_VTOL_STATE_TRANSITION_TO_FW if speed > 5.0 else mav.MAV_VTOL_STATE_TRANSITION_TO_MC
    )


def heartbeat(v: VehicleView) -> Any:
    base = mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | mav.MAV_MODE_FLAG_AUTO_ENABLED
    base |= mav.MAV_MODE_FLAG_GUIDED_ENABLED | mav.MAV_MODE_FLAG_STABILIZE_ENABLED
    if v.armed:
        base |= mav.MAV_MODE_FLAG_SAFETY_ARMED
    in_air = landed_state(v) != mav.MAV_LANDED_STATE_ON_GROUND
    status = mav.MAV_STATE_ACTIVE if (v.armed and in_air) else mav.MAV_STATE_STANDBY
    return mav.MAVLink_heartbeat_message(v.mav_type, mav.MAV_AUTOPILOT_GENERIC, base, 0, status, 3)


def attitude(v: VehicleView) -> Any:
    a = attitude_ned_frd(v.q())
    p, q, r = rates_frd(v.w())
    return mav.MAVLink_attitude_message(v.time_boot_ms, a.roll_rad, a.pitch_rad, a.yaw_rad, p, q, r)


def attitude_quaternion(v: VehicleView) -> Any:
    a = attitude_ned_frd(v.q())
    p, q, r = rates_frd(v.w())
    return mav.MAVLink_attitude_quaternion_message(v.time_boot_ms, *a.q_wxyz, p, q, r, [1, 0, 0, 0])


def local_position_ned(v: VehicleView) -> Any:
    x, y, z = enu_to_ned(v.p())
    vx, vy, vz = enu_to_ned(v.v())
    return mav.MAVLink_local_position_ned_message(v.time_boot_ms, x, y, z, vx, vy, vz)


def global_position_int(v: VehicleView) -> Any:
    p = v.p()
    lat, lon, alt = v.home.to_global([p[0], p[1], v.height_m()])
    vn, ve, vd = enu_to_ned(v.v())
    hdg = round(math.degrees(attitude_ned_frd(v.q()).yaw_rad) % 360.0 * 100) % 36000
    return mav.MAVLink_global_position_int_message(
        v.time_boot_ms,
        lat,
        lon,
        alt,
        round(v.height_m() * 1e3),
        _i16(vn * 100),
        _i16(ve * 100),
        _i16(vd * 100),
        hdg,
    )


def gps_raw_int(v: VehicleView) -> Any:
    p = v.p()
    lat, lon, alt = v.home.to_global([p[0], p[1], v.height_m()])
    vel = math.hypot(*v.v()[:2])
    cog = round(math.degrees(math.atan2(v.v()[0], v.v()[1])) % 360.0 * 100) % 36000
    return mav.MAVLink_gps_raw_int_message(
        v.time_boot_ms * 1000,
        mav.GPS_FIX_TYPE_3D_FIX,
        lat,
        lon,
        alt,
        70,
        100,
        min(65534, round(vel * 100)),
        cog,
        14,
    )


def vfr_hud(v: VehicleView) -> Any:
    air = v.snap.get("airspeed_mps")
    gs = math.hypot(*v.v()[:2])
    hdg = round(math.degrees(attitude_ned_frd(v.q()).yaw_rad)) % 360
    thr = min(100, round(100.0 * v.power_W() / 400.0)) if v.armed else 0
    alt = v.home.alt_m + v.height_m()
    return mav.MAVLink_vfr_hud_message(
        float(air) if air is not None else gs, gs, hdg, thr, alt, v.v()[2]
    )


_SENSORS: Final = (
    mav.MAV_SYS_STATUS_SENSOR_3D_GYRO
    | mav.MAV_SYS_STATUS_SENSOR_3D_ACCEL
    | mav.MAV_SYS_STATUS_SENSOR_3D_MAG
    | mav.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
    | mav.MAV_SYS_STATUS_SENSOR_GPS
    | mav.MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL
    | mav.MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION
    | mav.MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL
    | mav.MAV_SYS_STATUS_SENSOR_Z_ALTITUDE_CONTROL
    | mav.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
    | mav.MAV_SYS_STATUS_SENSOR_BATTERY
)


def sys_status(v: VehicleView) -> Any:
    current_cA = round(100.0 * v.power_W() / v.battery_V) if v.battery_V > 0 else -1
    return mav.MAVLink_sys_status_message(
        _SENSORS,
        _SENSORS,
        _SENSORS,
        100,
        round(v.battery_V * 1000),
        min(32767, current_cA),
        round(100 * v.battery_remaining),
        0,
        0,
        0,
        0,
        0,
        0,
    )


def battery_status(v: VehicleView) -> Any:
    cells = [65535] * 10
    cells[0] = round(v.battery_V * 1000)
    current_cA = round(100.0 * v.power_W() / v.battery_V) if v.battery_V > 0 else -1
    return mav.MAVLink_battery_status_message(
        0,
        mav.MAV_BATTERY_FUNCTION_ALL,
        mav.MAV_BATTERY_TYPE_LIPO,
        2500,
        cells,
        min(32767, current_cA),
        round(v.consumed_mAh),
        -1,
        round(100 * v.battery_remaining),
    )


def extended_sys_state(v: VehicleView) -> Any:
    return mav.MAVLink_extended_sys_state_message(vtol_state(v), landed_state(v))


def home_position(v: VehicleView) -> Any:
    lat, lon = v.home.lat_lon_e7()
    return mav.MAVLink_home_position_message(
        lat,
        lon,
        round(v.home.alt_m * 1e3),
        0.0,
        0.0,
        0.0,
        [1, 0, 0, 0],
        0.0,
        0.0,
        0.0,
        v.time_boot_ms * 1000,
    )


def mission_current(v: VehicleView) -> Any:
    state = (
        mav.MISSION_STATE_NO_MISSION
        if v.mission_total == 0
        else (mav.MISSION_STATE_ACTIVE if v.flying_mission else mav.MISSION_STATE_NOT_STARTED)
    )
    return mav.MAVLink_mission_current_message(v.mission_seq, v.mission_total, state, 0)


def wind_cov(v: VehicleView) -> Any:
    w = v.snap.get("wind_W_mps")
    wn, we, wd = enu_to_ned([float(c or 0.0) for c in w]) if w else (0.0, 0.0, 0.0)
    alt = v.home.alt_m + v.height_m()
    return mav.MAVLink_wind_cov_message(v.time_boot_ms * 1000, wn, we, wd, 0.0, 0.0, alt, 0.0, 0.0)


def esc_status(v: VehicleView) -> Any:
    """Rotor speeds (rpm) and motor voltages (cV) of the first four rotors
    (ESC_TELEMETRY_1_TO_4, the ESC report MAVProxy and QGC show)."""
    rot = v.snap.get("rotor_radps") or []
    volts = v.snap.get("motor_V") or []
    rpm = [min(65535, round(abs(float(r or 0.0)) * 60.0 / (2.0 * math.pi))) for r in rot[:4]]
    vol = [min(65535, round(abs(float(u or 0.0)) * 100.0)) for u in volts[:4]]
    rpm += [0] * (4 - len(rpm))
    vol += [0] * (4 - len(vol))
    return mav.MAVLink_esc_telemetry_1_to_4_message([0] * 4, vol, [0] * 4, [0] * 4, rpm, [0] * 4)


def _i16(x: float) -> int:
    return int(np.clip(round(x), -32768, 32767))


Builder = Callable[[VehicleView], Any]
BUILDERS: Final[dict[int, Builder]] = {
    mav.MAVLINK_MSG_ID_HEARTBEAT: heartbeat,
    mav.MAVLINK_MSG_ID_SYS_STATUS: sys_status,
    mav.MAVLINK_MSG_ID_ATTITUDE: attitude,
    mav.MAVLINK_MSG_ID_ATTITUDE_QUATERNION: attitude_quaternion,
    mav.MAVLINK_MSG_ID_LOCAL_POSITION_NED: local_position_ned,
    mav.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: global_position_int,
    mav.MAVLINK_MSG_ID_GPS_RAW_INT: gps_raw_int,
    mav.MAVLINK_MSG_ID_VFR_HUD: vfr_hud,
    mav.MAVLINK_MSG_ID_BATTERY_STATUS: battery_status,
    mav.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: extended_sys_state,
    mav.MAVLINK_MSG_ID_HOME_POSITION: home_position,
    mav.MAVLINK_MSG_ID_MISSION_CURRENT: mission_current,
    mav.MAVLINK_MSG_ID_WIND_COV: wind_cov,
    mav.MAVLINK_MSG_ID_ESC_TELEMETRY_1_TO_4: esc_status,
}
"""Message id -> builder, for streaming and REQUEST_MESSAGE."""

DEFAULT_RATES_HZ: Final[dict[int, float]] = {
    mav.MAVLINK_MSG_ID_HEARTBEAT: 1.0,
    mav.MAVLINK_MSG_ID_SYS_STATUS: 1.0,
    mav.MAVLINK_MSG_ID_ATTITUDE: 20.0,
    mav.MAVLINK_MSG_ID_ATTITUDE_QUATERNION: 10.0,
    mav.MAVLINK_MSG_ID_LOCAL_POSITION_NED: 10.0,
    mav.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: 10.0,
    mav.MAVLINK_MSG_ID_GPS_RAW_INT: 2.0,
    mav.MAVLINK_MSG_ID_VFR_HUD: 4.0,
    mav.MAVLINK_MSG_ID_BATTERY_STATUS: 1.0,
    mav.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: 2.0,
    mav.MAVLINK_MSG_ID_HOME_POSITION: 0.5,
    mav.MAVLINK_MSG_ID_MISSION_CURRENT: 1.0,
    mav.MAVLINK_MSG_ID_WIND_COV: 1.0,
    mav.MAVLINK_MSG_ID_ESC_TELEMETRY_1_TO_4: 2.0,
}
