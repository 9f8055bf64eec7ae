"""Settings of ``twin serve``: environment variables ``TWIN_*``, a settings file, defaults.

Precedence (highest first): explicit values (command-line flags), environment variables
(``TWIN_HOST``, ``TWIN_PORT``, ``TWIN_DATA_DIR``, ``TWIN_API_TOKEN``, ...), the settings
file named by ``TWIN_SETTINGS_FILE`` (JSON or TOML, keys as the field names below), the
defaults. The server binds 127.0.0.1 by default; binding any other address requires an
API token (:func:`check_security`), which every mutating request must then carry.
"""

from __future__ import annotations

import ipaddress
import json
import os
import tomllib
from pathlib import Path
from typing import Any

from pydantic import Field
from pydantic_settings import BaseSettings, PydanticBaseSettingsSource, SettingsConfigDict

SETTINGS_FILE_ENV = "TWIN_SETTINGS_FILE"


class SettingsError(ValueError):
    """Settings that cannot be served, with a one-line message naming the field."""


class TwinSettings(BaseSettings):
    """Everything ``twin serve`` can be told (SI units, units in the names)."""

    model_config = SettingsConfigDict(env_prefix="TWIN_", extra="forbid")

    host: str = Field(default="127.0.0.1", description="Address the API binds to.")
    port: int = Field(default=8000, ge=0, le=65535, description="TCP port of the API (0: any).")
    data_dir: Path = Field(default=Path("data"), description="Directory of the database and files.")
    api_token: str | None = Field(
        default=None,
        min_length=16,
        description="Bearer token required on mutating requests (required off loopback).",
    )
    cors_origins: list[str] = Field(
        default_factory=list, description="Origins allowed by CORS; empty: CORS closed."
    )
    max_upload_bytes: int = Field(default=256 * 1024, gt=0, description="Largest mission upload.")
    max_mission_duration_s: float = Field(
        default=3600.0, gt=0.0, description="Longest compiled mission reference, s."
    )
    max_concurrent_flights: int = Field(
        default=24,
        ge=1,
        description="Live flights flying at once (a fleet: each vehicle is one flight).",
    )
    max_campaign_runs: int = Field(default=1000, ge=1, description="Runs per campaign.")
    tick_period_s: float = Field(
        default=0.004, gt=0.0, le=0.05, description="Wake-up period of the real-time loop, s."
    )
    fleet_tick_period_s: float = Field(
        default=0.008,
        gt=0.0,
        le=0.05,
        description="Wake-up period of the real-time loop while more than "
        "fleet_threshold_runs runs are active, s (fewer, larger steps per run).",
    )
    fleet_threshold_runs: int = Field(
        default=4, ge=1, description="Active runs above which fleet_tick_period_s applies."
    )
    max_catch_up_s: float = Field(
        default=0.25,
        gt=0.0,
        description="Sim time the loop may fall behind before it drops (skips) steps, s.",
    )
    recording_flush_period_s: float = Field(
        default=0.25, gt=0.0, le=1.0, description="Wall time between recording flushes, s."
    )
    default_airframe: str = Field(default="white", description="Airframe of the default flight.")
    default_mission_file: Path | None = Field(
        default=None,
        description="Mission file stored at start-up as the default mission; none: the "
        "paper's line (missions/line.json, shipped in the package).",
    )
    viewer_port: int = Field(default=8080, ge=0, le=65535, description="Port of the 3-D viewer.")
    viewer: bool = Field(default=True, description="Start the browser console (viser, web/).")
    viewer_host: str = Field(
        default="127.0.0.1", description="Address viser binds (it has no authentication)."
    )
    mavlink_port: int = Field(default=14550, ge=0, le=65535, description="MAVLink UDP port.")
    # MAVLink endpoint (server/mavlink, docs/mavlink.md); mavlink_port is the GCS port
    mavlink_enabled: bool = Field(default=False, description="Run the MAVLink endpoint.")
    mavlink_api_port: int = Field(
        default=14540, ge=0, le=65535, description="MAVLink port of an API client (MAVSDK)."
    )
    mavlink_bind_port: int = Field(
        default=14580, ge=0, le=65535, description="Local UDP port the vehicle binds (0: any)."
    )
    mavlink_target_host: str = Field(
        default="127.0.0.1", description="Host the vehicle streams to (GCS and API ports)."
    )
    mavlink_signing_key: str | None = Field(
        default=None,
        pattern=r"^[0-9a-fA-F]{64}$",
        description="MAVLink 2 signing key, 64 hex digits; when set, unsigned packets are refused.",
    )
    mavlink_standing_systems: int = Field(
        default=0,
        ge=0,
        le=249,
        description="Idle MAVLink systems 2..N+1 beside system 1, each flown from a ground "
        "station (every live flight is its own system anyway).",
    )
    home_lat_deg: float = Field(default=47.397742, ge=-90.0, le=90.0, description="Home latitude.")
    home_lon_deg: float = Field(
        default=8.545594, ge=-180.0, le=180.0, description="Home longitude."
    )
    home_alt_m: float = Field(default=488.0, description="Home ground altitude AMSL, m.")

    @classmethod
    def settings_customise_sources(
        cls,
        settings_cls: type[BaseSettings],
        init_settings: PydanticBaseSettingsSource,
        env_settings: PydanticBaseSettingsSource,
        dotenv_settings: PydanticBaseSettingsSource,
        file_secret_settings: PydanticBaseSettingsSource,
    ) -> tuple[PydanticBaseSettingsSource, ...]:
        return (init_settings, env_settings, _FileSource(settings_cls))


class _FileSource(PydanticBaseSettingsSource):
    """Values from the JSON or TOML file named by ``TWIN_SETTINGS_FILE`` (if set)."""

    def get_field_value(self, field: Any, field_name: str) -> tuple[Any, str, bool]:
        return None, field_name, False

    def __call__(self) -> dict[str, Any]:
        name = os.environ.get(SETTINGS_FILE_ENV)
        if not name:
            return {}
        path = Path(name)
        try:
            text = path.read_text(encoding="utf-8")
            data = tomllib.loads(text) if path.suffix == ".toml" else json.loads(text)
        except (OSError, ValueError) as exc:
            raise SettingsError(
                f"{SETTINGS_FILE_ENV}={name}: cannot read settings: {exc}"
            ) from None
        if not isinstance(data, dict):
            raise SettingsError(f"{SETTINGS_FILE_ENV}={name}: must hold a mapping")
        return data


def is_loopback(host: str) -> bool:
    """Whether ``host`` names only this machine (``localhost``, 127.0.0.0/8, ``::1``)."""
    if host.strip().lower() == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def check_security(s: TwinSettings) -> None:
    """Refuse settings that would expose mutating endpoints without a token.

    Raises
    ------
    SettingsError
        ``field 'api_token': required when binding the non-loopback address H``.
    """
    if not is_loopback(s.host) and not s.api_token:
        raise SettingsError(
            f"field 'api_token': required when binding the non-loopback address {s.host!r} "
            "(set TWIN_API_TOKEN, at least 16 characters)"
        )


def load_settings(**overrides: Any) -> TwinSettings:
    """Settings from flags (``overrides``, ``None`` values ignored), environment and file."""
    given = {k: v for k, v in overrides.items() if v is not None}
    s = TwinSettings(**given)
    check_security(s)
    return s
