"""Drawing a plant from a seed, and the simulator's parameters it gives (plant/plant_draw.py)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cosmos_lang.errors import ModelError
from cosmos_lang.plant.plant import Plant
from cosmos_lang.plant.plant_draw import draw_plant, overridden, plant_params
from cosmos_lang.plant.plant_spec import PlantSpec, load_plant_spec
from cosmos_lang.plant.scene import Scene
from cosmos_lang.robot.params import load_arm_params

PARAMS = load_arm_params()
PROBE = PARAMS.tool("probe")
REALISTIC = load_plant_spec("realistic")


def test_the_same_seed_draws_the_same_plant_and_another_seed_another():
    a, b, c = (draw_plant(REALISTIC, PARAMS, PROBE, seed) for seed in (7, 7, 8))
    assert a == b
    assert a.mass_factor != c.mass_factor


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_every_drawn_value_is_within_its_range(seed):
    v = REALISTIC.variation
    d = draw_plant(REALISTIC, PARAMS, PROBE, seed)
    for factors, fraction in ((d.mass_factor, v.mass_fraction), (d.inertia_factor, v.inertia_fraction),
                              (d.viscous_factor, v.viscous_fraction), (d.coulomb_factor, v.coulomb_fraction),
                              (d.armature_factor, v.armature_fraction)):
        assert len(factors) == PARAMS.dof
        assert np.all(np.abs(np.array(factors) - 1.0) <= fraction + 1e-15)
    assert np.all(np.linalg.norm(d.com_offset_m, axis=1) <= v.com_offset_m + 1e-15)
    assert d.payload is None or 0 < d.payload.mass_kg <= v.payload_kg
    g0 = np.array(PARAMS.gravity_m_s2)
    g = np.array(d.gravity_m_s2)
    assert np.linalg.norm(g) == pytest.approx(np.linalg.norm(g0), rel=1e-12)  # tilted, not scaled
    tilt = np.degrees(np.arccos(np.clip(g @ g0 / (g0 @ g0), -1, 1)))
    assert tilt <= v.gravity_tilt_deg + 1e-9


def test_the_plant_parameters_apply_the_factors_link_by_link():
    d = draw_plant(REALISTIC, PARAMS, PROBE, 3)
    varied = plant_params(PARAMS, REALISTIC, d)
    for i, (model, plant) in enumerate(zip(PARAMS.links, varied.links)):
        assert plant.mass_kg == pytest.approx(model.mass_kg * d.mass_factor[i], rel=1e-15)
        assert np.allclose(plant.inertia_kgm2, np.array(model.inertia_kgm2) * d.inertia_factor[i], rtol=1e-15)
        assert np.allclose(np.array(plant.com_m) - model.com_m, d.com_offset_m[i], atol=1e-15)
        assert plant.coulomb_Nm == pytest.approx(model.coulomb_Nm * d.coulomb_factor[i], rel=1e-12)
        assert plant.viscous_Nms == pytest.approx(model.viscous_Nms * d.viscous_factor[i], rel=1e-12)
        assert plant.armature_kgm2 == pytest.approx(model.armature_kgm2 * d.armature_factor[i], rel=1e-12)
        assert (plant.d_m, plant.a_m, plant.alpha_rad) == (model.d_m, model.a_m, model.alpha_rad)  # kinematics untouched


def test_the_simulator_has_the_drawn_masses_and_the_payload():
    """MuJoCo's own body masses (an independent account) against the draw."""
    d = draw_plant(REALISTIC, PARAMS, PROBE, 11)
    plant = Plant(Scene(params=plant_params(PARAMS, REALISTIC, d), tool=PROBE, payload=d.payload))
    model_masses = plant.model.body_mass
    for i, link in enumerate(PARAMS.links):
        assert model_masses[plant.model.body(link.name).id] == pytest.approx(link.mass_kg * d.mass_factor[i], rel=1e-12)
    if d.payload is not None:
        assert model_masses[plant.model.body("payload").id] == pytest.approx(d.payload.mass_kg, rel=1e-12)
    assert np.allclose(plant.model.opt.gravity, d.gravity_m_s2, atol=1e-12)


def test_a_payload_weighs_on_the_wrist_sensor():
    """At rest, the sensor holds the tool and the payload: their weight, from MuJoCo's sensor."""
    spec = replace(PlantSpec(), variation=replace(REALISTIC.variation, payload_kg=0.3, mass_fraction=0.0))
    d = draw_plant(spec, PARAMS, PROBE, 5)
    assert d.payload is not None
    weights = []
    for payload in (None, d.payload):
        plant = Plant(Scene(params=PARAMS, tool=PROBE, payload=payload, friction=False))
        plant.set_state(np.zeros(6))
        plant.step(plant.bias_torque())  # held by gravity compensation: the sensor is read with the arm not accelerating
        weights.append(np.linalg.norm(plant.wrench_on_tool()[:3]))
    assert weights[1] - weights[0] == pytest.approx(d.payload.mass_kg * 9.81, rel=1e-6)


def test_overrides_replace_the_named_links_values(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text('[[link]]\nname = "link3"\nmass_kg = 5.0\ninertia_kgm2 = [0.1, 0.1, 0.05]\n')
    spec = load_plant_spec(path)
    params = overridden(PARAMS, spec)
    assert params.links[2].mass_kg == 5.0 and params.links[2].inertia_kgm2 == (0.1, 0.1, 0.05)
    assert params.links[1] == PARAMS.links[1]


def test_an_override_that_is_no_rigid_body_is_refused(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text('[[link]]\nname = "link3"\ninertia_kgm2 = [0.01, 0.01, 0.5]\n')
    with pytest.raises(ModelError, match="not those of a rigid body"):
        overridden(PARAMS, load_plant_spec(path))
