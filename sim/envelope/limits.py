"""Trim points with their actuator usage, shared by the envelope of every airframe.

A :class:`HoverTrim` is one steady solution of an airframe's plant model (force and moment
balance, zero linear and angular acceleration) holding position in a steady wind; a
:class:`Usage` says how much of each actuator limit the trim uses (1.0 = at the limit,
above 1 = the trim needs more than the actuator gives). The envelope
(:mod:`sim.envelope.compute`) is the largest wind for which every usage stays at or below 1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

TILT_LIMIT_RAD = 0.5 * np.pi
"""Largest tilt of the thrust axis from vertical at which a trim counts as holding: beyond
90 deg the rotors push down (geometric bound, not an airframe parameter)."""


@dataclass(frozen=True)
class Usage:
    """Fraction of each actuator limit a trim uses, keyed by limit name (1.0 = at it)."""

    fractions: dict[str, float]

    @property
    def worst(self) -> tuple[str, float]:
        """(name, fraction) of the most used limit."""
        k = max(self.fractions, key=lambda n: self.fractions[n])
        return k, self.fractions[k]

    @property
    def within(self) -> bool:
        return all(v <= 1.0 for v in self.fractions.values())


@dataclass(frozen=True)
class HoverTrim:
    """A steady hover of the plant in a steady wind.

    Attributes
    ----------
    wind_mps : float
        Wind speed (m/s) along the direction of the solve.
    z : numpy.ndarray
        The solver's unknowns (tilt angles, rad, then actuator values), the next guess.
    tilt_rad : float
        Angle of the thrust axis from vertical, rad.
    actuators : dict
        Actuator values of the trim (rotor speeds rad/s, currents A, elevons rad, ...).
    usage : Usage
        Fraction of every actuator limit used.
    residual : float
        Norm of the linear (m/s^2) and angular (rad/s^2) accelerations left.
    """

    wind_mps: float
    z: np.ndarray
    tilt_rad: float
    actuators: dict[str, list[float]]
    usage: Usage
    residual: float
