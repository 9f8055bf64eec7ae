"""``/api/v1/flights``: start, list, status, pause, resume, speed, abort, land now, and
telemetry (latest snapshot, WebSocket stream at a client-chosen rate). Replays are
listed here too (``kind: replay``) and stream through the same telemetry endpoints."""

from __future__ import annotations

import asyncio
from typing import Annotated, Any

from fastapi import APIRouter, Query, WebSocket, WebSocketDisconnect

from server.app.deps import ERRORS, Id, Service
from server.app.schemas import FlightStart, FlightStatus, SpeedRequest, Telemetry
from server.service import ServiceError, TwinService

router = APIRouter(prefix="/flights", tags=["flights"])
MAX_STREAM_RATE_HZ = 100.0


@router.post(
    "",
    response_model=FlightStatus,
    status_code=201,
    responses={**ERRORS, 429: {"description": "Too many concurrent flights"}},
    summary="Start a live flight",
    description="Returns at once: a flight whose plan is still being computed (the delta "
    "wing plans for tens of seconds) is in state `planning` and starts flying when its "
    "plan is ready.",
)
def start_flight(req: FlightStart, svc: Service) -> dict[str, Any]:
    return svc.start_flight(**req.model_dump(), wait_for_plan=False)


@router.get("", response_model=list[FlightStatus], summary="List flights and replays")
def list_flights(svc: Service) -> list[dict[str, Any]]:
    return svc.list_flights()


@router.get("/{flight_id}", response_model=FlightStatus, responses={404: ERRORS[404]})
def flight_status(flight_id: Id, svc: Service) -> dict[str, Any]:
    return svc.flight_status(flight_id)


@router.post("/{flight_id}/pause", response_model=FlightStatus, responses=ERRORS)
def pause(flight_id: Id, svc: Service) -> dict[str, Any]:
    return svc.pause_flight(flight_id)


@router.post("/{flight_id}/resume", response_model=FlightStatus, responses=ERRORS)
def resume(flight_id: Id, svc: Service) -> dict[str, Any]:
    return svc.resume_flight(flight_id)


@router.post("/{flight_id}/speed", response_model=FlightStatus, responses=ERRORS)
def speed(flight_id: Id, req: SpeedRequest, svc: Service) -> dict[str, Any]:
    return svc.set_flight_speed(flight_id, req.speed_factor)


@router.post("/{flight_id}/abort", response_model=FlightStatus, responses=ERRORS)
def abort(flight_id: Id, svc: Service) -> dict[str, Any]:
    return svc.abort_flight(flight_id)


@router.post(
    "/{flight_id}/land",
    response_model=FlightStatus,
    responses=ERRORS,
    summary="Land now: smooth stop to hover, then a vertical landing (the delta "
    "wing-borne: after its plan's next flare, see notice)",
)
def land_now(flight_id: Id, svc: Service) -> dict[str, Any]:
    return svc.land_now(flight_id)


@router.get(
    "/{flight_id}/telemetry",
    response_model=Telemetry,
    responses=ERRORS,
    summary="Latest telemetry snapshot",
)
async def telemetry(flight_id: Id, svc: Service) -> dict[str, Any]:
    # On the event loop: the snapshot is built once per recorded row, without the loop's
    # lock (TwinService.telemetry), so it never blocks; the thread pool's hand-offs would
    # cost more than the handler (docs/performance.md, REST under a fleet).
    return svc.telemetry(flight_id)


@router.websocket("/{flight_id}/telemetry/ws")
async def telemetry_stream(
    websocket: WebSocket,
    flight_id: str,
    rate_hz: Annotated[float, Query(gt=0.0, le=MAX_STREAM_RATE_HZ)] = 10.0,
) -> None:
    """Stream :class:`Telemetry` JSON messages at ``rate_hz`` until the run ends."""
    svc: TwinService = websocket.app.state.service
    await websocket.accept()
    period = 1.0 / rate_hz
    try:
        while True:
            try:
                snap = svc.telemetry(flight_id)
            except ServiceError as e:
                await websocket.send_json({"detail": e.message, "field": e.field})
                await websocket.close(code=1008)
                return
            await websocket.send_json(snap)
            if snap["state"] not in ("flying", "paused", "landing", "replaying"):
                await websocket.close(code=1000)
                return
            await asyncio.sleep(period)
    except WebSocketDisconnect:
        return
