"""One MAVLink system on the endpoint's socket: a full vehicle of its own.

Each live flight of the server is one system (docs/mavlink.md, "A fleet"): its own system
id, its own encoder (``srcSystem``, signed if keyed), parameters, plan and mission protocol,
command handler and telemetry stream schedule. System 1 is the endpoint's own vehicle; the
others are the flights started elsewhere (REST, the console), adopted by
:class:`server.mavlink.fleet.SystemRegistry`, and take the same commands and transfers on
their own flight only. What used to be the endpoint's single vehicle (stream schedule,
SET_MESSAGE_INTERVAL, REQUEST_MESSAGE, the parameter protocol) lives here unchanged.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any, Final

from pymavlink.dialects.v20 import ardupilotmega as mav

from server.mavlink.commands import CommandHandler
from server.mavlink.mission_protocol import MissionProtocol, Peer
from server.mavlink.protocol_version import MSG_ID as PROTOCOL_VERSION_ID
from server.mavlink.protocol_version import protocol_version
from server.mavlink.telemetry import BUILDERS, DEFAULT_RATES_HZ
from server.mavlink.vehicle import Vehicle

CAPABILITIES: Final = (
    mav.MAV_PROTOCOL_CAPABILITY_MISSION_INT
    | mav.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
    | mav.MAV_PROTOCOL_CAPABILITY_MAVLINK2
    | mav.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT
    | mav.MAV_PROTOCOL_CAPABILITY_SET_ATTITUDE_TARGET
)
FLEET_RATES_HZ: Final = {
    mav.MAVLINK_MSG_ID_HEARTBEAT: 1.0,
    mav.MAVLINK_MSG_ID_SYS_STATUS: 1.0,
    mav.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: 1.0,
    mav.MAVLINK_MSG_ID_MISSION_CURRENT: 1.0,
    mav.MAVLINK_MSG_ID_BATTERY_STATUS: 1.0,
    mav.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: 4.0,
    mav.MAVLINK_MSG_ID_ATTITUDE: 4.0,
}
"""Default stream of systems 2.. (13 messages a second; SET_MESSAGE_INTERVAL changes it):
20 systems at system 1's full rate would be most of the endpoint's time."""

FLEET_UPDATE_PERIOD_S: Final = 0.05
"""Systems 2.. poll their flight at 20 Hz (faster than any of their streams)."""

SendRaw = Callable[[bytes, Iterable[Peer]], None]


class Sink:
    """File-like object that collects what pymavlink's ``send`` writes."""

    def __init__(self) -> None:
        self.buf = b""

    def write(self, data: bytes) -> None:
        self.buf += bytes(data)


class VehicleSystem:
    """One system: vehicle, mission protocol, commands, encoder, stream schedule, params.

    Parameters
    ----------
    vehicle : Vehicle
        Its vehicle (``vehicle.system_id`` is the system id).
    send_raw : callable
        ``send_raw(packet, peers)``: the endpoint's socket (and tlogs).
    peers : callable
        Every peer a broadcast goes to.
    clock : Clock-like
        ``now()`` of the endpoint (stream schedule, mission-protocol timeouts).
    rates_hz : mapping, optional
        Default message rates (system 1: :data:`~server.mavlink.telemetry.DEFAULT_RATES_HZ`;
        others: :data:`FLEET_RATES_HZ`).
    setup_signing : callable, optional
        Called with the encoder when the endpoint signs.
    update_period_s : float
        Least time between two polls of the flight (progress, state), s: 0 (every endpoint
        tick) for system 1; systems 2.. poll at :data:`FLEET_UPDATE_PERIOD_S`.
    """

    def __init__(
        self,
        vehicle: Vehicle,
        send_raw: SendRaw,
        peers: Callable[[], list[Peer]],
        clock: Any,
        rates_hz: dict[int, float] | None = None,
        setup_signing: Callable[[Any], None] | None = None,
        update_period_s: float = 0.0,
    ) -> None:
        self.vehicle = vehicle
        self.update_period_s = update_period_s
        self._next_update_s = -1.0
        self.system_id = vehicle.system_id
        self.clock = clock
        self._send_raw = send_raw
        self._peers = peers
        self._sink = Sink()
        self.mav = mav.MAVLink(self._sink, srcSystem=self.system_id, srcComponent=1)
        if setup_signing is not None:
            setup_signing(self.mav)
        self.default_rates_hz = dict(DEFAULT_RATES_HZ if rates_hz is None else rates_hz)
        self.missions = MissionProtocol(vehicle, self.send_to, self.note, clock)
        self.commands = CommandHandler(vehicle, self.set_interval, self.send_now, self.note)
        self.intervals_s: dict[int, float] = {
            k: 1.0 / hz for k, hz in self.default_rates_hz.items()
        }
        self._next_s: dict[int, float] = {}

    # ------------------------------------------------------------------ sending
    def encode(self, msg: Any) -> bytes:
        self._sink.buf = b""
        self.mav.send(msg)
        return self._sink.buf

    def send_to(self, msg: Any, peer: Peer) -> None:
        self._send_raw(self.encode(msg), [peer])

    def broadcast(self, msg: Any) -> None:
        self._send_raw(self.encode(msg), self._peers())

    def note(self, text: str, severity: int = mav.MAV_SEVERITY_INFO) -> None:
        """STATUSTEXT from this system to every peer."""
        self.broadcast(mav.MAVLink_statustext_message(severity, text[:50].encode(), 0, 0))

    def _flush_notes(self) -> None:
        """The vehicle's queued STATUSTEXTs (a farm's state changes), to every peer."""
        for text, severity in self.vehicle.take_notes():
            self.note(text, severity)

    def set_interval(self, msg_id: int, interval_us: float) -> bool:
        """SET_MESSAGE_INTERVAL: -1 stops, 0 restores the default, > 0 sets the period."""
        if msg_id not in BUILDERS:
            return False
        if interval_us == -1:
            self.intervals_s.pop(msg_id, None)
        elif interval_us == 0:
            hz = self.default_rates_hz.get(msg_id)
            if hz is None:
                self.intervals_s.pop(msg_id, None)
            else:
                self.intervals_s[msg_id] = 1.0 / hz
        elif interval_us > 0:
            self.intervals_s[msg_id] = max(0.01, interval_us * 1e-6)
        else:
            return False
        self._next_s.pop(msg_id, None)
        return True

    def send_now(self, msg_id: int, peer: Peer) -> bool:
        """REQUEST_MESSAGE: one message now to ``peer``."""
        if msg_id == mav.MAVLINK_MSG_ID_AUTOPILOT_VERSION:
            self.send_to(self.autopilot_version(), peer)
        elif msg_id == PROTOCOL_VERSION_ID:
            self.send_to(protocol_version(), peer)
        elif msg_id in BUILDERS:
            self.send_to(BUILDERS[msg_id](self.vehicle.view()), peer)
        else:
            return False
        return True

    def autopilot_version(self) -> Any:
        return mav.MAVLink_autopilot_version_message(
            CAPABILITIES, 0x01000000, 0, 0, 0, [0] * 8, [0] * 8, [0] * 8, 0, 0,
            self.system_id, [0] * 18,
        )  # fmt: skip

    # ------------------------------------------------------------------ receiving
    def handle(self, m: Any, peer: Peer) -> None:
        """One message addressed to this system (commands get exactly one ACK)."""
        t = m.get_type()
        if t in ("COMMAND_LONG", "COMMAND_INT"):
            try:
                result = self.commands.handle(m, peer)
            except Exception:  # still one ACK per command
                result = mav.MAV_RESULT_FAILED
                self.send_to(self._ack(m, result), peer)
                raise
            self.send_to(self._ack(m, result), peer)
            self._flush_notes()  # e.g. "farm planning": right after its ACK
        elif self.missions.handle(m, peer):
            return
        elif t == "PARAM_REQUEST_LIST":
            for i in range(len(self.vehicle.params)):
                self.send_to(self._param_msg(i), peer)
        elif t == "PARAM_REQUEST_READ":
            self._param_read(m, peer)
        elif t == "PARAM_SET":
            name = _param_name(m.param_id)
            p = self.vehicle.params
            if p.get(name) is None or (self.vehicle.flying and name.startswith("TWIN_AIRFRAME")):
                return  # unknown parameter: no PARAM_VALUE (the protocol's "no such id")
            if not p.set(name, float(m.param_value)):
                self.note(f"param {name}: value refused", mav.MAV_SEVERITY_WARNING)
            self.broadcast(self._param_msg(p.index(name)))

    @staticmethod
    def _ack(m: Any, result: int) -> Any:
        return mav.MAVLink_command_ack_message(
            m.command, result, 0, 0, m.get_srcSystem(), m.get_srcComponent()
        )

    def _param_read(self, m: Any, peer: Peer) -> None:
        p = self.vehicle.params
        if m.param_index >= 0:
            if p.by_index(int(m.param_index)) is not None:
                self.send_to(self._param_msg(int(m.param_index)), peer)
            return
        name = _param_name(m.param_id)
        if p.get(name) is not None:
            self.send_to(self._param_msg(p.index(name)), peer)

    def _param_msg(self, i: int) -> Any:
        p = self.vehicle.params
        row = p.by_index(i)
        assert row is not None
        return mav.MAVLink_param_value_message(
            row.name.encode(), row.value, mav.MAV_PARAM_TYPE_REAL32, len(p), i
        )

    # ------------------------------------------------------------------ timers
    def stream(self, now: float) -> None:
        """Mission-protocol retries, items reached, and the messages due at ``now``."""
        self.missions.poll()
        if now >= self._next_update_s:
            self._next_update_s = now + self.update_period_s
            for seq in self.vehicle.update():
                self.broadcast(mav.MAVLink_mission_item_reached_message(seq))
            self._flush_notes()
        due = [
            (k, p, self._next_s.get(k, 0.0))
            for k, p in self.intervals_s.items()
            if now >= self._next_s.get(k, 0.0)
        ]
        if not due:
            return
        view = self.vehicle.view()
        peers = self._peers()
        for msg_id, period, t_due in due:
            self._send_raw(self.encode(BUILDERS[msg_id](view)), peers)
            self._next_s[msg_id] = max(t_due + period, now) if t_due else now + period


def _param_name(raw: Any) -> str:
    if isinstance(raw, bytes):
        raw = raw.decode("ascii", errors="replace")
    return str(raw).split("\0", 1)[0]
