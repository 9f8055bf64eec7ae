"""``/api/v1/diagnoses`` (list, status, HTML report) and ``POST
/api/v1/recordings/{id}/diagnose`` (diagnose a stored recording in the background, see
server/service/diagnoses.py)."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter
from fastapi.responses import FileResponse

from server.app.deps import ERRORS, Id, Service
from server.app.schemas import DiagnosisInfo

router = APIRouter(tags=["diagnoses"])


@router.get("/diagnoses", response_model=list[DiagnosisInfo], summary="List diagnoses")
def list_diagnoses(svc: Service) -> list[dict[str, Any]]:
    return svc.list_diagnoses()


@router.get("/diagnoses/{diagnosis_id}", response_model=DiagnosisInfo, responses=ERRORS)
def diagnosis(diagnosis_id: Id, svc: Service) -> dict[str, Any]:
    return svc.diagnosis(diagnosis_id)


@router.get(
    "/diagnoses/{diagnosis_id}/report",
    response_class=FileResponse,
    responses={**ERRORS, 200: {"content": {"text/html": {}}}},
    summary="The diagnosis' self-contained HTML report (twin diagnose's report.html)",
)
def diagnosis_report(diagnosis_id: Id, svc: Service) -> FileResponse:
    return FileResponse(svc.diagnosis_report_path(diagnosis_id), media_type="text/html")


@router.post(
    "/recordings/{recording_id}/diagnose",
    response_model=DiagnosisInfo,
    status_code=202,
    responses=ERRORS,
    summary="Diagnose a stored recording against its airframe's model (in the background)",
)
def diagnose_recording(recording_id: Id, svc: Service) -> dict[str, Any]:
    return svc.start_diagnosis(recording_id)
