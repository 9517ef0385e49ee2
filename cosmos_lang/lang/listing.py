"""A plan as text, one line per instruction: what `cosmos compile` prints for people."""

from __future__ import annotations

import numpy as np

from cosmos_lang.geometry.pose import Pose
from cosmos_lang.geometry.transforms import rpy_from_matrix
from cosmos_lang.lang import plan
from cosmos_lang.lang import units as U
from cosmos_lang.lang.plan import FrameKind, SegmentKind, WrenchKind
from cosmos_lang.setpoints.motion import MotionLimits
from cosmos_lang.setpoints.profiles import Profile
from cosmos_lang.wording import counted

AXES = ("x", "y", "z", "rx", "ry", "rz")
OPS = {"<": "<", "<=": "<=", ">": ">", ">=": ">=", "==": "==", "!=": "!="}


def _mm(vector_m) -> str:
    return "(" + ", ".join(f"{round(1e3 * v, 1) + 0.0:.1f}" for v in vector_m) + ") mm"


def pose_text(pose: Pose) -> str:
    rpy = np.degrees(rpy_from_matrix(pose.rotation))
    return f"{_mm(pose.position_m)} rpy({', '.join(f'{round(a, 1) + 0.0:.1f}' for a in rpy)}) deg"


def target_text(target) -> str:
    if isinstance(target, plan.PoseTarget):
        return pose_text(target.pose)
    if isinstance(target, plan.JointTarget):
        return "joints(" + ", ".join(f"{np.degrees(q):.1f}" for q in target.q_rad) + ") deg"
    if isinstance(target, plan.CapturedTarget):
        return f"[{target.name}] captured, composed"
    if isinstance(target, plan.RelativeTarget):
        frame = target.frame if isinstance(target.frame, str) else "a fixed frame"
        return f"by {pose_text(target.delta)} in {frame}"
    if isinstance(target, plan.ObstacleTarget):
        return f"obstacle {target.name} (moving: where it is now)"
    if isinstance(target, plan.PathTarget):
        points = [target_text(p) for p in target.points]
        if target.arc:
            return f"arc via {_mm(target.points[0].pose.position_m) if isinstance(target.points[0], plan.PoseTarget) else points[0]} to {points[1]}"
        return "through " + "; ".join(points)
    return "-"


def _frame(spec: plan.FrameSpec) -> str:
    match spec.kind:
        case FrameKind.WORLD | FrameKind.TOOL:
            return spec.kind.value
        case FrameKind.CAPTURED:
            return f"[{spec.name}]"
        case FrameKind.FIXED:
            return spec.name or "a fixed frame"
    raise ValueError(f"not a frame kind: {spec.kind!r}")


def condition_text(c) -> str:
    if isinstance(c, bool):
        return str(c).lower()
    if isinstance(c, plan.Compare):
        unit = next((_unit(v) for v in (c.left, c.right) if not isinstance(v, (int, float))), "")
        return f"{_operand(c.left, unit)} {OPS[c.op]} {_operand(c.right, unit)}"
    if isinstance(c, plan.Flag):
        return c.name
    if isinstance(c, plan.Contact):
        return "contact"
    if isinstance(c, plan.Logic):
        return f"({condition_text(c.left)} {c.op} {condition_text(c.right)})"
    if isinstance(c, plan.Negation):
        return f"not {condition_text(c.operand)}"
    return repr(c)


def _unit(v) -> str:
    if isinstance(v, plan.WrenchValue):
        return "N" if v.kind is WrenchKind.FORCE else "N m"
    if isinstance(v, plan.AngleValue):
        return "deg"
    if isinstance(v, (plan.Apply, plan.VariableValue)):
        return v.unit
    return "mm"


def _operand(v, unit: str = "") -> str:
    if isinstance(v, plan.WrenchValue):
        axis = "" if v.axis is None else f" {AXES[v.axis + (3 if v.kind is WrenchKind.MOMENT else 0)]}"
        return f"{v.kind}{axis} in {_frame(v.frame)}"
    if isinstance(v, plan.DistanceValue):
        return f"distance to {target_text(v.target)}"
    if isinstance(v, plan.ClearanceValue):
        return "clearance"
    if isinstance(v, plan.PositionValue):
        return f"position {AXES[v.axis]} in {_frame(v.frame)}"
    if isinstance(v, plan.AngleValue):
        return f"angle{'' if v.axis is None else ' ' + AXES[v.axis]} to {target_text(v.target)}"
    if isinstance(v, plan.VariableValue):
        return v.name
    if isinstance(v, plan.Apply):
        same_unit = v.function in ("+", "-", "abs", "min", "max")  # constants inside share the result's unit
        args = [_operand(a, v.unit if same_unit else "") for a in v.args]
        if v.function in "+-*/":
            return f"({args[0]} {v.function} {args[1]})"
        return f"{v.function}({', '.join(args)})"
    if unit in ("mm", "deg"):
        return f"{U.in_unit(v, unit):g} {unit}"
    return f"{v:g} {unit}".rstrip()


def _printed(item) -> str:
    if isinstance(item, str):
        return item
    if isinstance(item, plan.PrintCondition):
        return f"[{condition_text(item.condition)}]"
    if isinstance(item, plan.CapturedTarget):
        return f"[{item.name}]"
    if isinstance(item, plan.PrintValue):
        return f"[{_operand(item.value, item.unit)}]"
    return _operand(item)


def _limits(s: plan.Segment) -> str:
    """The speed limit of a Cartesian motion, and every limit, profile or blend that is not the default."""
    limits, default, text = s.limits, MotionLimits(), ""
    if s.kind in (SegmentKind.LINE, SegmentKind.GOAL, SegmentKind.PATH):
        text += f"  v<={1e3 * limits.v_max_m_s:g} mm/s"
        if limits.w_max_rad_s != default.w_max_rad_s:
            text += f"  w<={np.degrees(limits.w_max_rad_s):g} deg/s"
        if s.kind is not SegmentKind.GOAL and limits.a_max_m_s2 != default.a_max_m_s2:
            text += f"  a<={1e3 * limits.a_max_m_s2:g} mm/s^2"
        if s.kind is not SegmentKind.GOAL and limits.j_max_m_s3 != default.j_max_m_s3:
            text += f"  j<={limits.j_max_m_s3:g} m/s^3"
    elif s.kind is SegmentKind.JOINTS:
        if limits.w_max_rad_s != default.w_max_rad_s:
            text += f"  qd<={np.degrees(limits.w_max_rad_s):g} deg/s"
        if limits.alpha_max_rad_s2 != default.alpha_max_rad_s2:
            text += f"  qdd<={np.degrees(limits.alpha_max_rad_s2):g} deg/s^2"
        if limits.j_max_rad_s3 != default.j_max_rad_s3:
            text += f"  qddd<={np.degrees(limits.j_max_rad_s3):g} deg/s^3"
    if s.kind in (SegmentKind.LINE, SegmentKind.JOINTS) and s.profile is not Profile.JERK_LIMITED:
        text += "  smooth" if s.profile is Profile.MINIMUM_JERK else f"  {s.profile}"
    if s.blend_m > 0:
        text += f"  blend {1e3 * s.blend_m:g} mm"
    return text


def _segment(s: plan.Segment) -> str:
    text = f"{s.kind:<6} {target_text(s.target) if s.target is not None else ''}".rstrip()
    text += _limits(s)
    if s.compliance is not None:
        force = [AXES[i] for i, f in enumerate(s.compliance.force_axes) if f]
        text += f"  comply(force {' '.join(force) or '-'})"
    for stop in s.stops:
        text += f"  until {condition_text(stop.condition)}" + (f" as {stop.label}" if stop.label else "")
    if s.timeout_s is not None and np.isfinite(s.timeout_s):
        text += f"  {'for' if s.timeout_is_end else 'timeout'} {s.timeout_s:g} s"
        if s.timeout_label:
            text += f" as {s.timeout_label}"
    if s.guards:
        text += f"  guards {len(s.guards)}"
    return text


def instruction_text(i) -> str:
    match i:
        case plan.Segment():
            return _segment(i)
        case plan.Capture():
            return f"here   {i.name}"
        case plan.Branch():
            return f"unless {condition_text(i.condition)} goto {i.target}"
        case plan.Jump():
            return f"goto   {i.target}"
        case plan.Expect():
            return i.text if i.text.startswith("expect") else f"expect {i.text}"
        case plan.Print():
            return "print  " + " ".join(_printed(x) for x in i.items)
        case plan.SetVariable():
            unit = i.value.unit if isinstance(i.value, (plan.Apply, plan.VariableValue)) else ""
            return f"set    {i.name} = {_operand(i.value, unit)}"
        case plan.Halt():
            return "stop"
    return type(i).__name__


def listing(p: plan.Plan) -> str:
    """The plan's instructions, numbered, each with the line of source it came from."""
    width = len(str(len(p.instructions)))
    rows = [
        f"{p.filename}: {counted(len(p.instructions), 'instruction')}, {counted(len(p.segments()), 'motion segment')}, "
        f"{counted(len(p.obstacles), 'obstacle')}, {counted(len(p.fixtures), 'fixture')}, tool {p.tool.name}"
    ]
    for k, i in enumerate(p.instructions):
        rows.append(f"{k:>{width}}  {instruction_text(i):<90}  {i.span.filename}:{i.span.line}")
    if p.tolerances:
        rows.append(f"{counted(len(p.tolerances), 'tolerance')} (`cosmos sweep` draws them per trial; `cosmos run` uses the nominal values):")
        rows += [f"  {tolerance_text(t):<92}  {t.span.filename}:{t.span.line}" for t in p.tolerances]
    return "\n".join(rows)


def tolerance_text(t: plan.Tolerance) -> str:
    """`block.x: the object's pose, uniform within +-2 mm` / `... normal, sigma 1 deg`."""
    amount = U.in_unit(t.amount, t.unit)
    spread = f"uniform within +-{amount:g}" if t.distribution == "uniform" else f"normal, sigma {amount:g}"
    where = {"object": "the object's pose in the world", "frame": "the frame", "const": "the const"}[t.target_kind.value]
    return f"{t.label}: {where}, {spread}{(' ' + t.unit) if t.unit else ''}"
