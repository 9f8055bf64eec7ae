"""A first-order motor lag on a command-only log (the twin's: ``rotor_log="command"``, the
log holds the speed commands only), 30 ms, inside the 20-50 ms of real multirotor motors.

Expectation independent of the code: the concealed magnitude (the plant's own ``tau_s``);
the diagnosis must name ``motor_lag`` first and hold the truth inside its 95 % interval,
which is the bootstrap interval widened by the +- dt/2 sample alignment (docs/diagnosis.md).
"""

from __future__ import annotations

from sim.diagnosis.proof import Case, run_case


def test_thirty_ms_motor_lag_on_a_command_only_log_is_named_with_tau_in_its_interval() -> None:
    row = run_case(
        Case("white", "doublets", None, {"motor_lag": {"tau_s": 0.03}}, rotor_log="command")
    )
    assert row["named"] == "motor_lag"
    assert row["truth_in_ci95"], row
    assert abs(row["fitted"]["tau_s"] - 0.03) < 0.003  # the re-linearised fit, within 10 %
    assert row["nrmse_reduction"] > 0.5
