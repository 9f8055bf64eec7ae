"""A live flight builds its telemetry snapshot once per recorded row, however many
consumers ask (the console at 60 Hz, MAVLink, REST, WebSockets), and hands each a copy."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

from server.realtime.clock import RunClock
from server.realtime.runs import FlightRun


class _Session:
    """Stand-in for an airframe session: ``rows_recorded`` moves when the test says so;
    ``latest`` counts its calls."""

    def __init__(self) -> None:
        self.rows_recorded = 0
        self.latest_calls = 0
        self.k = 0
        self.n_ctrl = 10_000
        self.rec_every = 5
        self.dt_s = 0.002
        self.params = SimpleNamespace(n_rotors=4)
        self.done = False
        self.crashed = False

    @property
    def t_s(self) -> float:
        return self.k * self.dt_s

    def latest(self) -> dict[str, float]:
        self.latest_calls += 1
        n = self.rows_recorded
        return {} if n == 0 else {"t_s": (n - 1) * self.rec_every * self.dt_s, "p_W_x_m": 1.0}

    def regime(self) -> str:
        return "hover"


def test_one_snapshot_per_row_and_copies() -> None:
    s = _Session()
    w = SimpleNamespace(closed=False, append=lambda rows: None, close=lambda: None)
    run = FlightRun("f1", s, w, 10_000, RunClock(0.002, 0.0, 0), {})  # type: ignore[arg-type]
    s.rows_recorded = 1
    snaps: list[dict[str, Any]] = [run.telemetry() for _ in range(60)]
    assert s.latest_calls == 1  # 60 readers of one row: built once
    assert snaps[0] == snaps[59] and snaps[0] is not snaps[59]
    snaps[0]["flight_id"] = "x"  # a consumer's own keys do not reach the next reader
    assert "flight_id" not in run.telemetry()
    s.rows_recorded = 2  # the next row (10 ms later): built again, once
    for _ in range(10):
        run.telemetry()
    assert s.latest_calls == 2 and run.telemetry()["t_s"] == 0.01
