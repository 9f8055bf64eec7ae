"""``/api/v1/missions``: upload (JSON or YAML), list, get, delete. A ``farm_inspection``
mission is stored here too and flown with ``POST /api/v1/farms``."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Request, Response
from fastapi.concurrency import run_in_threadpool
from pydantic import TypeAdapter

from missions.farm_schema import FarmInspectionMission
from missions.schema import Mission
from server.app.deps import ERRORS, Id, Service
from server.app.schemas import MissionRecord
from server.service.errors import LimitError

router = APIRouter(prefix="/missions", tags=["missions"])

_REF = "#/components/schemas/{model}"
_ONE = TypeAdapter(Mission).json_schema(ref_template=_REF)
_FARM = TypeAdapter(FarmInspectionMission).json_schema(ref_template=_REF)
MISSION_DEFS = {**_ONE.pop("$defs", {}), **_FARM.pop("$defs", {}), "FarmInspectionMission": _FARM}
MISSION_SCHEMA = {"anyOf": [_ONE, {"$ref": _REF.format(model="FarmInspectionMission")}]}
"""A single-flight mission (``missions/schema.py``) or a farm (``missions/farm_schema.py``,
flown by ``POST /api/v1/farms``)."""

_UPLOAD_DOC: dict[str, Any] = {
    "requestBody": {
        "required": True,
        "description": "A mission file (version 1): JSON, or YAML with Content-Type "
        "application/yaml. Field-level errors come back as HTTP 422 naming the field.",
        "content": {
            "application/json": {"schema": MISSION_SCHEMA},
            "application/yaml": {"schema": {"type": "string"}},
        },
    }
}


async def _read_limited(request: Request, limit: int) -> bytes:
    body = bytearray()
    async for chunk in request.stream():
        body += chunk
        if len(body) > limit:
            raise LimitError(
                f"mission upload exceeds the limit of {limit} bytes", field="body", status=413
            )
    return bytes(body)


@router.post(
    "",
    response_model=MissionRecord,
    status_code=201,
    openapi_extra=_UPLOAD_DOC,
    responses={413: {"description": "Upload too large"}, 422: ERRORS[422]},
    summary="Upload and validate a mission",
)
async def upload_mission(request: Request, svc: Service) -> dict[str, Any]:
    body = await _read_limited(request, svc.settings.max_upload_bytes)
    ctype = request.headers.get("content-type")
    return await run_in_threadpool(svc.add_mission, body, ctype)


@router.get("", response_model=list[MissionRecord], summary="List stored missions")
def list_missions(svc: Service) -> list[dict[str, Any]]:
    return svc.list_missions()


@router.get(
    "/{mission_id}", response_model=MissionRecord, responses={404: ERRORS[404]}, summary="Get one"
)
def get_mission(mission_id: Id, svc: Service) -> dict[str, Any]:
    return svc.get_mission(mission_id)


@router.delete(
    "/{mission_id}", status_code=204, responses={404: ERRORS[404]}, summary="Delete a mission"
)
def delete_mission(mission_id: Id, svc: Service) -> Response:
    svc.delete_mission(mission_id)
    return Response(status_code=204)
