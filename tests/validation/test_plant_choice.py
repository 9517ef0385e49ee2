"""`cosmos validate --plant`: the experiments' arm is the chosen plant (validation/plant_choice.py)."""

from __future__ import annotations

import numpy as np

from cosmos_lang.cli.main import main
from cosmos_lang.plant.plant_spec import load_plant_spec
from cosmos_lang.plant.scene import Scene
from cosmos_lang.validation.plant_choice import current, on_plant, plant_of


def test_experiments_build_the_chosen_plant_and_the_ideal_one_outside():
    scene = Scene(tool="peg")
    ideal = plant_of(scene)
    realistic = load_plant_spec("realistic")
    with on_plant(realistic, 4):
        assert current() == (realistic, 4)
        varied = plant_of(scene)
        again = plant_of(scene)
    assert current()[0].is_ideal
    assert varied.scene.plant_spec is realistic and varied.scene.seed == 4
    masses = lambda p: np.array([p.model.body(link.name).mass for link in p.scene.params.links])  # noqa: E731
    assert not np.allclose(masses(varied), masses(ideal))
    assert np.array_equal(masses(varied), masses(again))  # one seed, one plant
    assert plant_of(scene).scene.plant_spec.is_ideal


def test_validate_refuses_an_unknown_plant(capsys):
    assert main(["validate", "--quick", "--plant", "perfect"]) == 2
    assert "unknown plant 'perfect'" in capsys.readouterr().err
