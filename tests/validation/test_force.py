"""Force experiments (validation/force.py) off the ideal plant."""

from cosmos_lang.plant.plant_spec import load_plant_spec
from cosmos_lang.validation import force as F
from cosmos_lang.validation.plant_choice import on_plant


def test_off_the_ideal_plant_the_press_zeroes_the_sensor_clear_of_the_table_first():
    """Realistic plant, seed 1: the wrist sensor's bias and the unmodelled payload, read as contact, left the
    press's mean force 3.15 N off when it started touching the table without a tare. Zeroed 3 mm above the table
    and brought down onto it, the mean of the simulator's contact force is within issue 13's 0.3 N."""
    with on_plant(load_plant_spec("realistic"), 1):
        r = F.press("peg")
    assert r.steady_error_N < 0.3


def test_the_guarded_approach_press_counts_its_settling_from_the_first_contact():
    """Ideal plant: from 5 mm above at 20 mm/s the tool needs 0.25 s to reach the table; the settling is counted
    from the contact, so it is shorter than the whole run's time to settle would be."""
    r = F.press("peg", approach=True)
    assert r.steady_error_N < 0.2 and r.overshoot < 0.25
    assert 0.0 < r.settling_s < 0.5
