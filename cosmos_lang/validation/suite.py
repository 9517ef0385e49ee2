"""All validation experiments, as rows for `cosmos validate` (and pytest, in quick mode)."""

from __future__ import annotations

import time
from dataclasses import replace
from typing import Callable

import numpy as np

from cosmos_lang.plant.plant_spec import IDEAL, PlantSpec
from cosmos_lang.runtime.controller_choice import AUTO, choose, describe
from cosmos_lang.setpoints import ControllerConfig, TaskSpace
from cosmos_lang.validation import avoidance as AV
from cosmos_lang.validation import continuous_motion as CM
from cosmos_lang.validation import decoupling as D
from cosmos_lang.validation import distances as DIST
from cosmos_lang.validation import force as F
from cosmos_lang.validation import joint_limit_paths as JL
from cosmos_lang.validation import robustness as RB
from cosmos_lang.validation import singularities as S
from cosmos_lang.validation.plant_choice import choice, current, on_plant
from cosmos_lang.validation.report import Measure, Report, Row

# Thresholds of issue #3, in percent of the step (decoupling) and metres (singularities).
DECOUPLED_FREE = (2.0, 1.0)  # commanded axis, cross-coupling; friction off
DECOUPLED_FRICTION = (5.0, 2.0)  # friction on, compensation on
STATIC_ERROR_M = 0.0005  # issue #13: position error at the end of a 5 cm step
SINGULAR_TRACKING_M = 0.005
TORQUE_STEP_RATIO = 0.05  # per servo tick, friction off: what a switching treatment exceeds (0.13-0.42 measured)
# Issue #4: force control and obstacle avoidance.
FORCE_STEADY_N, FORCE_SETTLING_S, FORCE_OVERSHOOT = 0.2, 0.5, 0.25
# Issue #13: off the ideal plant, the decoupling and press rows are held to its bounds instead.
REALISTIC_DECOUPLED = (3.0, 2.0)
REALISTIC_PRESS = (0.3, 0.6, 0.25)  # mean force within, 2 % settling, overshoot


def _off_ideal() -> bool:
    return not current()[0].is_ideal


def _decoupling_bounds(friction: bool) -> tuple[float, float]:
    return REALISTIC_DECOUPLED if _off_ideal() else (DECOUPLED_FRICTION if friction else DECOUPLED_FREE)


def _press_bounds() -> tuple[float, float, float]:
    return REALISTIC_PRESS if _off_ideal() else (FORCE_STEADY_N, FORCE_SETTLING_S, FORCE_OVERSHOOT)
SLIDE_RMS_N, SLIDE_LATERAL_M = 1.0, 0.002
COMPLIANCE_YIELD_M, COMPLIANCE_HOLD_M, COMPLIANCE_HOLD_RAD = 0.05, 0.001, float(np.radians(0.5))
SWITCH_STEP_RATIO = 0.05
GOAL_M = 0.002
# Issue #12: continuous motion.
CONTOUR_FORCE_N, CONTOUR_RADIUS_MM, MIN_SPEED_SHARE = 0.5, 0.5, 0.5
SMOOTH_STEP_RATIO = 0.01  # torque step per tick, fraction of each joint's limit
STOP_DISTANCE_MM = 0.1  # the reported stopping distance against the setpoint's own travel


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
        _step_row("decoupling", "OSC, friction off: follows the unit-mass response", defaults[False], _decoupling_bounds(False), note),
        _step_row("decoupling", "OSC, friction on, compensation on", defaults[True], _decoupling_bounds(True), note),
        Row(
            "decoupling",
            "static position error 1 s after a 5 cm step, friction on",
            (Measure("max |error|", 1e3 * defaults[True].final_position_error_m, "mm", 1e3 * STATIC_ERROR_M),),
            f"{len(configurations)} configurations x 3 translation steps; the ideal response is within 0.025 mm by then",
        ),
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


def force_rows(quick: bool) -> list[Row]:
    rows = []
    steady_N, settling_s, overshoot = _press_bounds()
    for tool in ("peg",) if quick else ("peg", "probe"):
        r = F.press(tool)
        rows.append(
            Row(
                "force",
                f"pressing a table with 10 N along its normal ({tool})",
                (
                    Measure("steady error", r.steady_error_N, "N", steady_N),
                    Measure("2% settling", r.settling_s, "s", settling_s),
                    Measure("overshoot", 100 * r.overshoot, "%", 100 * overshoot),
                ),
                "contact force from the simulator; starts touching, at rest (off the ideal plant the sensor zeroed 3 mm "
                "above the table first)",
            )
        )
    a = F.press("peg", approach=True)
    rows.append(
        Row(
            "force",
            "pressing a table with 10 N from a guarded approach, 5 mm above it at 20 mm/s (peg)",
            (
                Measure("steady error", a.steady_error_N, "N", steady_N),
                Measure("2% settling after contact", a.settling_s, "s", settling_s),
                Measure("overshoot", 100 * a.overshoot, "%", 100 * overshoot),
            ),
            "contact force from the simulator; the force axis brings the tool down at its velocity limit (off the "
            "ideal plant the sensor zeroed first)",
        )
    )
    s = F.slide("probe")
    rows.append(
        Row(
            "force",
            "sliding 10 cm at 5 cm/s while pressing 10 N (probe)",
            (
                Measure("RMS force error", s.rms_error_N, "N", SLIDE_RMS_N),
                Measure("ticks without contact", s.ticks_without_contact, "", 0),
                Measure("lateral error", 1e3 * s.lateral_error_m, "mm", 1e3 * SLIDE_LATERAL_M),
            ),
            f"table friction 1; the tool slid {100 * s.distance_m:.1f} cm",
        )
    )
    c = F.compliance_under_push()
    rows.append(
        Row(
            "force",
            "compliance: zero stiffness on x and y, 5 N push along x for 1 s",
            (
                Measure("yield", 1e3 * c.yield_m, "mm", at_least=1e3 * COMPLIANCE_YIELD_M),
                Measure("z deviation", 1e3 * c.other_axes_m, "mm", 1e3 * COMPLIANCE_HOLD_M),
                Measure("orientation deviation", float(np.degrees(c.orientation_rad)), "deg", float(np.degrees(COMPLIANCE_HOLD_RAD))),
            ),
            "damping 3 /s on x and y",
        )
    )
    w = F.switching()
    rows.append(
        Row(
            "force",
            "bumpless switching: free -> z force into contact -> free",
            (
                Measure("torque step at switch 1", 100 * w.torque_steps[0], "% of limit", 100 * SWITCH_STEP_RATIO),
                Measure("torque step at switch 2", 100 * w.torque_steps[1], "% of limit", 100 * SWITCH_STEP_RATIO),
                Measure("snap-back", 1e3 * w.snap_back_m, "mm", None),
            ),
            f"pressing {w.pressed_N:.2f} N in between",
        )
    )
    return rows


def avoidance_rows(quick: bool) -> list[Row]:
    arm = AV.Arm(AV.TOOL)
    rows = []
    cases = AV.scenarios(arm)
    for name in ("box", "moving") if quick else tuple(cases):
        obstacle = cases[name]
        on, off = AV.reach(obstacle, True), AV.reach(obstacle, False)
        rows.append(
            Row(
                "obstacles",
                f"goal behind a {name} obstacle (FIRAS on every link)",
                (
                    Measure("contact ticks", on.contact_ticks, "", 0),
                    Measure("goal error", 1e3 * on.goal_error_m, "mm", 1e3 * GOAL_M),
                    Measure("min clearance", 1e3 * on.min_clearance_m, "mm", None),
                    Measure("without avoidance: contact ticks", off.contact_ticks, "", None),
                ),
                f"without avoidance: clearance {1e3 * off.min_clearance_m:.1f} mm, goal error {1e3 * off.goal_error_m:.1f} mm",
            )
        )
    on, off = AV.joint_limit(True), AV.joint_limit(False)
    rows.append(
        Row(
            "obstacles",
            "joint limits: a goal that needs joint 1 past its limit",
            (
                Measure("limit contact ticks", on.limit_contact_ticks, "", 0),
                Measure("margin to the limit", float(np.degrees(on.margin_rad)), "deg", at_least=0.5),
                Measure("without the potential: limit contact ticks", off.limit_contact_ticks, "", None),
            ),
            "the goal is 15 deg past the limit",
        )
    )
    return rows


def distance_rows(quick: bool) -> list[Row]:
    cases = 300 if quick else 2000
    rows = []
    for kind in DIST.KINDS:
        c = DIST.check(kind, cases)
        rows.append(
            Row(
                "distances",
                f"capsule to {kind}: exact distance against coal",
                (
                    Measure("max |error|", c.max_error_m, "m", DIST.COAL_TOLERANCE_M),
                    Measure("sign disagreements", c.sign_cases - c.sign_agreements, "", 0),
                ),
                f"{c.cases} random cases, {c.separated} separated; coal.collide on the rest",
            )
        )
    return rows


def contour_rows(quick: bool) -> list[Row]:
    rows = []
    for pieces, name in ((2, "two blended arcs"),) if quick else ((2, "two blended arcs"), (16, "16 moves, no blend")):
        c = CM.contour(pieces)
        free = ()
        if not quick and pieces == 2:  # frictionless joints, no compensation: the table's friction alone
            f = CM.contour(pieces, joint_friction=False)
            free = (
                Measure("joint friction off: contact force min", f.force_min_N, "N", None),
                Measure("max", f.force_max_N, "N", None),
                Measure("radius error", f.radius_error_mm, "mm", None),
            )
        rows.append(
            Row(
                "contour",
                f"circle r 40 mm pressed 8 N at 20 mm/s, {name} (probe)",
                (
                    Measure("min contact force", c.force_min_N, "N", at_least=CM.PRESS_N - CONTOUR_FORCE_N),
                    Measure("max contact force", c.force_max_N, "N", CM.PRESS_N + CONTOUR_FORCE_N),
                    Measure("max radius error", c.radius_error_mm, "mm", CONTOUR_RADIUS_MM),
                    Measure("min speed/V off the ends", 100 * c.min_speed_ratio, "%", at_least=100 * MIN_SPEED_SHARE),
                    Measure("max torque step/limit", 100 * c.torque_step_ratio, "%", None),
                ) + free,
                f"simulator's contact force on the table, from 0.2 s after the circle starts; measured tool point; "
                f"{c.duration_s:.1f} s; run {c.status}",
            )
        )
    return rows


def corner_rows(quick: bool) -> list[Row]:
    rows = []
    for blend_mm in (5.0, 0.0):
        q = CM.square(blend_mm)
        required = blend_mm > 0
        # the same run with frictionless joints and no compensation: what the setpoint alone asks of the motors
        free = () if quick or not required else (
            Measure("joint friction off: max torque step/limit", 100 * CM.square(blend_mm, joint_friction=False).torque_step_ratio, "%", None),
        )
        rows.append(
            Row(
                "corners",
                f"100 mm square at 100 mm/s in free space, {'5 mm blends' if required else 'no blend'} (move through)",
                (
                    Measure("min corner speed/V", 100 * q.min_corner_speed_ratio, "%", at_least=100 * MIN_SPEED_SHARE if required else None),
                    Measure("corner deviation", q.corner_deviation_mm, "mm", blend_mm if required else None),
                    Measure("max torque step/limit", 100 * q.torque_step_ratio, "%", 100 * SMOOTH_STEP_RATIO if required else None),
                ) + free,
                f"measured tool point within 10 mm of each corner; torque step on joint {q.torque_step_joint}; run {q.status}",
            )
        )
    return rows


def stop_rows(quick: bool) -> list[Row]:
    rows = []
    for kind, name in (("until", "an `until` fires"), ("guard", "a guard trips")):
        s = CM.smooth_stop(kind)
        free = () if quick else (
            Measure("joint friction off: max torque step/limit", 100 * CM.smooth_stop(kind, joint_friction=False).torque_step_ratio, "%", None),
        )
        rows.append(
            Row(
                "stops",
                f"200 mm line at 100 mm/s, {name} half-way",
                (
                    Measure("setpoint accel", s.peak_accel_m_s2, "m/s^2", CM.ACCEL_M_S2 * (1 + 1e-6)),
                    Measure("setpoint jerk", s.peak_jerk_m_s3, "m/s^3", CM.JERK_M_S3 * (1 + 1e-6)),
                    Measure("reported stop", s.reported_stop_mm, "mm", None),
                    Measure("stop distance: reported vs setpoint travel", abs(s.reported_stop_mm - s.setpoint_after_stop_mm), "mm", STOP_DISTANCE_MM),
                    Measure("max torque step/limit", 100 * s.torque_step_ratio, "%", 100 * SMOOTH_STEP_RATIO),
                ) + free,
                f"finite differences of desired_position_m at 1 kHz (limits 1 m/s^2, 40 m/s^3, +1e-6 for rounding); "
                f"the setpoint went {s.setpoint_after_stop_mm:.3f} mm after the brake began; outcome {s.outcome}",
            )
        )
    return rows


def robustness_rows(quick: bool) -> list[Row]:
    """Issue 13's margins: the largest model error (masses, friction) for which press and decoupling hold."""
    configurations = D.CONFIGURATIONS_DEG[:1] if quick else D.CONFIGURATIONS_DEG[:2]
    tolerance = 0.01 if quick else 0.0025
    directions = (("masses", 1), ("friction", 1)) if quick else (("masses", 1), ("masses", -1), ("friction", 1), ("friction", -1))
    names = {("masses", 1): "heavier links (mass and inertia, all together)", ("masses", -1): "lighter links",
             ("friction", 1): "more joint friction (viscous and Coulomb, all joints)", ("friction", -1): "less joint friction"}
    chosen = choice()
    controller = describe(ControllerConfig(disturbance_observer_rad_s=chosen.observer_rad_s, identify_model=chosen.identify_model))
    rows = []
    for kind, sign in directions:
        m = RB.margin(kind, sign, configurations, tolerance)
        held = m.held
        measures = (
            Measure("holds up to", 100 * abs(held.error) if held else 0.0, "%"),
            Measure("fails at", 100 * abs(m.failed.error) if m.failed else float("inf"), "%"),
        )
        for label, c in (("holding", held), ("failing", m.failed)):
            if c is not None:
                measures += (
                    Measure(f"{label}: axis", 100 * c.axis, "%"), Measure("cross", 100 * c.cross, "%"),
                    Measure("press mean error", c.press.steady_error_N, "N"), Measure("settling", c.press.settling_s, "s"),
                    Measure("overshoot", 100 * c.press.overshoot, "%"),
                )
        rows.append(Row(
            "robustness", f"the controller's model off: {names[kind, sign]}", measures,
            f"bisection to {100 * tolerance:g} % on 0-{100 * RB.LIMIT:g} %, {m.evaluations} runs; press (peg) and "
            f"decoupling with friction ({len(configurations)} configuration{'s' if len(configurations) > 1 else ''} "
            f"x 6 steps) within issue 13's bounds (3 % / 2 %; 0.3 N, 0.6 s, 25 %); "
            f"the controller: {controller}",
        ))
    return rows


def run_validation(quick: bool = False, progress: Callable[[str], None] | None = None,
                   plant_spec: PlantSpec = IDEAL, seed: int = 0, observer_rad_s=AUTO, model=AUTO) -> Report:
    """Every experiment; `quick` uses 2 of the 8 configurations and one case per singularity.

    `plant_spec`, `seed`: the plant every experiment runs on (docs/plant.md; default: the ideal one);
    `observer_rad_s` (a bandwidth, None: off) and `model` ("nominal", "identified"): the controller in every
    experiment; AUTO: the plant's defaults (runtime/controller_choice.py: on the ideal plant the paper's
    controller, off it the identified model; no observer).
    """
    config = choose(ControllerConfig(), plant_spec, model=model, observer_rad_s=observer_rad_s)
    with on_plant(plant_spec, seed, config.disturbance_observer_rad_s, config.identify_model):
        report = _run(quick, progress)
    plant = plant_spec.name if plant_spec.is_ideal else f"{plant_spec.name}, seed {seed}"
    if config.identify_model or config.disturbance_observer_rad_s is not None:
        plant += f", {describe(config)}"
    return replace(report, plant=plant)


def _run(quick: bool, progress: Callable[[str], None] | None) -> Report:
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
        ("force", lambda: force_rows(quick)),
        ("obstacles", lambda: avoidance_rows(quick)),
        ("distances", lambda: distance_rows(quick)),
        ("contour", lambda: contour_rows(quick)),
        ("corners", lambda: corner_rows(quick)),
        ("stops", lambda: stop_rows(quick)),
        ("joint limits", lambda: JL.rows(quick)),
        ("robustness", lambda: robustness_rows(quick)),
    )
    rows: list[Row] = []
    for name, make in sections:
        if progress:
            progress(name)
        rows.extend(make())
    return Report(tuple(rows), "quick" if quick else "full", time.perf_counter() - start)
