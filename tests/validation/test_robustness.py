"""Robustness margins (validation/robustness.py): the plants with one model error, and the bisection."""

import numpy as np
import pytest

from cosmos_lang.plant.plant_draw import overridden
from cosmos_lang.robot.puma560 import Puma560
from cosmos_lang.validation import robustness as RB
from cosmos_lang.validation.force import PressResult


@pytest.mark.parametrize("error", [0.1, -0.2])
def test_a_mass_error_scales_every_link_s_mass_and_inertia_and_nothing_else(error):
    nominal = Puma560("peg").params
    plant = overridden(nominal, RB.plant_with_error("masses", error))
    for link, model in zip(plant.links, nominal.links):
        assert link.mass_kg == pytest.approx(model.mass_kg * (1 + error), rel=1e-12)
        np.testing.assert_allclose(link.inertia_kgm2, np.multiply(model.inertia_kgm2, 1 + error), rtol=1e-12)
        assert (link.com_m, link.coulomb_motor_Nm, link.viscous_motor_Nms) == (model.com_m, model.coulomb_motor_Nm, model.viscous_motor_Nms)


def test_a_friction_error_scales_every_joint_s_viscous_and_coulomb_friction():
    nominal = Puma560("peg").params
    plant = overridden(nominal, RB.plant_with_error("friction", 0.3))
    for link, model in zip(plant.links, nominal.links):
        assert link.viscous_motor_Nms == pytest.approx(1.3 * model.viscous_motor_Nms, rel=1e-12)
        np.testing.assert_allclose(link.coulomb_motor_Nm, np.multiply(model.coulomb_motor_Nm, 1.3), rtol=1e-12)
        assert link.mass_kg == model.mass_kg


@pytest.mark.parametrize("boundary, sign", [(0.123, 1), (0.123, -1), (0.6, 1), (0.001, 1)])
def test_the_bisection_brackets_the_largest_error_that_holds(monkeypatch, boundary, sign):
    press = PressResult(0.0, 0.0, 0.0)
    tried = []

    def fake_check(kind, error, configurations, bounds=RB.Bounds()):
        tried.append(error)
        assert np.sign(error) == sign
        return RB.Check(error, 0.0, 0.0, press, abs(error) <= boundary)

    monkeypatch.setattr(RB, "check", fake_check)
    m = RB.margin("masses", sign, [()], tolerance=0.01)
    if boundary >= RB.LIMIT:
        assert m.failed is None and m.held.error == sign * RB.LIMIT and m.evaluations == 1
        return
    assert abs(m.failed.error) > boundary and abs(m.failed.error) - (abs(m.held.error) if m.held else 0.0) <= 0.01
    assert m.held is None if boundary < 0.5 / 64 else abs(m.held.error) <= boundary
    assert m.evaluations == len(tried)


def test_the_margins_are_those_of_the_controller_chosen(monkeypatch):
    """`cosmos validate --observer W` measures the margins with the observer on: each check's plant context
    carries the observer along (it did not: the margins were always those of the controller without it)."""
    from cosmos_lang.validation import decoupling as D
    from cosmos_lang.validation.plant_choice import observer_choice, on_plant

    seen = []
    monkeypatch.setattr(D, "osc_steps", lambda *a, **k: seen.append(observer_choice()) or D.StepSet(()))
    monkeypatch.setattr(RB.F, "press", lambda tool: PressResult(0.0, 0.0, 0.0))
    monkeypatch.setattr(D.StepSet, "main", property(lambda self: 0.0))
    monkeypatch.setattr(D.StepSet, "cross", property(lambda self: 0.0))
    with on_plant(RB.plant_with_error("masses", 0.0), 0, observer_rad_s=100.0):
        RB.check("masses", 0.1, [()])
    RB.check("masses", 0.1, [()])
    assert seen == [100.0, None]
