"""A short line and a wind beyond the white airframe's envelope, shared by the tests of the
envelope verdicts (`twin fly`, tests/server/test_fly_verdict.py; `twin campaign`,
tests/server/test_campaign_envelope.py)."""

SHORT_LINE = {
    "version": 1, "kind": "line", "name": "short-line", "altitude_m": 5.0, "length_m": 10.0,
    "top_speed_mps": 3.0, "max_accel_mps2": 2.0, "hover_s": 1.0, "climb_rate_mps": 2.0,
    "descent_rate_mps": 1.0,
}  # fmt: skip
# 25 m/s of mean wind: above every steady limit of white (13.2-21.4 m/s by direction,
# docs/envelope.md), so white cannot hold it and the crash is the air's
EXTREME = {"version": 1, "name": "extreme", "mean": {"speed_mps": 25.0, "toward_deg": 90.0}}
