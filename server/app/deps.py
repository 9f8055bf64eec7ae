"""Dependencies shared by the routers."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import Depends, Path, Request

from server.service import TwinService


async def get_service(request: Request) -> TwinService:
    """The app's service. A coroutine, so that FastAPI resolves it on the event loop
    instead of handing every request to its thread pool and back (two GIL hand-offs,
    each up to the switch interval behind the loop thread's stepping)."""
    svc: TwinService = request.app.state.service
    return svc


Service = Annotated[TwinService, Depends(get_service)]
Id = Annotated[str, Path(max_length=64, pattern=r"^[A-Za-z0-9_-]+$")]

ERRORS: dict[int | str, dict[str, Any]] = {
    404: {"description": "No such id"},
    409: {"description": "Not possible in the current state"},
    422: {"description": "Invalid input; `field` names it"},
}
