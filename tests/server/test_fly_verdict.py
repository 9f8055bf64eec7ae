"""`twin fly` gives a crash the same wind-envelope verdict as `twin campaign` does."""

import json
from pathlib import Path

import pytest

from missions.scenarios.schema import parse_scenario
from missions.schema import parse_mission
from server.campaign.runner import run_campaign
from server.campaign.spec import CampaignSpec, Variant
from server.cli import main
from server.cli.fly_common import crash_line
from tests.server.envelope_cases import EXTREME, SHORT_LINE

VERDICT_KEYS = (
    "envelope_verdict", "envelope_exceeded_at_s", "envelope_exceeded_by", "crash_t_s",
    "crash_phase", "saturated_limit", "peak_wind_mps",
)  # fmt: skip


@pytest.mark.slow
def test_fly_crash_carries_the_campaign_verdict(tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    mission, wind = tmp_path / "short.json", tmp_path / "extreme.json"
    mission.write_text(json.dumps(SHORT_LINE))
    wind.write_text(json.dumps(EXTREME))
    code = main(["fly", str(mission), "--airframe", "white", "--wind", str(wind), "--json",
                 "--out", str(tmp_path / "fly")])  # fmt: skip
    assert code == 0
    out = capsys.readouterr()
    s = json.loads(out.out.strip().splitlines()[-1])
    assert s["crashed"] is True
    assert s["envelope_verdict"] == "outside_envelope"
    assert s["envelope_exceeded_at_s"] <= s["crash_t_s"]
    assert s["peak_wind_mps"] > 21.4  # the air it met: beyond every direction's limit
    assert json.loads((tmp_path / "fly" / "summary.json").read_text())["envelope_verdict"] == (
        "outside_envelope"
    )
    line = crash_line(s)
    assert line is not None and "outside_envelope" in line and "exceeded" in line
    assert line in " ".join(out.err.split())  # the human summary (stderr with --json) says it
    # the campaign on the same seed, mission and wind: the same verdict, key for key
    spec = CampaignSpec(
        mission=parse_mission(SHORT_LINE, "<test>").model_dump(mode="json"),
        mission_file="<test>",
        wind=parse_scenario(EXTREME, "<test>").model_dump(mode="json"),
        variants=(Variant("white"),),
        seeds=(0,),
        software_version="test",
    )
    (c,) = run_campaign(spec, tmp_path / "c", workers=1)["crash_verdicts"]["white/algorithm1"]
    for k in VERDICT_KEYS:
        assert s[k] == pytest.approx(c[k]) if isinstance(c[k], float) else s[k] == c[k], k


def test_crash_line_names_the_verdict_and_the_limit():
    s = {
        "crashed": True, "envelope_verdict": "inside_envelope", "envelope_exceeded_at_s": None,
        "crash_t_s": 49.77, "crash_phase": "landed", "saturated_limit": "motor_A",
        "saturated_fraction": 0.31, "peak_wind_mps": 9.32, "peak_wind_t_s": 49.68,
    }  # fmt: skip
    line = crash_line(s)
    assert line is not None
    for needle in ("49.77 s", "landed", "inside_envelope", "controller", "motor_A 31 %", "9.32"):
        assert needle in line, (needle, line)
    assert crash_line({"crashed": False, "envelope_verdict": None}) is None
