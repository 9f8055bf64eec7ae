"""A campaign's identity includes the code it flies (issue 20 review: a campaign re-run
after an edit of the planner resumed all 20 rows of the old code from the default
directory and reported them as the new code's).

GIVEN `twin campaign` arguments parsed by the real parser
WHEN the spec and output directory are derived (server.cli.campaign.checked_campaign)
THEN the spec's software version carries the hash of the sim / missions / server sources,
     so an edit changes the fingerprint (and a resume into the old directory is refused);
     the default directory is named by that fingerprint, so the same command resumes its
     own experiment and a changed one (other code, other compared variant) gets a fresh one.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from server.campaign import source_stamp
from server.cli import build_parser
from server.cli.campaign import checked_campaign

ROOT = Path(__file__).resolve().parents[2]
ARGS = ["campaign", str(ROOT / "missions" / "line.json"), "--airframe", "white", "--wind",
        "paper-outdoor", "--seeds", "2"]  # fmt: skip


def _spec(extra: list[str] | None = None):  # type: ignore[no-untyped-def]
    return checked_campaign(build_parser().parse_args(ARGS + (extra or [])))


def test_the_code_flown_is_part_of_the_fingerprint_and_of_the_default_directory(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    spec, out, _ = _spec()
    src = source_stamp.sources_hash(source_stamp.package_dirs())
    assert spec.software_version.endswith(f"+src.{src}")
    assert out.name.startswith("campaign-")
    assert out.name.endswith(f"-paper-outdoor-white-algorithm1-{spec.fingerprint()[:8]}")
    # the same command again: the same experiment, the same directory (resumable)
    spec2, out2, _ = _spec()
    assert spec2.fingerprint() == spec.fingerprint() and out2 == out
    # an edited source (its hash stands for it): another fingerprint, another directory
    monkeypatch.setattr(source_stamp, "sources_hash", lambda dirs: "0" * 16)
    edited, out_e, _ = _spec()
    assert edited.fingerprint() != spec.fingerprint() and out_e != out
    monkeypatch.undo()
    # another compared variant: another experiment, another directory
    cmp_spec, out_c, _ = _spec(["--compare-controller", "paper"])
    assert cmp_spec.fingerprint() != spec.fingerprint() and out_c != out


def test_an_explicit_out_is_kept(tmp_path: Path) -> None:
    out = _spec(["--out", str(tmp_path / "mine")])[1]
    assert out == tmp_path / "mine"
