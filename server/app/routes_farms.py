"""``/api/v1/farms``: a ``farm_inspection`` mission flown live by a fleet (start, list,
progress and fleet report, pause, resume, speed, abort; :mod:`server.service.farm_runs`)."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter

from server.app.deps import ERRORS, Id, Service
from server.app.schemas import FarmStart, FarmStatus, SpeedRequest

router = APIRouter(prefix="/farms", tags=["farms"])


@router.post(
    "",
    response_model=FarmStatus,
    status_code=201,
    responses={**ERRORS, 429: {"description": "More vehicles than free flight slots"}},
    summary="Fly a farm live with a fleet",
    description="Returns at once in state `planning` (the farm planner takes seconds to a "
    "minute); then one live flight per vehicle and sortie, each vehicle's sorties in order "
    "on the plan's fleet clock. Refused: a mission that is not a farm (`mission_id`), an "
    "airframe without a power model (`airframe`), more vehicles than free flight slots "
    "(`vehicles`, 429).",
)
def start_farm(req: FarmStart, svc: Service) -> dict[str, Any]:
    return svc.farms.start(**req.model_dump())


@router.get("", response_model=list[FarmStatus], summary="List the farms of this server run")
def list_farms(svc: Service) -> list[dict[str, Any]]:
    return svc.farms.list()


@router.get(
    "/{farm_id}",
    response_model=FarmStatus,
    responses={404: ERRORS[404]},
    summary="Progress per vehicle; the fleet report when done",
)
def farm_status(farm_id: Id, svc: Service) -> dict[str, Any]:
    return svc.farms.status(farm_id)


@router.post("/{farm_id}/pause", response_model=FarmStatus, responses=ERRORS)
def pause(farm_id: Id, svc: Service) -> dict[str, Any]:
    return svc.farms.pause(farm_id)


@router.post("/{farm_id}/resume", response_model=FarmStatus, responses=ERRORS)
def resume(farm_id: Id, svc: Service) -> dict[str, Any]:
    return svc.farms.resume(farm_id)


@router.post("/{farm_id}/speed", response_model=FarmStatus, responses=ERRORS)
def speed(farm_id: Id, req: SpeedRequest, svc: Service) -> dict[str, Any]:
    return svc.farms.set_speed(farm_id, req.speed_factor)


@router.post("/{farm_id}/abort", response_model=FarmStatus, responses=ERRORS)
def abort(farm_id: Id, svc: Service) -> dict[str, Any]:
    return svc.farms.abort(farm_id)
