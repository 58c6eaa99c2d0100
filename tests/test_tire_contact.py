"""The tire on the road: its road force read off the sensors is the model's own, and a drive that
would lift the tire off the road plate stops the test, naming the line (the physical tire rings
with little loss, so at its resonance a few newtons at the hub would take many times its load)."""

import mujoco
import numpy as np
import pytest

from rig.errors import InvalidTestError
from rig.measure.excitation import SteppedSine
from rig.measure.readout import TireContact
from rig.measure.stepped_sine import stepped_sine
from rig.model.build import settled_data
from rig.model.readouts import tire_force


@pytest.mark.parametrize("dissipation", ["stand_in", "physical"])
def test_the_sensed_road_force_is_the_models_own_at_any_state(built, dissipation):
    m = built("assembled", stinger="short", dissipation=dissipation)
    contact = TireContact.of(m)
    d = mujoco.MjData(m)
    d0 = settled_data(m)
    rng = np.random.default_rng(1)
    for _ in range(3):
        d.qpos[:] = d0.qpos
        d.qvel[:] = 0.05 * rng.standard_normal(m.nv)
        mujoco.mj_integratePos(m, d.qpos, 1e-3 * rng.standard_normal(m.nv), 1.0)
        mujoco.mj_forward(m, d)
        assert contact.road_force_n(d.sensordata) == pytest.approx(tire_force(m, d), rel=1e-9)
    assert contact.static_n == pytest.approx(tire_force(m, d0))
    assert TireContact.of(built("suspension_only", support="stinger")) is None


def test_a_drive_that_lifts_the_tire_off_the_road_stops_the_test(built, monkeypatch):
    """The ringing stock tire alone at its 47.3 Hz peak: 5 N at the load cell would need the road
    to pull on the tire. Refused before the first step, with the level that passes, which then
    runs; and, were the prediction skipped, stopped on the line itself. 0.2 N keeps the tire on
    the road."""
    import re

    from rig.measure import stepped_sine as ss

    m = built("tire_only", tire="stock", dissipation="physical")
    line = SteppedSine(47.3, 47.3, 0.1, 5.0)
    with pytest.raises(
        InvalidTestError,
        match=r"tire would leave the road plate on the 47.3 Hz line at 5 N: .* at most \d",
    ) as refused:
        stepped_sine(m, line, input="shaker", outputs=["hub:z"])
    named = float(re.search(r"at most ([0-9.]+) N", str(refused.value)).group(1))
    assert 0.2 < named < 5.0
    passes = stepped_sine(
        m, SteppedSine(47.3, 47.3, 0.1, 0.98 * named), input="shaker", outputs=["hub:z"]
    )
    assert passes.converged.all()
    monkeypatch.setattr(ss._Plan, "_check_tire_predicted", lambda self, *a: None)
    with pytest.raises(InvalidTestError, match=r"tire leaves the road plate on the 47.3 Hz line"):
        stepped_sine(m, line, input="shaker", outputs=["hub:z"])
    monkeypatch.undo()
    gentle = stepped_sine(m, SteppedSine(47.3, 47.3, 0.1, 0.2), input="shaker", outputs=["hub:z"])
    assert gentle.converged.all()
