"""FmuComponent is a Component: step reports a discarded step, states save and restore through the interface,
and the compiled master loop's view (fmi_endpoints) names the FMU's own value references and entry points."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from plants.fmu_component import FmuComponent

INERTIA = Path(__file__).resolve().parents[2] / "fmus" / "dist" / "Inertia.fmu"
H = 1e-3


@pytest.fixture
def body() -> Iterator[FmuComponent]:
    if not INERTIA.is_file():
        pytest.skip(f"{INERTIA} is not built: run `make fmus` (or `.venv/bin/kneecosim build`) first")
    comp = FmuComponent("body", INERTIA, {"J": 1.0, "discard_above_s": 3e-4})
    yield comp
    comp.close()


def _outputs(comp: FmuComponent) -> dict[str, float]:
    return dict(zip([p.name for p in comp.outputs], comp.read_outputs().tolist(), strict=True))


def test_step_reports_a_discard_and_states_roll_back(body: FmuComponent) -> None:
    """2 N.m on J = 1 from rest: a 1 ms step is discarded (False); after restoring the saved state, four
    0.25 ms steps reach phi = t^2 exactly as the FMU's RK4 does; a restored state repeats the steps bit for bit."""
    inputs = np.zeros(len(body.inputs))
    inputs[[p.name for p in body.inputs].index("tau")] = 2.0
    body.initialize(0.0, inputs)
    saved = body.get_state()
    try:
        assert body.step(0.0, H) is False
        body.set_state(saved)
        for j in range(4):
            assert body.step(j * H / 4, H / 4) is True
        first = _outputs(body)
        assert first["phi"] == pytest.approx(H**2, rel=1e-12)
        body.set_state(saved)
        for j in range(4):
            body.set_inputs(j * H / 4, inputs)
            assert body.step(j * H / 4, H / 4)
        assert _outputs(body) == first
    finally:
        body.free_state(saved)


def test_fmi_endpoints_are_the_fmus_own(body: FmuComponent) -> None:
    """What the compiled loop is given: the instance and entry points of the handle, and the value references
    of the ports in port order."""
    fmi = body.fmi_endpoints()
    assert (fmi.instance, fmi.set_real, fmi.get_real, fmi.do_step) == body.handle.entry_points()
    assert all((fmi.instance, fmi.set_real, fmi.get_real, fmi.do_step))
    np.testing.assert_array_equal(fmi.input_vrs, body.handle.value_references([p.name for p in body.inputs]))
    np.testing.assert_array_equal(fmi.output_vrs, body.handle.value_references([p.name for p in body.outputs]))
    assert fmi.input_vrs.dtype == np.uint32 and fmi.input_vrs.flags["C_CONTIGUOUS"]
    assert fmi.feedthrough == body.feedthrough
