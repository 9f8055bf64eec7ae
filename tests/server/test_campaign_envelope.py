"""Campaign crash verdicts against the wind envelope: a forced crash and a calm campaign."""

from pathlib import Path

import pytest

from missions.scenarios.schema import parse_scenario
from missions.schema import parse_mission
from server.campaign.runner import run_campaign
from server.campaign.spec import CampaignSpec, Variant
from tests.server.envelope_cases import EXTREME, SHORT_LINE

CALM = {"version": 1, "name": "calm"}


def spec(wind):
    return CampaignSpec(
        mission=parse_mission(SHORT_LINE, "<test>").model_dump(mode="json"),
        mission_file="<test>",
        wind=parse_scenario(wind, "<test>").model_dump(mode="json"),
        variants=(Variant("white"),),
        seeds=(0,),
        software_version="test",
    )


@pytest.mark.slow
def test_forced_crash_is_outside_the_envelope(tmp_path: Path):
    s = run_campaign(spec(EXTREME), tmp_path / "x", workers=1)
    assert s["crashes"] == 1
    assert s["crashes_outside_envelope"] == 1 and s["crashes_inside_envelope"] == 0
    (c,) = s["crash_verdicts"]["white/algorithm1"]
    assert c["envelope_verdict"] == "outside_envelope"
    assert c["envelope_exceeded_at_s"] <= c["crash_t_s"]
    assert c["peak_wind_mps"] > 14.0  # the air it met: above every steady limit of white
    page = Path(s["report"]).read_text()
    assert "crashes against the wind envelope" in page and "outside_envelope" in page


@pytest.mark.slow
def test_calm_campaign_has_no_crash_and_no_verdict(tmp_path: Path):
    s = run_campaign(spec(CALM), tmp_path / "c", workers=1)
    assert s["crashes"] == 0
    assert s["crashes_inside_envelope"] == 0 and s["crashes_outside_envelope"] == 0
    assert s["crash_verdicts"]["white/algorithm1"] == []
