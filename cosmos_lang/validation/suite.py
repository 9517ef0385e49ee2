"""All validation experiments, as rows for `cosmos validate` (and pytest, in quick mode)."""

from __future__ import annotations

import time
from typing import Callable

from cosmos_lang.setpoints import TaskSpace
from cosmos_lang.validation import decoupling as D
from cosmos_lang.validation import singularities as S
from cosmos_lang.validation.report import Measure, Report, Row

# Thresholds of issue #3, in percent of the step (decoupling) and metres (singularities).
DECOUPLED_FREE = (2.0, 1.0)  # commanded axis, cross-coupling; friction off
DECOUPLED_FRICTION = (5.0, 2.0)  # friction on, compensation on
SINGULAR_TRACKING_M = 0.005
TORQUE_STEP_RATIO = 0.05  # per servo tick, friction off: what a switching treatment exceeds (0.13-0.42 measured)


def _step_row(section: str, claim: str, steps: D.StepSet, limits: tuple[float, float] | None, note: str = "") -> Row:
    main_limit, cross_limit = limits if limits else (None, None)
    measures = (
        Measure("axis", 100 * steps.main, "%", main_limit),
        Measure("cross", 100 * steps.cross, "%", cross_limit),
        Measure("saturated", steps.saturated, "steps", 0 if limits else None),
    )
    return Row(section, claim, measures, note or f"{len(steps.deviations)} steps")


def decoupling_rows(configurations, defaults: dict[bool, D.StepSet]) -> list[Row]:
    note = f"{len(configurations)} configurations x 6 steps"
    return [
        _step_row("decoupling", "OSC, friction off: follows the unit-mass response", defaults[False], DECOUPLED_FREE, note),
        _step_row("decoupling", "OSC, friction on, compensation on", defaults[True], DECOUPLED_FRICTION, note),
    ]


def baseline_rows(configurations) -> list[Row]:
    return [
        _step_row("baselines", f"{name}, friction off (same steps)", D.baseline_steps(configurations, law), None, "for comparison")
        for name, law in D.BASELINES.items()
    ]


def two_rate_rows(configurations, defaults: dict[bool, D.StepSet]) -> list[Row]:
    rows = []
    for servo_hz, parameter_hz, label in ((1000, 250, "1/4, the defaults"), (1000, 100, "1/10"), (125, 40, "the 1987 rates")):
        for friction, limits in ((False, DECOUPLED_FREE), (True, DECOUPLED_FRICTION)):
            if (servo_hz, parameter_hz) == (1000, 250):
                steps = defaults[friction]  # the decoupling rows' experiment
            else:
                steps = D.osc_steps(configurations, friction=friction, servo_rate_hz=servo_hz, parameter_rate_hz=parameter_hz)
            rows.append(
                _step_row(
                    "two-rate",
                    f"servo {servo_hz} Hz, parameters {parameter_hz} Hz ({label}), friction {'on' if friction else 'off'}",
                    steps,
                    limits,
                )
            )
    return rows


def redundancy_rows(configurations) -> list[Row]:
    rows = []
    for friction, limits in ((False, DECOUPLED_FREE), (True, DECOUPLED_FRICTION)):
        steps = D.osc_steps(configurations, axes=range(3), friction=friction, task=TaskSpace.POSITION)
        rows.append(
            _step_row(
                "redundant",
                f"position-only task (section 7), friction {'on' if friction else 'off'}",
                steps,
                limits,
                f"{len(configurations)} configurations x 3 steps; cross-coupling on x, y, z",
            )
        )
    return rows


def singularity_rows(cases) -> list[Row]:
    rows = []
    for name, start, end in cases:
        real = S.run_case(name, start, end, friction=True)
        free = S.run_case(name, start, end, friction=False)
        rows.append(
            Row(
                "singularities",
                name,
                (
                    Measure("error", 1e3 * real.tracking_error_m, "mm", 1e3 * SINGULAR_TRACKING_M),
                    Measure("peak |G|/limit", real.peak_torque_ratio, "", 1.0),
                    Measure("NaN", real.nan_count + free.nan_count, "", 0),
                    Measure("max step/limit", free.max_torque_step_ratio, "", TORQUE_STEP_RATIO),
                ),
                f"min sigma {real.min_sigma_1_kg:.1e} /kg; torque step with friction off",
            )
        )
    return rows


def run_validation(quick: bool = False, progress: Callable[[str], None] | None = None) -> Report:
    """Every experiment; `quick` uses 2 of the 8 configurations and one case per singularity."""
    start = time.perf_counter()
    configurations = D.CONFIGURATIONS_DEG[:2] if quick else D.CONFIGURATIONS_DEG
    redundant = D.REDUNDANT_CONFIGURATIONS_DEG[:2] if quick else D.REDUNDANT_CONFIGURATIONS_DEG
    cases = [c for c in S.CASES if "through" in c[0]] if quick else S.CASES
    defaults: dict[bool, D.StepSet] = {}

    def decoupling() -> list[Row]:
        defaults.update({friction: D.osc_steps(configurations, friction=friction) for friction in (False, True)})
        return decoupling_rows(configurations, defaults)

    sections = (
        ("decoupling", decoupling),
        ("baselines", lambda: baseline_rows(configurations)),
        ("two-rate", lambda: two_rate_rows(configurations, defaults)),
        ("redundant", lambda: redundancy_rows(redundant)),
        ("singularities", lambda: singularity_rows(cases)),
    )
    rows: list[Row] = []
    for name, make in sections:
        if progress:
            progress(name)
        rows.extend(make())
    return Report(tuple(rows), "quick" if quick else "full", time.perf_counter() - start)
