"""Plant descriptions: the presets, a user's file, and its mistakes (plant/plant_spec.py)."""

from __future__ import annotations

import pytest

from cosmos_lang.errors import ModelError
from cosmos_lang.plant.plant_spec import IDEAL, RateSource, load_plant_spec


def test_the_ideal_preset_is_the_ideal_plant():
    spec = load_plant_spec("ideal")
    assert spec.is_ideal and spec.name == "ideal"
    assert IDEAL.is_ideal


def test_the_realistic_preset_is_at_least_as_severe_as_issue_13_asks():
    spec = load_plant_spec("realistic")
    v, s, a, t = spec.variation, spec.sensors, spec.actuation, spec.tracker
    assert not spec.is_ideal
    assert v.mass_fraction >= 0.10 and v.inertia_fraction >= 0.10 and v.com_offset_m >= 0.010
    assert v.viscous_fraction >= 0.30 and v.coulomb_fraction >= 0.30 and v.payload_kg >= 0.3
    assert s.encoder_resolution_rad >= 1e-4 and s.joint_rates is RateSource.ENCODERS
    assert s.ft_noise_N >= 0.1 and s.ft_noise_Nm >= 0.005 and s.ft_bias_N >= 1.0 and s.ft_bias_Nm >= 0.05
    assert s.ft_drift_N_per_min >= 0.1
    assert a.delay_ticks >= 1
    assert t.rate_hz <= 30 and t.latency_s >= 0.020 and t.noise_m >= 0.002


def test_a_file_based_on_a_preset_overrides_values_and_links(tmp_path):
    path = tmp_path / "heavy.toml"
    path.write_text(
        'based_on = "realistic"\n[variation]\nmass_fraction = 0.2\n[actuation]\ndelay_ticks = 2\n'
        '[[link]]\nname = "link2"\nmass_kg = 19.5\ncoulomb_motor_Nm = [0.2, -0.2]\n[world]\ngravity_m_s2 = [0.1, 0.0, -9.81]\n'
    )
    spec = load_plant_spec(path)
    realistic = load_plant_spec("realistic")
    assert spec.name == "heavy" and spec.variation.mass_fraction == 0.2 and spec.actuation.delay_ticks == 2
    assert spec.variation.coulomb_fraction == realistic.variation.coulomb_fraction  # from the preset
    assert spec.sensors == realistic.sensors
    assert dict(spec.link_overrides["link2"]) == {"mass_kg": 19.5, "coulomb_motor_Nm": (0.2, -0.2)}
    assert spec.gravity_m_s2 == (0.1, 0.0, -9.81)
    assert spec.to_dict()["actuation"] == {"delay_ticks": 2, "torque_ripple_fraction": 0.0}


@pytest.mark.parametrize(
    "text, message",
    [
        ("[variation]\nmass_fraction = 1.5\n", "mass_fraction must be below 1"),
        ("[variation]\nmas_fraction = 0.1\n", "unknown key 'mas_fraction'"),
        ("[sensors]\njoint_rates = \"tachometer\"\n", "unknown value 'tachometer'"),
        ("[actuation]\ndelay_ticks = 1.5\n", "expected a whole number"),
        ("[actuation]\ndelay_ticks = -1\n", "must be >= 0"),
        ("[[link]]\nname = \"link2\"\nd_m = 0.3\n", "cannot override 'd_m'"),
        ("based_on = \"perfect\"\n", "unknown preset 'perfect'"),
        ("[motors]\nx = 1\n", "unknown table or key 'motors'"),
        ("[variation\n", "not valid TOML"),
    ],
)
def test_a_bad_plant_file_says_where_and_what(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ModelError, match=message) as caught:
        load_plant_spec(path)
    assert str(path.resolve()) in str(caught.value) or str(path) in str(caught.value)


def test_an_unknown_plant_name_lists_the_presets():
    with pytest.raises(ModelError, match="unknown plant 'perfect'") as caught:
        load_plant_spec("perfect")
    assert "ideal, realistic" in caught.value.hint


def test_the_wrist_sensor_is_exact_only_without_any_of_its_effects():
    from cosmos_lang.plant.plant_spec import SensorSpec

    assert SensorSpec(encoder_resolution_rad=1e-4, joint_rates=RateSource.ENCODERS).wrist_exact
    assert not SensorSpec(ft_drift_N_per_min=0.1).wrist_exact
    assert not load_plant_spec("realistic").sensors.wrist_exact
