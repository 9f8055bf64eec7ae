"""What the wind envelope needs of one airframe (:class:`AirframeModel`).

Each airframe builds its own (:meth:`sim.airframes.Airframe.envelope_model`, from
:func:`sim.envelope.annular.airframe_model` or :func:`sim.envelope.delta.airframe_model`);
:mod:`sim.envelope.compute` only reads it, so a new airframe plugs in at its own package.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sim.envelope.limits import HoverTrim


@dataclass(frozen=True)
class AirframeModel:
    """What the envelope needs of one airframe (see :func:`sim.envelope.compute.model_of`).

    Attributes
    ----------
    polar_deg : dict of str to tuple of int
        For the polar plot of the hover limits: the horizontal body directions, deg from
        the body's first horizontal axis, at which each named direction's limit holds by
        the airframe's symmetry (annular: 4-fold, rotors on the diagonals; delta: the
        wing's two planes).
    """

    name: str
    params: Any
    directions: dict[str, tuple[float, float, float]]
    up_B: tuple[float, float, float]  # thrust axis in the hover body frame
    wind_of: Callable[[str, float], np.ndarray]
    trim: Callable[[Any, np.ndarray, np.ndarray | None], HoverTrim | None]
    authority: Callable[[Any, HoverTrim, np.ndarray, np.ndarray], float]
    cruise: Callable[[Any, float], Any]
    cruise_speeds_mps: tuple[float, ...]
    rate_limits: dict[str, float]  # actuator key of HoverTrim.actuators -> rate limit (unit/s)
    saturation_limits: dict[str, float]  # recording column group -> its magnitude limit
    polar_deg: dict[str, tuple[int, ...]] = field(default_factory=dict)
