"""A first-order rotor lag put into a nominal model, for re-linearising ``motor_lag``.

The catalogue's ``motor_lag`` regressor is the first-order term of ``Omega_a = Omega /
(1 + tau s)``: ``-tau dF/dOmega dOmega/dt``, which underestimates tau by ~10-15 % at
30-40 ms (the residual of a lag is not linear in tau). :class:`LaggedRotors` makes the model's
loads follow its rotor input through the lag itself (``tau y' + y = x``
discretised at the record rate), so a Gauss-Newton step on tau can
refit the increment about the current estimate (``sim.diagnosis.diagnose``); the input is
taken trapezoidally between samples (``y_n = a y_{n-1} + (1 - a)(x_n + x_{n-1}) / 2``,
``a = exp(-dt / tau)``), so a ramp lags by exactly tau, not tau - dt / 2.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.signal import lfilter, lfilter_zi


def first_order_lag(x: NDArray[np.float64], tau_s: float, dt_s: float) -> NDArray[np.float64]:
    """``y`` with ``tau y' + y = x`` along axis 0, starting at rest on ``x[0]``; ``tau_s``
    <= 0 returns ``x``."""
    if tau_s <= 0.0:
        return x
    a = float(np.exp(-dt_s / tau_s))
    b = [0.5 * (1.0 - a), 0.5 * (1.0 - a)]  # trapezoidal input: a ramp lags by tau exactly
    zi = lfilter_zi(b, [1.0, -a])[0] * x[:1]
    y, _ = lfilter(b, [1.0, -a], x, axis=0, zi=zi)
    return np.asarray(y)


class LaggedRotors:
    """``model`` whose loads see its rotor input through a first-order lag ``tau_s``: the
    components are computed at the lagged rotor speeds (thrust and torque follow the shaft
    through the lag, as the plant's ``motor_lag``), while the rotor inertia terms of the
    implied moment keep the shaft speed. Everything else delegates to ``model``."""

    def __init__(self, model: Any, tau_s: float, dt_s: float) -> None:
        self._model = model
        self.tau_s = float(tau_s)
        self.dt_s = float(dt_s)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._model, name)

    def components(self, v_W, q_WB, w_B, rotor, wind_W, height_m) -> NDArray[np.float64]:
        lagged = first_order_lag(np.asarray(rotor, dtype=float), self.tau_s, self.dt_s)
        return self._model.components(v_W, q_WB, w_B, lagged, wind_W, height_m)
