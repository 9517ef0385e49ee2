"""`vary`: a declaration's tolerance, checked, and the deviation a sweep's trial gives it (docs/sweeps.md).

An object's pose varies in the world: the plan keeps the pose the program declares (the controller's
knowledge of the cell), and the runtime places the simulated object at the deviated pose. A frame's
or a const's value varies in the program: the compiler, given the trial's deviations, declares the
deviated value. Without deviations (`cosmos run`, `cosmos check`) every value is nominal.
"""

from __future__ import annotations

import math
from typing import Mapping

from cosmos_lang.geometry.pose import POSE_AXES, deviated
from cosmos_lang.lang import ast, plan
from cosmos_lang.lang import units as U
from cosmos_lang.lang.check import Checker
from cosmos_lang.lang.scope import Scope
from cosmos_lang.lang.values import Frame, Quantity

AXIS_DIM = {axis: U.ANGLE if axis.startswith("r") else U.LENGTH for axis in POSE_AXES}  # x y z: lengths; rx ry rz: angles
MAX_AMOUNT = {U.LENGTH: 1.0, U.ANGLE: math.pi / 2}  # [m], [rad]: a tolerance, not a relocation


def tolerances(vary: ast.Vary, target: str, kind: plan.TargetKind, value, checker: Checker, scope: Scope) -> tuple[plan.Tolerance, ...]:
    """The checked tolerances of `vary` on the declaration of `target` (of `kind`, with its nominal `value`)."""
    found, seen = [], {}
    for item in vary.items:
        if kind is plan.TargetKind.CONST:
            if not isinstance(value, Quantity):
                raise checker.error(f"'{target}' is not a number: only a number varies by an amount", item.span,
                                    "a pose varies per axis: `frame f = ... vary x 2 mm`")
            dim, what = value.dim, f"the tolerance of '{target}'"
        elif kind is plan.TargetKind.FRICTION:  # `value`: the nominal coefficient
            dim, what = U.NONE, f"the tolerance of {target}'s friction"
        else:
            if kind is plan.TargetKind.FRAME and not isinstance(value, Frame):
                raise checker.error(f"'{target}' is known only at run time (captured with `here`): it cannot vary", item.span)
            if item.axis in seen:
                raise checker.error(f"the axis {item.axis} varies twice", item.span, f"the first is at column {seen[item.axis].column}")
            seen[item.axis] = item.span
            dim, what = AXIS_DIM[item.axis], f"the tolerance of '{target}' along {item.axis}"
        amount = checker.expect_positive(checker.eval(item.amount, scope), dim, what, item.amount.span, MAX_AMOUNT.get(dim))
        if kind is plan.TargetKind.FRICTION and amount >= value and item.distribution is ast.Distribution.UNIFORM:
            raise checker.error(f"the friction {value:g} would vary down to {value - amount:g}", item.amount.span,
                                "a friction stays > 0: vary it by less than its value (a normal draw is cut at a tenth of it)")
        found.append(plan.Tolerance(target, kind, item.axis, item.distribution, amount, U.display_unit(dim), item.span))
    return tuple(found)


def check_place(checker: Checker, span, *, top_level: bool) -> None:
    """A tolerance belongs to the program's setup: declared once, outside procedures, loops and branches."""
    if not top_level:
        raise checker.error("a tolerance (`vary`) is declared at the program's top level", span,
                            "declare the varied frame, const or object outside procedures, loops and branches")


def deviated_value(value, found: tuple[plan.Tolerance, ...], deviations: Mapping[str, float]):
    """A frame's or a const's value with the trial's deviations (`deviations`: label -> SI); as it is without."""
    drawn = {t: deviations[t.label] for t in found if t.label in deviations}
    if not drawn:
        return value
    if isinstance(value, Quantity):
        return Quantity(value.value + sum(drawn.values()), value.dim)
    if isinstance(value, Frame):
        return Frame(deviated(value.pose, {t.axis: d for t, d in drawn.items()}))
    return value  # pragma: no cover - `tolerances` accepts no other value


FRICTION_FLOOR = 0.1  # a drawn friction is at least this fraction of the nominal one (a normal draw's tail)


def as_built(p: plan.Plan, deviations: Mapping[str, float]) -> plan.AsBuilt:
    """The cell of this trial: each varied object's world pose, each varied fixture's friction."""
    declared = {o.name: o for o in (*p.obstacles, *p.fixtures)}
    offsets: dict[str, dict[str, float]] = {}
    friction: dict[str, float] = {}
    for t in p.tolerances:
        if t.label not in deviations:
            continue
        if t.target_kind is plan.TargetKind.OBJECT:
            offsets.setdefault(t.target, {})[t.axis] = deviations[t.label]
        elif t.target_kind is plan.TargetKind.FRICTION:
            nominal = declared[t.target].friction
            friction[t.target] = max(FRICTION_FLOOR * nominal, nominal + deviations[t.label])
    poses = {name: deviated(declared[name].pose, d) for name, d in offsets.items()}
    return plan.AsBuilt(poses, friction)

