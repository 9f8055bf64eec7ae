"""The browser console: a viser 3-D scene and mission console on the twin's service layer.

- :mod:`web.console`: :class:`~web.console.Console`, the viser server, the scene and the
  GUI, and the publisher thread that draws the service's telemetry;
- the ``/viewer`` page, files and WebSocket on the API port: :mod:`server.app.viewer_proxy`;
- :mod:`web.export`: a recording as a ``.viser`` file or a self-contained HTML player.

Everything the browser does goes through :class:`server.service.TwinService`, the same
methods the REST routes call. See docs/console.md.
"""
