"""The controller's settings by plant (runtime/controller_choice.py): what the front ends run when nothing is said."""

from __future__ import annotations

import pytest

from cosmos_lang.errors import ModelError
from cosmos_lang.plant.plant_spec import IDEAL, load_plant_spec
from cosmos_lang.runtime.controller_choice import AUTO, LIMIT_FILTER_HZ, ModelSource, choose, describe
from cosmos_lang.setpoints import ControllerConfig

REALISTIC = load_plant_spec("realistic")


def test_on_the_ideal_plant_nothing_is_added():
    config = choose(ControllerConfig(), IDEAL)
    assert config == ControllerConfig()
    assert describe(config) == "nominal model, no observer"


def test_off_it_the_arm_is_calibrated_and_the_limits_watch_a_filtered_velocity():
    config = choose(ControllerConfig(), REALISTIC)
    assert config.identify_model and config.disturbance_observer_rad_s is None
    assert config.velocity_limit_filter_hz == LIMIT_FILTER_HZ  # its rates come from encoders
    assert describe(config) == "identified model, no observer"


@pytest.mark.parametrize("spec", [IDEAL, REALISTIC], ids=["ideal", "realistic"])
def test_what_is_asked_for_is_what_runs(spec):
    config = choose(ControllerConfig(), spec, model="nominal", observer_rad_s=100)
    assert (config.identify_model, config.disturbance_observer_rad_s) == (False, 100.0)
    config = choose(ControllerConfig(disturbance_observer_rad_s=50.0), spec, model=ModelSource.IDENTIFIED, observer_rad_s="off")
    assert (config.identify_model, config.disturbance_observer_rad_s) == (True, None)
    config = choose(ControllerConfig(disturbance_observer_rad_s=50.0, velocity_limit_filter_hz=7.0), spec, observer_rad_s=AUTO)
    assert (config.disturbance_observer_rad_s, config.velocity_limit_filter_hz) == (50.0, 7.0)  # the program's own


@pytest.mark.parametrize("model, observer, words", [
    ("exact", AUTO, "unknown model 'exact'"),
    (AUTO, -1, "must be > 0 rad/s, got -1"),
    (AUTO, "fast", "a bandwidth in rad/s, off or auto, not 'fast'"),
])
def test_a_bad_choice_says_what_the_choices_are(model, observer, words):
    with pytest.raises(ModelError, match=words) as raised:
        choose(ControllerConfig(), IDEAL, model=model, observer_rad_s=observer)
    assert raised.value.hint
