"""MAVLink 2 ground-station link of the twin (docs/mavlink.md).

- :mod:`server.mavlink.frames`: ENU/NED, body FRD, degE7 from the configured home (the
  only place these conversions live);
- :mod:`server.mavlink.params`: the vehicle's parameter set;
- :mod:`server.mavlink.mission_items`, :mod:`server.mavlink.mission_convert`: raw items
  and their conversion to the twin's mission model;
- :mod:`server.mavlink.mission_protocol`: upload/download/clear/set-current;
- :mod:`server.mavlink.commands`: COMMAND_LONG / COMMAND_INT;
- :mod:`server.mavlink.telemetry`: the streamed messages;
- :mod:`server.mavlink.vehicle`: one vehicle over the service layer;
- :mod:`server.mavlink.system`: one MAVLink system (vehicle, protocols, stream);
- :mod:`server.mavlink.fleet`: systems 2.., one per live flight;
- :mod:`server.mavlink.tlog`: per-session ``.tlog`` files;
- :mod:`server.mavlink.endpoint`: the UDP socket and its thread.
"""

from __future__ import annotations

from server.mavlink.endpoint import EndpointConfig, MavlinkEndpoint
from server.mavlink.frames import Home
from server.service import TwinService
from server.settings import TwinSettings


def config_from_settings(settings: TwinSettings) -> EndpointConfig:
    """Endpoint configuration from the server settings."""
    key = settings.mavlink_signing_key
    return EndpointConfig(
        bind_host=settings.host if settings.host != "localhost" else "127.0.0.1",
        bind_port=settings.mavlink_bind_port,
        target_host=settings.mavlink_target_host,
        target_ports=tuple(p for p in (settings.mavlink_port, settings.mavlink_api_port) if p),
        home=Home(settings.home_lat_deg, settings.home_lon_deg, settings.home_alt_m),
        signing_key=bytes.fromhex(key) if key else None,
        tlog_dir=settings.data_dir / "mavlink",
        airframe=settings.default_airframe,
        standing_systems=settings.mavlink_standing_systems,
    )


def start_endpoint(service: TwinService, settings: TwinSettings) -> MavlinkEndpoint | None:
    """Start the endpoint if ``settings.mavlink_enabled``; returns it (or ``None``)."""
    if not settings.mavlink_enabled:
        return None
    return MavlinkEndpoint(service, config_from_settings(settings)).start()


__all__ = ["EndpointConfig", "Home", "MavlinkEndpoint", "config_from_settings", "start_endpoint"]
