# The real-time twin server (`twin serve`), README quick-start command 1.
# Build: docker build -t tailsitter-twin .
# Run:   docker run -p 8000:8000 -v twin-data:/data -e TWIN_API_TOKEN=<16+ chars> tailsitter-twin
# REST, the telemetry WebSocket and the browser console (/viewer?token=..., proxied to
# viser inside the container) all go through port 8000; the server binds 0.0.0.0 in
# the container, so the API token is required. MAVLink to a ground station on the host:
#   -e TWIN_MAVLINK_ENABLED=true -e TWIN_MAVLINK_TARGET_HOST=host.docker.internal
#   --add-host=host.docker.internal:host-gateway   (Linux; built in on Docker Desktop)
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    TWIN_HOST=0.0.0.0 \
    TWIN_PORT=8000 \
    TWIN_DATA_DIR=/data \
    TWIN_VIEWER_HOST=127.0.0.1 \
    TWIN_JIT_CACHE_DIR=/home/twin/.cache/tailsitter-twin

WORKDIR /app
# the pinned versions (pip constraints format) first: the dependency layer is rebuilt
# only when the lock file or the project metadata changes
COPY requirements.lock pyproject.toml README.md ./
COPY sim ./sim
COPY missions ./missions
COPY server ./server
COPY web ./web
COPY scripts ./scripts
RUN pip install --no-cache-dir -c requirements.lock . \
    && groupadd --gid 10001 twin \
    && useradd --create-home --uid 10001 --gid 10001 twin \
    && mkdir -p /data \
    && chown twin:twin /data

USER 10001:10001
VOLUME ["/data"]
# API: REST, telemetry WebSocket and the browser console (/viewer); the MAVLink vehicle
# port (UDP, mavlink_bind_port, with TWIN_MAVLINK_ENABLED=true; the stream itself goes
# out to TWIN_MAVLINK_TARGET_HOST). viser's own port stays inside the container.
EXPOSE 8000 14580/udp
HEALTHCHECK --interval=30s --timeout=5s --start-period=90s --retries=3 \
    CMD ["python", "-c", "import os, sys, urllib.request; r = urllib.request.urlopen('http://127.0.0.1:' + os.environ.get('TWIN_PORT', '8000') + '/api/v1/health', timeout=4); sys.exit(0 if r.status == 200 else 1)"]
CMD ["twin", "serve", "--mission", "missions/line.json", "--airframe", "white"]
