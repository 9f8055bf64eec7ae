"""Same product under a second numerical configuration (issue 19; docs/recording-format.md
"Determinism").

Bit-identical replay is promised on one machine and one lock only. Across machines the
promise is weaker, and this test states it: the paper's line in the ``paper-outdoor`` wind
(the library call ``twin fly`` makes, :func:`sim.flight.fly`) is flown for a few seeds in two
subprocesses, once in the default configuration and once in the configuration of
``scripts/alt_numerics_env.py`` (numba for a generic x86-64 CPU: no AVX, no FMA; numpy
without its dispatched SIMD kernels; one BLAS thread; a numba cache of its own). THEN the
flown positions agree to :data:`POSITION_TOL_M` at every sample and the verdicts (crashed,
crash reason, the tracking pass) are identical.

It lives at the top of ``tests/`` so that the second pytest pass of ``scripts/test.sh``
(tests/sim and tests/missions under that configuration) does not run it again.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from tests.alt_numerics import alt_numerics_env

ROOT = Path(__file__).resolve().parents[1]
SEEDS = (1, 2, 3)
POSITION_TOL_M = 1e-9
"""Largest allowed difference of a flown position between the configurations, m. Measured
here (AMD EPYC, AVX2): 0, the flights are bit-identical; one ulp on every wind sample moves the
flown line by 7e-15 m at most, so 1 nm leaves five orders for last-bit differences of other
machines' libm/SIMD paths and is far below anything physical (docs/recording-format.md)."""
METRIC_REL_TOL = 1e-9
"""Relative agreement of the summary metrics (RMS and max error, energy, ...)."""
RMS_PASS_M = 0.2
"""Tracking pass of a flight (m): an RMS threshold near the p95 of the line in paper-outdoor
(README); both configurations must give the same verdict."""

FLY = r"""
import json, sys
import numpy as np
from missions.scenarios import load_scenario
from missions.schema import load_mission
from sim.flight import fly

out = sys.argv[1]
mission, wind = load_mission("missions/line.json"), load_scenario("paper-outdoor")
arrays, metrics = {}, {}
for seed in [int(s) for s in sys.argv[2].split(",")]:
    f = fly(mission, "white", seed=seed, wind=wind)
    c = f.result.columns
    arrays[f"p_W_m_{seed}"] = np.stack([c["p_W_m_x"], c["p_W_m_y"], c["p_W_m_z"]], axis=1)
    arrays[f"t_s_{seed}"] = c["t_s"]
    metrics[seed] = {k: v for k, v in f.metrics.items() if isinstance(v, (bool, int, float, str))}
np.savez(out + ".npz", **arrays)
with open(out + ".json", "w") as fh:
    json.dump(metrics, fh)
"""


def _fly(out: Path, env: dict[str, str]) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    subprocess.run(
        [sys.executable, "-c", FLY, str(out), ",".join(map(str, SEEDS))],
        cwd=ROOT, env=env, check=True, timeout=1800,
    )  # fmt: skip
    with np.load(str(out) + ".npz") as z:
        arrays = {k: z[k] for k in z.files}
    return arrays, json.loads(Path(str(out) + ".json").read_text())


@pytest.fixture(scope="module")
def flights(tmp_path_factory: pytest.TempPathFactory):  # type: ignore[no-untyped-def]
    alt = alt_numerics_env()
    base = {k: v for k, v in os.environ.items() if k not in alt}  # the default configuration
    d = tmp_path_factory.mktemp("determinism")
    return _fly(d / "default", base), _fly(d / "alt", {**base, **alt})


@pytest.mark.slow
def test_second_configuration_really_differs() -> None:
    # the configuration switches numba to another CPU and numpy off its SIMD levels
    env = alt_numerics_env()
    assert env["NUMBA_CPU_NAME"] == "generic"
    assert env["NPY_DISABLE_CPU_FEATURES"]
    out = subprocess.run(
        [sys.executable, "-c", "import numba; print(numba.config.CPU_NAME)"],
        env={**os.environ, **env}, capture_output=True, text=True, check=True,
    )  # fmt: skip
    assert out.stdout.strip() == "generic"


@pytest.mark.slow
@pytest.mark.parametrize("seed", SEEDS)
def test_flown_trajectory_agrees_within_the_stated_tolerance(flights, seed: int) -> None:  # type: ignore[no-untyped-def]
    (a, _ma), (b, _mb) = flights
    np.testing.assert_array_equal(a[f"t_s_{seed}"], b[f"t_s_{seed}"])
    dp = np.abs(a[f"p_W_m_{seed}"] - b[f"p_W_m_{seed}"]).max()
    print(f"seed {seed}: max |p_default - p_alt| = {dp:.3g} m")  # the measured difference
    assert dp <= POSITION_TOL_M


@pytest.mark.slow
@pytest.mark.parametrize("seed", SEEDS)
def test_verdicts_are_identical(flights, seed: int) -> None:  # type: ignore[no-untyped-def]
    (_a, ma), (_b, mb) = flights
    x, y = ma[str(seed)], mb[str(seed)]
    assert (x["crashed"], x["crash_reason"]) == (y["crashed"], y["crash_reason"])
    assert (x["rms_position_error_m"] < RMS_PASS_M) == (y["rms_position_error_m"] < RMS_PASS_M)
    for k in ("rms_position_error_m", "max_position_error_m", "energy_Wh", "max_tilt_deg"):
        assert y[k] == pytest.approx(x[k], rel=METRIC_REL_TOL), k
