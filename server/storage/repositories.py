"""Typed access to the server's tables: one small class per kind of record.

Rows come back as plain dicts whose keys are the column names (units in the names);
JSON columns are decoded. Ids are short random hex strings made by :func:`new_id`.
"""

from __future__ import annotations

import json
import secrets
import time
from typing import Any

from server.storage.database import Database, dumps


def new_id(prefix: str) -> str:
    """A fresh id ``<prefix>-<12 hex digits>`` (valid as a file name)."""
    return f"{prefix}-{secrets.token_hex(6)}"


def _now() -> float:
    return time.time()


class MissionStore:
    def __init__(self, db: Database) -> None:
        self.db = db

    def add(self, name: str, kind: str, content: dict[str, Any], duration_s: float | None) -> str:
        mid = new_id("m")
        self.db.execute(
            "INSERT INTO missions VALUES (?, ?, ?, ?, ?, ?)",
            (mid, name, kind, dumps(content), duration_s, _now()),
        )
        return mid

    def _row(self, r: dict[str, Any]) -> dict[str, Any]:
        r["content"] = json.loads(r.pop("content_json"))
        return r

    def get(self, mission_id: str) -> dict[str, Any] | None:
        r = self.db.query_one("SELECT * FROM missions WHERE id = ?", (mission_id,))
        return None if r is None else self._row(r)

    def list(self) -> list[dict[str, Any]]:
        rows = self.db.query("SELECT * FROM missions ORDER BY created_unix_s, id")
        return [self._row(r) for r in rows]

    def delete(self, mission_id: str) -> bool:
        return self.db.execute("DELETE FROM missions WHERE id = ?", (mission_id,)) > 0


class FlightStore:
    def __init__(self, db: Database) -> None:
        self.db = db

    def add(self, **cols: Any) -> str:
        fid = cols.pop("id", None) or new_id("f")
        cols = {"id": fid, "created_unix_s": _now(), **cols}
        names = ", ".join(cols)
        marks = ", ".join("?" for _ in cols)
        self.db.execute(f"INSERT INTO flights ({names}) VALUES ({marks})", list(cols.values()))
        return fid

    def update(self, flight_id: str, **cols: Any) -> None:
        sets = ", ".join(f"{k} = ?" for k in cols)
        self.db.execute(f"UPDATE flights SET {sets} WHERE id = ?", [*cols.values(), flight_id])

    def get(self, flight_id: str) -> dict[str, Any] | None:
        return self.db.query_one("SELECT * FROM flights WHERE id = ?", (flight_id,))

    def list(self) -> list[dict[str, Any]]:
        return self.db.query("SELECT * FROM flights ORDER BY created_unix_s, id")

    def mark_interrupted(self) -> int:
        """Flights a killed server left planning, scheduled (a farm's next sortie), flying,
        paused or landing: ``interrupted``."""
        n = self.db.execute(
            "UPDATE flights SET state = 'interrupted', ended_unix_s = ? "
            "WHERE state IN ('starting', 'planning', 'scheduled', 'flying', 'paused', 'landing')",
            (_now(),),
        )
        return n


class RecordingStore:
    def __init__(self, db: Database) -> None:
        self.db = db

    def add(self, recording_id: str, flight_id: str | None, airframe: str, mission: str) -> None:
        self.db.execute(
            "INSERT INTO recordings VALUES (?, ?, ?, ?, 0, ?)",
            (recording_id, flight_id, airframe, mission, _now()),
        )

    def mark_complete(self, recording_id: str) -> None:
        self.db.execute("UPDATE recordings SET complete = 1 WHERE id = ?", (recording_id,))

    def get(self, recording_id: str) -> dict[str, Any] | None:
        return self.db.query_one("SELECT * FROM recordings WHERE id = ?", (recording_id,))

    def list(self) -> list[dict[str, Any]]:
        return self.db.query("SELECT * FROM recordings ORDER BY created_unix_s, id")

    def delete(self, recording_id: str) -> bool:
        return self.db.execute("DELETE FROM recordings WHERE id = ?", (recording_id,)) > 0


class CampaignStore:
    def __init__(self, db: Database) -> None:
        self.db = db

    def add(self, spec: dict[str, Any], n_runs: int) -> str:
        cid = new_id("c")
        self.db.execute(
            "INSERT INTO campaigns VALUES (?, ?, ?, 'running', ?)",
            (cid, dumps(spec), n_runs, _now()),
        )
        return cid

    def set_state(self, campaign_id: str, state: str) -> None:
        self.db.execute("UPDATE campaigns SET state = ? WHERE id = ?", (state, campaign_id))

    def add_run(self, campaign_id: str, run_index: int, seed: int, metrics: dict[str, Any]) -> None:
        self.db.execute(
            "INSERT OR REPLACE INTO campaign_runs VALUES (?, ?, ?, ?)",
            (campaign_id, run_index, seed, dumps(metrics)),
        )

    def get(self, campaign_id: str) -> dict[str, Any] | None:
        r = self.db.query_one("SELECT * FROM campaigns WHERE id = ?", (campaign_id,))
        if r is None:
            return None
        r["spec"] = json.loads(r.pop("spec_json"))
        done = self.db.query_one(
            "SELECT COUNT(*) AS n FROM campaign_runs WHERE campaign_id = ?", (campaign_id,)
        )
        r["runs_done"] = int(done["n"]) if done else 0
        return r

    def runs(self, campaign_id: str) -> list[dict[str, Any]]:
        rows = self.db.query(
            "SELECT run_index, seed, metrics_json FROM campaign_runs WHERE campaign_id = ? "
            "ORDER BY run_index",
            (campaign_id,),
        )
        return [
            {"run_index": r["run_index"], "seed": r["seed"], **json.loads(r["metrics_json"])}
            for r in rows
        ]

    def interrupt_running(self) -> int:
        return self.db.execute("UPDATE campaigns SET state = 'interrupted' WHERE state = 'running'")
