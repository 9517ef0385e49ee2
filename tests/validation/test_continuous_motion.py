"""The continuous-motion experiments (issue 12): their programs, and the figures of the smooth stops."""

from __future__ import annotations

import numpy as np
import pytest

from cosmos_lang.lang.api import compile_source
from cosmos_lang.validation import continuous_motion as C


@pytest.mark.parametrize("pieces", [2, 16])
def test_circle_programs_compile_to_the_contour(pieces):
    plan = compile_source(C.circle_program(pieces), "circle.cos")
    assert len(plan.instructions) > 0
    if pieces == 16:  # every corner of the polygon is on the circle
        text = C.circle_program(16)
        corners = [line for line in text.splitlines() if line.strip().startswith("move to centre")]
        assert len(corners) == 16
        for line in corners:
            x, y = (float(v.split()[0]) for v in line.split("trans(")[1].split(",")[:2])
            assert np.hypot(x, y) == pytest.approx(40.0, abs=1e-5)


def test_square_program_passes_four_corners_of_a_100_mm_square():
    corners = np.array(C.SQUARE_CORNERS_MM, dtype=float)
    sides = np.linalg.norm(np.diff(np.vstack([corners, corners[:1]]), axis=0), axis=1)
    assert np.allclose(sides, 100.0)
    compile_source(C.square_program(5), "square.cos")


@pytest.fixture(scope="module", params=["until", "guard"])
def stop(request):
    return C.smooth_stop(request.param)


def test_smooth_stop_keeps_the_setpoint_within_its_limits(stop):
    # second and third differences of a jerk-limited setpoint are averages of its acceleration and jerk
    assert stop.peak_accel_m_s2 <= C.ACCEL_M_S2 * (1 + 1e-6)
    assert stop.peak_jerk_m_s3 <= C.JERK_M_S3 * (1 + 1e-6)


def test_reported_stopping_distance_is_the_setpoint_travel(stop):
    # from 100 mm/s at 1 m/s^2 and 40 m/s^3: V^2/2a + V a/2j = 5 mm + 1.25 mm (docs/motion.md, "Figures")
    assert stop.reported_stop_mm == pytest.approx(6.25, abs=0.05)
    assert stop.setpoint_after_stop_mm == pytest.approx(stop.reported_stop_mm, abs=0.1)
    assert stop.outcome == ("stopped" if "guard" not in stop.outcome else "guard")


def test_a_run_that_fails_before_the_square_has_no_figures_and_says_why():
    """On the realistic plant, seed 1, with frictionless joints and no observer, the arm sags 2.5 mm under the
    model's gravity error and the move to the square's start is not reached: NaN figures (which fail their
    bounds in `cosmos validate`), the outcome in the status, no crash."""
    from cosmos_lang.plant.plant_spec import load_plant_spec
    from cosmos_lang.validation.plant_choice import on_plant

    with on_plant(load_plant_spec("realistic"), 1):
        q = C.square(5.0, joint_friction=False)
    assert np.isnan(q.min_corner_speed_ratio) and np.isnan(q.torque_step_ratio)
    assert q.status.startswith("failed before the square: line 4: not reached")
