"""The compilation policy of the kernels (sim.jit) and the record packing of the annular
model (sim.annular.model): the two choices behind the closed loop's speed
(docs/performance.md, "Reference counting and division checks")."""

from __future__ import annotations

import importlib
from pathlib import Path

import numba
import numpy as np
from numba.core.registry import CPUDispatcher

import sim
from sim.annular.model import Gains, Model, as_record, pack, pack_gains
from sim.annular.params import DEFAULT_GAINS, white
from sim.jit import KERNEL_OPTIONS


def _kernels() -> list[tuple[str, CPUDispatcher]]:
    """Every compiled function defined at the top level of a module of ``sim`` (by file:
    some packages of sim are namespace packages, which ``pkgutil`` does not walk)."""
    root = Path(sim.__file__).parent
    out = []
    for path in sorted(root.rglob("*.py")):
        parts = path.relative_to(root.parent).with_suffix("").parts
        modname = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        mod = importlib.import_module(modname)
        for name, obj in vars(mod).items():
            if isinstance(obj, CPUDispatcher) and obj.py_func.__module__ == modname:
                out.append((f"{modname}.{name}", obj))
    return out


def test_every_kernel_of_sim_is_compiled_with_the_one_policy() -> None:
    # GIVEN every compiled function defined in a module of sim
    kernels = _kernels()
    names = {name for name, _ in kernels}
    assert len(kernels) >= 100  # the annular and delta loops, wind, EKF, sensors, diagnosis
    assert {
        "sim.annular.closed_loop.run_segment",
        "sim.annular.dynamics.derivative",
        "sim.delta.closed_loop.run_segment",
        "sim.estimation.ekf.ekf_predict",
    } <= names
    # THEN each was compiled with sim.jit's numpy error model: a kernel declared with
    # numba.njit directly would test its divisors and add a raise path to every call into it
    model = KERNEL_OPTIONS["error_model"]
    wrong = [name for name, d in kernels if d.targetoptions.get("error_model") != model]
    assert wrong == []


def test_a_division_by_zero_in_a_kernel_gives_inf_not_an_exception() -> None:
    # GIVEN a kernel of the policy dividing by zero
    from sim.jit import kernel

    @kernel
    def ratio(a: float, b: float) -> float:
        return a / b

    # THEN the result is IEEE (as numpy's), which run_segment reports as a non-finite state
    assert ratio(1.0, 0.0) == np.inf
    assert np.isnan(ratio(0.0, 0.0))


def test_the_packed_model_is_one_record_with_the_named_tuples_values() -> None:
    # GIVEN the white airframe packed for the kernels
    p = white()
    rec = pack(p)
    # THEN numba sees one record (passed as a pointer), not a tuple of arrays
    assert isinstance(numba.typeof(rec), numba.types.Record)
    assert isinstance(numba.typeof(pack_gains(DEFAULT_GAINS)), numba.types.Record)
    # AND every field of Model is there with the parameter's value: scalars from the
    # dataclass, arrays with their shape
    assert set(rec.dtype.names) == set(Model._fields)
    assert rec.m == p.mass_kg and rec.R == p.rotor_radius_m
    np.testing.assert_array_equal(rec.rotor_pos, p.rotor_positions_B_m)
    np.testing.assert_array_equal(rec.spin, np.asarray(p.rotor_spin, dtype=float))
    np.testing.assert_array_equal(rec.contact_pts, p.contact_points_B_m)
    assert rec.fx_on is np.False_ and not rec.fx.any()
    # AND the flags and counts keep their kinds
    g = pack_gains(DEFAULT_GAINS)
    assert set(g.dtype.names) == set(Gains._fields)
    assert g.dtype["wo_on"] == np.bool_ and g.dtype["inner_iters"] == np.int64
    assert g.dt == 1.0 / DEFAULT_GAINS.control_rate_hz


def test_as_record_keeps_floats_bools_ints_and_array_shapes() -> None:
    # GIVEN a model whose fields are hand-set
    base = pack(white())
    values = {name: base[name] for name in Model._fields}
    values.update(m=1.25, fx_on=True, contact_pts=np.arange(6.0).reshape(2, 3))
    rec = as_record(Model(**values))
    # THEN the record holds exactly them, the (2, 3) array included
    assert rec.m == 1.25 and rec.fx_on
    assert rec.contact_pts.shape == (2, 3)
    np.testing.assert_array_equal(rec.contact_pts, [[0, 1, 2], [3, 4, 5]])
