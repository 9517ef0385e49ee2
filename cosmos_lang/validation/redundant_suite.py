"""`cosmos validate --robot panda`: the redundant arm's rows (issue 15), from validation/redundant_arm.py.

The decoupling rows are the PUMA's (the paper's steps, its bounds); the null-space rows are the
issue's: a posture change with the tool held, the joint limits' potential in the null space, the
elbow pushed and let go; then the PUMA's force rows, an obstacle course for the elbow (program 12's
motion) and the Panda's singular configurations. Every figure from the simulator, on the ideal plant.
"""

from __future__ import annotations

import time
from typing import Callable

import numpy as np

from cosmos_lang.validation import avoidance as AV
from cosmos_lang.validation import redundant_arm as R
from cosmos_lang.validation.report import Measure, Report, Row
from cosmos_lang.validation.suite import (DECOUPLED_FREE, DECOUPLED_FRICTION, FORCE_OVERSHOOT, FORCE_SETTLING_S, FORCE_STEADY_N,
                                          GOAL_M, SINGULAR_TRACKING_M, SLIDE_RMS_N, TORQUE_STEP_RATIO, _step_row)

# Issue 15's null-space bounds.
HELD_TOOL_MM, HELD_TOOL_DEG, POSTURE_SWING_DEG = 0.5, 0.2, 20.0
LIMIT_INSIDE_DEG = 2.0
PUSH_TOOL_MM, PUSH_TOOL_DEG, PUSH_RETURN_DEG = 1.0, 0.5, 0.5  # the tool not moving (within 1 mm); the elbow back
STRAIGHT_MM = 1.0  # the tool's straight line past the elbow's obstacle


def decoupling_rows(quick: bool) -> list[Row]:
    configurations = None
    if quick:
        ready = R.panda().params.configuration("ready")
        configurations = [ready + np.radians(offset) for offset in R.STEP_OFFSETS_DEG[:2]]
    count = 2 if quick else len(R.STEP_OFFSETS_DEG)
    note = f"{count} configurations around the ready pose x 6 steps (5 cm, 10 deg)"
    rows = [_step_row("decoupling", "OSC, friction off: follows the unit-mass response", R.steps(False, configurations), DECOUPLED_FREE, note),
            _step_row("decoupling", "OSC, friction on, compensation on", R.steps(True, configurations), DECOUPLED_FRICTION, note),
            _step_row("decoupling", "the stretched arm, its elbow on its limit (near the elbow singularity)", R.steps(True, [R.stretched()]),
                      None, "6 steps; none may saturate")]
    stretched = rows[-1]
    rows[-1] = Row(stretched.section, stretched.claim, (Measure("saturated", stretched.measures[2].value, "steps", 0),), stretched.note)
    return rows


def null_space_rows() -> list[Row]:
    rows = []
    for friction in (False, True):
        h = R.posture_change(friction)
        rows.append(Row("null space", f"posture change with the tool held, joint friction {'on' if friction else 'off'}", (
            Measure("tool moves", h.position_mm, "mm", HELD_TOOL_MM),
            Measure("tool turns", h.angle_deg, "deg", HELD_TOOL_DEG),
            Measure("joints swing", float(np.abs(h.swing_deg).max()), "deg", at_least=POSTURE_SWING_DEG),
        ), "joint 3's posture 40 deg from the ready pose; posture kp 25 /s^2"))
    on, off = R.toward_a_limit(True), R.toward_a_limit(False)
    rows.append(Row("null space", "a posture task pulling joint 1 60 deg past its limit, the limits' potential in the null space", (
        Measure("closest to a limit", on.inside_deg, "deg", at_least=LIMIT_INSIDE_DEG),
        Measure("tool strays", on.position_mm, "mm", 1e3 * GOAL_M),
        Measure("without the potential: closest to a limit", off.inside_deg, "deg", None),
        Measure("tool strays", off.position_mm, "mm", None),
    ), "joint 1 starts 16 deg from its limit; the tool held where it is"))
    p, unsensed = R.pushed_elbow(), R.pushed_elbow(observer_rad_s=None)
    rows.append(Row("null space", f"the elbow pushed with {p.force_N:g} N for {R.PUSH_S[1] - R.PUSH_S[0]:g} s, then let go", (
        Measure("joints swing", p.joints_moved_deg, "deg", None),
        Measure("tool during the push", p.tool_during_mm, "mm", PUSH_TOOL_MM),
        Measure("tool turns", p.tool_during_deg, "deg", PUSH_TOOL_DEG),
        Measure("joints after", p.joints_after_deg, "deg", PUSH_RETURN_DEG),
        Measure("without the observer: tool", unsensed.tool_during_mm, "mm", None),
        Measure("tool turns", unsensed.tool_during_deg, "deg", None),
    ), f"posture task at the ready pose; no sensor feels the push: the disturbance observer ({R.OBSERVER_RAD_S:g} rad/s) "
       "estimates it and the controller cancels the share the task feels"))
    return rows


def force_rows() -> list[Row]:
    rows = []
    for name, r in R.presses().items():
        claim = ("pressing a table with 10 N from a guarded approach, 5 mm above it at 20 mm/s (peg)" if name == "approach"
                 else f"pressing a table with 10 N along its normal ({name})")
        rows.append(Row("force", claim, (
            Measure("steady error", r.steady_error_N, "N", FORCE_STEADY_N),
            Measure("2% settling", r.settling_s, "s", FORCE_SETTLING_S),
            Measure("overshoot", 100 * r.overshoot, "%", 100 * FORCE_OVERSHOOT),
        ), "contact force from the simulator; at qdown; the Panda's force loop (sim/panda.toml: kp 0.5, ki 30 /s, kv 120 /s)"))
    s = R.slide()
    rows.append(Row("force", "sliding 10 cm at 5 cm/s while pressing 10 N (probe)", (
        Measure("RMS force error", s.rms_error_N, "N", SLIDE_RMS_N),
        Measure("ticks without contact", s.ticks_without_contact, "", 0),
    ), "table friction 1"))
    return rows


def obstacle_rows(quick: bool) -> list[Row]:
    """The PUMA's obstacle rows (validation/avoidance.py: goals behind obstacles, a goal past joint 1's limit) from the
    Panda's ready pose, then program 12's elbow post."""
    params = R.panda().params
    rows = []
    cases = AV.scenarios(AV.Arm(AV.TOOL, params), AV.redundant_start(params))
    for name in ("box", "moving") if quick else tuple(cases):
        on, off = AV.reach(cases[name], True, params), AV.reach(cases[name], False, params)
        local = AV.reach(cases[name], True, params, circulation=False)
        rows.append(Row("obstacles", f"goal behind a {name} obstacle (FIRAS on every link)", (
            Measure("contact ticks", on.contact_ticks, "", 0),
            Measure("goal error", 1e3 * on.goal_error_m, "mm", 1e3 * GOAL_M),
            Measure("min clearance", 1e3 * on.min_clearance_m, "mm", None),
            Measure("without avoidance: contact ticks", off.contact_ticks, "", None),
            Measure("FIRAS alone (no circulation): goal error", 1e3 * local.goal_error_m, "mm", None),
        ), f"from the ready pose, 45 cm along y; the wrist's repulsion turned round the obstacle (obstacle_circulation); "
           f"without avoidance: clearance {1e3 * off.min_clearance_m:.1f} mm"))
    on, off = AV.joint_limit(True, params), AV.joint_limit(False, params)
    rows.append(Row("obstacles", "joint limits: a goal that needs joint 1 past its limit", (
        Measure("limit contact ticks", on.limit_contact_ticks, "", 0),
        Measure("margin to the limit", float(np.degrees(on.margin_rad)), "deg", at_least=0.5),
        Measure("without the potentials: limit contact ticks", off.limit_contact_ticks, "", None),
    ), "the goal 15 deg past the limit; the other joints take up the rest"))
    on, off = R.elbow_post(True), R.elbow_post(False)
    return rows + [Row("obstacles", "the tool straight along 500 mm past a post where the elbow goes (programs/12), links repelled in the null space", (
        Measure("contact ticks", on.contact_ticks, "", 0),
        Measure("tool off its line", on.off_line_mm, "mm", STRAIGHT_MM),
        Measure("tool turns", on.turn_deg, "deg", None),
        Measure("goal error", on.goal_error_mm, "mm", 1e3 * GOAL_M),
        Measure("links repelled through the task: goal error", off.goal_error_mm, "mm", None),
        Measure("min clearance", on.min_clearance_mm, "mm", None),
        Measure("links repelled through the task: tool off its line", off.off_line_mm, "mm", None),
        Measure("tool turns", off.turn_deg, "deg", None),
    ), "without the post's repulsion the same motion runs the elbow 85 mm into it")]


def singularity_rows() -> list[Row]:
    rows = []
    for name, start, end in R.SINGULAR_CASES:
        real, free = R.singular_case(name, start, end, True), R.singular_case(name, start, end, False)
        rows.append(Row("singularities", name, (
            Measure("error", 1e3 * real.tracking_error_m, "mm", 1e3 * SINGULAR_TRACKING_M),
            Measure("peak |G|/limit", real.peak_torque_ratio, "", 1.0),
            Measure("NaN", real.nan_count + free.nan_count, "", 0),
            Measure("max step/limit", free.max_torque_step_ratio, "", TORQUE_STEP_RATIO),
        ), f"min sigma {real.min_sigma_1_kg:.1e} /kg; torque step with friction off"))
    return rows


def run_redundant_validation(quick: bool = False, progress: Callable[[str], None] | None = None) -> Report:
    """Every row of the Panda's validation (`quick`: 2 step configurations of 4); about 15 s."""
    start = time.perf_counter()
    rows: list[Row] = []
    for name, make in (("decoupling", lambda: decoupling_rows(quick)), ("null space", null_space_rows), ("force", force_rows),
                       ("obstacles", lambda: obstacle_rows(quick)), ("singularities", singularity_rows)):
        if progress:
            progress(name)
        rows.extend(make())
    return Report(tuple(rows), "quick" if quick else "full", time.perf_counter() - start, plant="ideal, Franka Emika Panda")
