"""The MAVLink mission protocol, vehicle side (upload, download, clear, set current).

Follows https://mavlink.io/en/services/mission.html: an upload starts with MISSION_COUNT;
the vehicle asks for each item with MISSION_REQUEST_INT, re-asks after
:data:`ITEM_TIMEOUT_S` without an answer, gives up after :data:`MAX_RETRIES` (MISSION_ACK
``MAV_MISSION_OPERATION_CANCELLED``) and ends with a MISSION_ACK carrying the result of
the conversion (``MAV_MISSION_ACCEPTED`` or the refusal's code). A download answers
MISSION_REQUEST_LIST with MISSION_COUNT and each MISSION_REQUEST_INT with a
MISSION_ITEM_INT (legacy MISSION_REQUEST with MISSION_ITEM), echoing the stored items.
Only plain missions (``mission_type`` 0) are kept; geofence and rally lists are empty and
an upload of a non-empty one is refused as unsupported.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Final

from pymavlink.dialects.v20 import ardupilotmega as mav

from server.mavlink.mission_convert import PlanRefusedError
from server.mavlink.mission_items import MissionItem
from server.mavlink.vehicle import Vehicle
from server.realtime.clock import WALL_CLOCK, Clock

ITEM_TIMEOUT_S: Final = 1.5
"""Time to wait for a requested item before asking again (the protocol's default)."""
MAX_RETRIES: Final = 5
"""Re-requests of one item before the upload is cancelled."""
MAX_ITEMS: Final = 1000
"""Largest plan accepted (MISSION_COUNT beyond it: MAV_MISSION_NO_SPACE)."""

Peer = tuple[str, int]
Send = Callable[[Any, Peer], None]
Note = Callable[[str, int], None]


@dataclass
class _Upload:
    peer: Peer
    sysid: int
    compid: int
    count: int
    items: list[MissionItem] = field(default_factory=list)
    last_s: float = 0.0
    retries: int = 0


class MissionProtocol:
    """Mission transfers of one vehicle.

    Parameters
    ----------
    vehicle : Vehicle
        Holds the plan.
    send : callable
        ``send(message, peer)``: send one message to one peer.
    note : callable
        ``note(text, severity)``: STATUSTEXT to every ground station.
    """

    def __init__(self, vehicle: Vehicle, send: Send, note: Note, clock: Clock = WALL_CLOCK) -> None:
        self.vehicle = vehicle
        self.clock = clock
        self.send = send
        self.note = note
        self.upload: _Upload | None = None

    def _ack(self, peer: Peer, m: Any, result: int, mission_type: int = 0) -> None:
        self.send(
            mav.MAVLink_mission_ack_message(
                m.get_srcSystem(), m.get_srcComponent(), result, mission_type
            ),
            peer,
        )

    def _request(self, up: _Upload, seq: int) -> None:
        self.send(mav.MAVLink_mission_request_int_message(up.sysid, up.compid, seq, 0), up.peer)
        up.last_s = self.clock.now()

    # ------------------------------------------------------------------ dispatch
    def handle(self, m: Any, peer: Peer) -> bool:
        """Handle one mission-protocol message; returns whether it was one."""
        t = m.get_type()
        if t == "MISSION_COUNT":
            self._count(m, peer)
        elif t in ("MISSION_ITEM_INT", "MISSION_ITEM"):
            self._item(m, peer)
        elif t == "MISSION_REQUEST_LIST":
            n = len(self.vehicle.items) if getattr(m, "mission_type", 0) == 0 else 0
            self.send(
                mav.MAVLink_mission_count_message(
                    m.get_srcSystem(), m.get_srcComponent(), n, getattr(m, "mission_type", 0)
                ),
                peer,
            )
        elif t in ("MISSION_REQUEST_INT", "MISSION_REQUEST"):
            self._send_item(m, peer, legacy=(t == "MISSION_REQUEST"))
        elif t == "MISSION_CLEAR_ALL":
            try:
                if getattr(m, "mission_type", 0) in (0, mav.MAV_MISSION_TYPE_ALL):
                    self.vehicle.clear_plan()
                self._ack(peer, m, mav.MAV_MISSION_ACCEPTED, getattr(m, "mission_type", 0))
            except PlanRefusedError as e:
                self._ack(peer, m, e.code, getattr(m, "mission_type", 0))
        elif t == "MISSION_SET_CURRENT":
            self._set_current(m, peer)
        elif t == "MISSION_ACK":
            pass  # end of a download
        else:
            return False
        return True

    def _count(self, m: Any, peer: Peer) -> None:
        mtype = getattr(m, "mission_type", 0)
        if mtype != 0:
            self._ack(
                peer,
                m,
                mav.MAV_MISSION_ACCEPTED if m.count == 0 else mav.MAV_MISSION_UNSUPPORTED,
                mtype,
            )
            return
        if self.upload is not None and self.upload.peer != peer:
            self._ack(peer, m, mav.MAV_MISSION_DENIED)
            return
        if m.count > MAX_ITEMS:
            self._ack(peer, m, mav.MAV_MISSION_NO_SPACE)
            return
        if self.vehicle.flying:
            self._ack(peer, m, mav.MAV_MISSION_DENIED)
            self.note("mission upload refused: flying", mav.MAV_SEVERITY_WARNING)
            return
        if m.count == 0:
            self.vehicle.clear_plan()
            self._ack(peer, m, mav.MAV_MISSION_ACCEPTED)
            return
        self.upload = _Upload(peer, m.get_srcSystem(), m.get_srcComponent(), int(m.count))
        self._request(self.upload, 0)

    def _item(self, m: Any, peer: Peer) -> None:
        up = self.upload
        if up is None or up.peer != peer or getattr(m, "mission_type", 0) != 0:
            return
        seq = len(up.items)
        if m.seq != seq:
            if m.seq > seq:
                self._request(up, seq)  # out of order: ask again for the one we need
            return
        up.items.append(MissionItem.from_msg(m))
        up.retries = 0
        if len(up.items) < up.count:
            self._request(up, len(up.items))
            return
        self.upload = None
        try:
            self.vehicle.set_plan(up.items)
        except PlanRefusedError as e:
            self._ack(peer, m, e.code)
            self.note(f"mission refused: {e}"[:50], mav.MAV_SEVERITY_ERROR)
            return
        self._ack(peer, m, mav.MAV_MISSION_ACCEPTED)

    def _send_item(self, m: Any, peer: Peer, legacy: bool) -> None:
        items = self.vehicle.items
        if getattr(m, "mission_type", 0) != 0 or not 0 <= m.seq < len(items):
            self._ack(peer, m, mav.MAV_MISSION_INVALID_SEQUENCE, getattr(m, "mission_type", 0))
            return
        it = items[m.seq]
        cur = 1 if it.seq == self.vehicle.current_seq else 0
        if legacy:
            msg: Any = mav.MAVLink_mission_item_message(
                m.get_srcSystem(),
                m.get_srcComponent(),
                it.seq,
                it.frame,
                it.command,
                cur,
                it.autocontinue,
                it.param1,
                it.param2,
                it.param3,
                it.param4,
                it.x * 1e-7,
                it.y * 1e-7,
                it.z,
                it.mission_type,
            )
        else:
            msg = it.to_msg(m.get_srcSystem(), m.get_srcComponent())
        self.send(msg, peer)

    def _set_current(self, m: Any, peer: Peer) -> None:
        v = self.vehicle
        if not v.flying and 0 <= m.seq < len(v.items):
            v.current_seq = int(m.seq)
        elif v.flying:
            self.note(
                "set current refused: the plan cannot be re-entered in flight",
                mav.MAV_SEVERITY_WARNING,
            )
        self.send(mav.MAVLink_mission_current_message(v.current_seq, len(v.items), 0, 0), peer)

    # ------------------------------------------------------------------ timers
    def poll(self) -> None:
        """Re-request a missing item after the timeout; cancel after the retries."""
        up = self.upload
        if up is None or self.clock.now() - up.last_s < ITEM_TIMEOUT_S:
            return
        if up.retries >= MAX_RETRIES:
            self.upload = None
            self.send(
                mav.MAVLink_mission_ack_message(
                    up.sysid, up.compid, mav.MAV_MISSION_OPERATION_CANCELLED, 0
                ),
                up.peer,
            )
            return
        up.retries += 1
        self._request(up, len(up.items))
