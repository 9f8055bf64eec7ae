"""Named load components of a nominal model, per sample (the language of the catalogue).

A nominal model (annular wing :mod:`sim.diagnosis.nominal_annular`, or a user multirotor
:mod:`sim.diagnosis.nominal_generic`) returns an array ``C`` of shape (N, NC, 6): for each
sample, each component's (F_x, F_y, F_z, M_x, M_y, M_z) in body frame B (N, N m). The
nominal prediction is ``sum_c NOMINAL_WEIGHT[c] * C[:, c]``; the other components are
regressors of catalogue effects (unit-magnitude versions of effects the model leaves out).
"""

from __future__ import annotations

import numpy as np

C_WING_DRAG = 0  # F_D i_A, eq. (14)
C_WING_LIFT = 1  # F_L k_A, eq. (13)
C_WING_MOMENT_UNIT = 2  # qS c sin(alpha) j_A: the moment (15), (22) per unit c_p,alpha
C_THRUST = 3  # sum_i T_i k_B and sum_i p_i x T_i k_B, eq. (28)
C_HFORCE = 4  # sum_i H_i i_R and its moment about the c.o.m., eq. (29)
C_ROLL = 5  # sum_i M_PR,i i_R, eq. (31)
C_PITCH = 6  # sum_i M_PP,i j_R, eq. (32)
C_TORQUE = 7  # -sum_i s_i sign(Omega_i) Q_i k_B, eq. (33) (aero torque on the props)
C_ROTOR_DRAG_UNIT = 8  # sum_i |Omega_i| v_A/P_i,xy and its moment (per unit k)
C_GROUND_UNIT = 9  # sum_i T_i (R / 4 h)^2 k_B and its moment (per unit k)
C_BODY_DRAG_UNIT = 10  # rho/2 |v_A/B| v_A/B (per unit CdA)
C_LIFT_SLOPE = 11  # qS dC_WL/dalpha k_A (for aero hysteresis)
C_SLIPSTREAM_UNIT = 12  # S sum T / (n pi R^2) b(V) (C_D i_A + C_L k_A) (per unit k)
C_OTHER = 13  # the rest of a nominal model no effect names (delta wing: side force, damping)
# generic-multirotor components (sim.diagnosis.nominal_generic; zero for the other models,
# so their effects are candidates only for a user's airframe file)
C_FLAP_UNIT = 14  # sum_i |x_i| a_i x v_perp,i: flapping-type rotor moment (per unit k_f)
C_ROTOR_DRAG_X_UNIT = 15  # body-x part of C_ROTOR_DRAG_UNIT's force, with its moment
C_ROTOR_DRAG_Y_UNIT = 16  # body-y part
C_ARM_UNIT = 17  # sum_i p_i x T_i a_i (thrust moments: per unit relative arm-length error)
C_THRUST_LOG_UNIT = 18  # sum_i T_i ln(x_i / x_med) (a, p x a, -s k_m a): per unit exponent
C_SURFACE = 19  # control-surface loads (elevons), nominal weight 1
C_ROTOR_THRUST_0 = 20  # rotor i's thrust loads (force, moment, reaction torque): 20 + i
MAX_ROTORS = 8
NC = C_ROTOR_THRUST_0 + MAX_ROTORS

COMPONENT_NAMES = (
    "wing_drag", "wing_lift", "wing_moment_unit", "thrust", "h_force", "rolling_moment",
    "pitching_moment", "drag_torque", "rotor_drag_unit", "ground_unit", "body_drag_unit",
    "lift_slope", "slipstream_unit", "other", "flap_unit", "rotor_drag_x_unit",
    "rotor_drag_y_unit", "arm_unit", "thrust_log_unit", "surface",
    *(f"rotor_thrust_{i}" for i in range(MAX_ROTORS)),
)  # fmt: skip


def nominal_weights(cp_alpha: float) -> np.ndarray:
    """Weights of the components that make up the nominal annular-wing model."""
    w = np.zeros(NC)
    w[[C_WING_DRAG, C_WING_LIFT, C_THRUST, C_HFORCE, C_ROLL, C_PITCH, C_TORQUE]] = 1.0
    w[C_WING_MOMENT_UNIT] = cp_alpha
    return w
