"""Step responses against the ideal unit mass (validation/step_response.py)."""

import numpy as np
import pytest

from cosmos_lang.validation.step_response import STEP_M, ideal_response, step_deviation

WN_RAD_S = 10.0
T_S = np.linspace(0.0, 1.0, 1001)
T_START = np.eye(4)


def _translation_response(axis: int, fraction: np.ndarray, offset_m=np.zeros(3)) -> np.ndarray:
    positions = np.tile(offset_m, (len(T_S), 1)).astype(float)
    positions[:, axis] += STEP_M * fraction
    return positions


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_the_ideal_response_deviates_by_nothing_and_ends_where_the_unit_mass_does(axis):
    positions = _translation_response(axis, ideal_response(T_S, WN_RAD_S))
    d = step_deviation(T_START, axis, T_S, positions, np.tile(np.eye(3), (len(T_S), 1, 1)), WN_RAD_S, False)
    assert d.main == pytest.approx(0.0, abs=1e-12) and d.cross == pytest.approx(0.0, abs=1e-12)
    still_to_go_m = STEP_M * (1.0 + WN_RAD_S) * np.exp(-WN_RAD_S)  # 1 - (1 + wn t) e^(-wn t) at t = 1 s
    assert d.final_position_error_m == pytest.approx(still_to_go_m, rel=1e-9)


def test_a_sag_is_the_final_error_and_a_rotation_step_has_none():
    sag_m = np.array([0.0, 0.0, -0.003])  # the whole response 3 mm low
    positions = _translation_response(0, np.ones_like(T_S), sag_m)
    d = step_deviation(T_START, 0, T_S, positions, np.tile(np.eye(3), (len(T_S), 1, 1)), WN_RAD_S, False)
    assert d.final_position_error_m == pytest.approx(0.003, rel=1e-12)
    assert d.cross == pytest.approx(0.003 / STEP_M, rel=1e-12)
    rotation = step_deviation(T_START, 4, T_S, np.zeros((len(T_S), 3)), np.tile(np.eye(3), (len(T_S), 1, 1)), WN_RAD_S, False)
    assert np.isnan(rotation.final_position_error_m)
