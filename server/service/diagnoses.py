"""Diagnosis reports of the server: ``<data dir>/diagnoses/<id>/`` (``report.html``,
``diagnosis.json``, ``correction.json``, as ``twin diagnose --out DIR`` writes them).

:class:`DiagnosisRunner` lists what is there (directories written by the CLI count too)
and diagnoses a stored recording on request by running ``twin diagnose RECORDING --out
<data dir>/diagnoses/<recording id> --json`` in a child process: the diagnosis is CPU
heavy and must not take the GIL from the real-time loop (the same reason campaigns run
in a worker process). One diagnosis runs at a time; its state is kept in
``status.json`` next to the outputs, so a restart still lists it (one that was running
when the server stopped is ``interrupted``).
"""

from __future__ import annotations

import json
import logging
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

from server.service.errors import ConflictError, NotFoundError
from server.storage.layout import DataDir, PathEscapeError

log = logging.getLogger("twin.diagnoses")
REPO = Path(__file__).resolve().parents[2]
STATUS_FILE = "status.json"
REPORT_FILE = "report.html"
RESULT_FILE = "diagnosis.json"
LOG_FILE = "diagnose.log"


class DiagnosisRunner:
    """Diagnoses under one data directory.

    Parameters
    ----------
    data : DataDir
        The server's data directory (``ensure``-d).
    """

    def __init__(self, data: DataDir) -> None:
        self.data = data
        self._lock = threading.Lock()
        self._procs: dict[str, subprocess.Popen[bytes]] = {}
        self._closed = False

    # ------------------------------------------------------------------ reading
    def _dir(self, diagnosis_id: str) -> Path:
        try:
            d = self.data.diagnosis_dir(diagnosis_id)
        except PathEscapeError as e:
            raise NotFoundError(str(e), field="diagnosis_id") from None
        if not d.is_dir():
            raise NotFoundError(f"no diagnosis with id {diagnosis_id!r}", field="diagnosis_id")
        return d

    def _info(self, d: Path) -> dict[str, Any]:
        status: dict[str, Any] = {}
        sf = d / STATUS_FILE
        if sf.is_file():
            try:
                status = json.loads(sf.read_text())
            except ValueError:
                status = {}
        report = d / REPORT_FILE
        state = status.get("state") or ("done" if report.is_file() else "failed")
        with self._lock:
            if state == "running" and d.name not in self._procs:
                state = "interrupted"  # the server stopped while it ran
        result: dict[str, Any] = {}
        if (d / RESULT_FILE).is_file() and state == "done":
            try:
                result = json.loads((d / RESULT_FILE).read_text())
            except ValueError:
                result = {}
        created = status.get("started_unix_s") or d.stat().st_mtime
        return {
            "id": d.name,
            "recording_id": status.get("recording_id"),
            "state": state,
            "created_unix_s": float(created),
            "ended_unix_s": status.get("ended_unix_s"),
            "summary": None if result.get("summary") is None else str(result["summary"]),
            "findings": [f.get("effect") for f in result.get("findings") or []],
            "unexplained": len(result.get("unexplained") or []),
            "report_available": state == "done" and report.is_file(),
            "error": status.get("error"),
        }

    def list_all(self) -> list[dict[str, Any]]:
        """Every diagnosis directory, oldest first."""
        base = self.data.diagnoses
        if not base.is_dir():
            return []
        out = [self._info(d) for d in base.iterdir() if d.is_dir()]
        return sorted(out, key=lambda i: (i["created_unix_s"], i["id"]))

    def get(self, diagnosis_id: str) -> dict[str, Any]:
        return self._info(self._dir(diagnosis_id))

    def report_path(self, diagnosis_id: str) -> Path:
        """Path of the HTML report (inside the data directory)."""
        info = self.get(diagnosis_id)
        if not info["report_available"]:
            raise ConflictError(
                f"diagnosis {diagnosis_id!r} has no report ({info['state']})",
                field="diagnosis_id",
            )
        return self._dir(diagnosis_id) / REPORT_FILE

    # ------------------------------------------------------------------ running
    def start(self, recording_id: str, recording_path: Path) -> dict[str, Any]:
        """Diagnose a recording in the background; the diagnosis id is the recording id
        (diagnosing it again replaces the earlier outputs)."""
        d = self.data.diagnosis_dir(recording_id)
        with self._lock:
            if self._closed:
                raise ConflictError("the server is stopping")
            if self._procs:
                running = next(iter(self._procs))
                raise ConflictError(
                    f"diagnosis {running!r} is running; one diagnosis runs at a time",
                    field="recording_id",
                )
            d.mkdir(parents=True, exist_ok=True)
            for stale in (REPORT_FILE, RESULT_FILE):
                (d / stale).unlink(missing_ok=True)
            status = {"recording_id": recording_id, "state": "running",
                      "started_unix_s": time.time()}  # fmt: skip
            (d / STATUS_FILE).write_text(json.dumps(status))
            cmd = [sys.executable, "-m", "server.cli", "diagnose", str(recording_path),
                   "--out", str(d), "--json"]  # fmt: skip
            with (d / LOG_FILE).open("wb") as logf:
                proc = subprocess.Popen(cmd, cwd=REPO, stdout=logf, stderr=subprocess.STDOUT)
            self._procs[d.name] = proc
        threading.Thread(
            target=self._wait, args=(d, proc, status), name="twin-diagnose", daemon=True
        ).start()
        return self._info(d)

    def _wait(self, d: Path, proc: subprocess.Popen[bytes], status: dict[str, Any]) -> None:
        rc = proc.wait()
        ok = rc == 0 and (d / REPORT_FILE).is_file()
        status = {**status, "state": "done" if ok else "failed", "ended_unix_s": time.time()}
        if not ok:
            tail = (d / LOG_FILE).read_text(errors="replace").strip().splitlines()[-3:]
            status["error"] = f"twin diagnose exited with {rc}: " + " | ".join(tail)
            log.warning("diagnosis %s failed: %s", d.name, status["error"])
        (d / STATUS_FILE).write_text(json.dumps(status))
        with self._lock:
            self._procs.pop(d.name, None)

    def running(self) -> list[str]:
        with self._lock:
            return list(self._procs)

    def close(self) -> None:
        """Stop a running diagnosis (it is then listed as failed)."""
        with self._lock:
            self._closed = True
            procs = list(self._procs.values())
        for p in procs:
            p.terminate()
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                p.kill()
