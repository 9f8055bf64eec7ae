"""Airframe names -> implementations of :class:`~sim.airframes.base.Airframe`.

Adding an airframe is one package (its parameters, physics, session and its
``sim/airframes/<name>.py`` implementation with an ``AIRFRAMES`` dict) and one line in
:data:`PACKAGES` (docs/airframes.md).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from sim.airframes import annular, delta
from sim.airframes.base import Airframe

PACKAGES: tuple[Mapping[str, Callable[[], Airframe]], ...] = (
    annular.AIRFRAMES,
    delta.AIRFRAMES,
)
"""One entry per airframe package: its name -> factory dict."""


class AirframeError(ValueError):
    """Unknown airframe name, with a one-line message naming the field and the choices."""


def _factories() -> dict[str, Callable[[], Airframe]]:
    out: dict[str, Callable[[], Airframe]] = {}
    for pkg in PACKAGES:
        out.update(pkg)
    return out


def airframe_names() -> list[str]:
    """Names of every registered airframe, sorted."""
    return sorted(_factories())


_INSTANCES: dict[str, Airframe] = {}
"""One instance per name, built on first use. An airframe is a stateless view of frozen
parameters, so it is shared; building it again costs the parameter set's construction and
its memo key (``sim.memo``), which a console drawing 20 flights paid at every frame."""


def get_airframe(name: str) -> Airframe:
    """The airframe registered as ``name`` (raises :class:`AirframeError`); the same
    instance on every call."""
    af = _INSTANCES.get(name)
    if af is not None:
        return af
    f = _factories().get(name)
    if f is None:
        raise AirframeError(
            f"field 'airframe': value {name!r} is not a known airframe "
            f"(known: {', '.join(airframe_names())})"
        )
    af = f()
    return _INSTANCES.setdefault(name, af)
