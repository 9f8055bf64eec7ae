"""What the scene draws around a run, from public service calls and pure sim code.

- the reference path of a live flight: its stored mission compiled for its airframe
  (the same compiler the service uses; a farm's sortie: the sortie's planned reference);
  of a replay: the recording's ``p_ref_W_m``;
- the mean wind of its wind scenario (``mean.speed_mps`` toward ``mean.toward_deg``);
- a recording's rows as telemetry snapshots (scrubber, HTML export).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from server.realtime.snapshot import make_snapshot
from sim.recording import Recording, read_recording


def reference_path(svc: Any, status: dict[str, Any]) -> np.ndarray | None:
    """Reference positions (n, 3) of a run, or ``None`` if they cannot be had."""
    try:
        if status.get("kind") == "replay" and status.get("replay_of"):
            rec = read_recording(svc.recording_native_path(status["replay_of"]))
            return recording_reference(rec)
        mid = status.get("mission_id")
        if not mid:
            return None
        farms = getattr(svc, "farms", None)
        sortie = farms.sortie_reference_W_m(status["id"]) if farms is not None else None
        if sortie is not None:  # a live farm's sortie: its planned reference
            return np.asarray(sortie)
        from server.service.flight_factory import FlightSpec, plan_for
        from server.service.mission_upload import validate_stored_mission

        m = validate_stored_mission(svc.get_mission(mid)["content"])
        spec = FlightSpec(mission=m, airframe=status["airframe"],
                          wind_scenario=status.get("wind_scenario") or "calm")  # fmt: skip
        _af, plan, _wind = plan_for(spec)  # the flight's own plan (cached when it started)
        return np.asarray(plan.reference.p_W_m)
    except Exception:  # drawing aid only: a mission kind the compiler lacks, a lost file
        return None


def recording_reference(rec: Recording) -> np.ndarray | None:
    if not rec.has_vec("p_ref_W_m"):
        return None
    p = rec.vec("p_ref_W_m")
    return p[np.all(np.isfinite(p), axis=1)]


def mission_content(svc: Any, status: dict[str, Any]) -> dict[str, Any] | None:
    """The mission a run flies: the stored one of a flight, the one in a replayed
    recording's metadata (``mission.content``) of a replay; ``None`` if unknown."""
    try:
        if status.get("kind") == "replay" and status.get("replay_of"):
            meta = svc.recording_metadata(status["replay_of"]).get("metadata") or {}
            content = (meta.get("mission") or {}).get("content")
            return dict(content) if content else None
        mid = status.get("mission_id")
        return dict(svc.get_mission(mid)["content"]) if mid else None
    except Exception:
        return None


def mean_wind_W_mps(scenario: str | None) -> np.ndarray | None:
    """Mean wind vector of a named scenario at its reference height (None: calm/unknown)."""
    if not scenario or scenario in ("calm", "unknown"):
        return None
    try:
        from missions.scenarios.schema import load_scenario

        m = load_scenario(scenario).mean
    except Exception:
        return None
    a = math.radians(float(m.toward_deg))
    return float(m.speed_mps) * np.array([math.cos(a), math.sin(a), 0.0])


def recording_snapshots(path: Path, rate_hz: float = 30.0) -> list[dict[str, Any]]:
    """The rows of a recording resampled to about ``rate_hz``, as telemetry snapshots."""
    rec = read_recording(path)
    names = rec.column_names
    t = rec.t_s
    if len(t) == 0:
        return []
    step = max(1, round((1.0 / rate_hz) / max(1e-6, float(np.median(np.diff(t))) if len(t) > 1
                                                 else 1.0)))  # fmt: skip
    idx = list(range(0, len(t), step))
    if idx[-1] != len(t) - 1:
        idx.append(len(t) - 1)
    data = np.stack([rec.columns[n] for n in names], axis=1)
    return [
        make_snapshot(
            dict(zip(names, data[i].tolist(), strict=True)), rec.n_rotors, rec.phase_names
        )
        for i in idx
    ]


def recording_airframe(path: Path) -> str:
    rec = read_recording(path)
    return str(rec.meta.get("airframe", "white"))
