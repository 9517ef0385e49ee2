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
        else:
            if kind is plan.TargetKind.FRAME and not isinstance(value, Frame):
                raise checker.error(f"'{target}' is known only at run time (captured with `here`): it cannot vary", item.span)
            if item.axis in seen:
                raise checker.error(f"the axis {item.axis} varies twice", item.span, f"the first is at column {seen[item.axis].column}")
            seen[item.axis] = item.span
            dim, what = AXIS_DIM[item.axis], f"the tolerance of '{target}' along {item.axis}"
        amount = checker.expect_positive(checker.eval(item.amount, scope), dim, what, item.amount.span, MAX_AMOUNT.get(dim))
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


def deviated_objects(tolerances_: tuple[plan.Tolerance, ...], deviations: Mapping[str, float], poses: Mapping[str, object]) -> dict:
    """name -> the world pose of each varied object on this trial (`poses`: the declared ones)."""
    by_object: dict[str, dict[str, float]] = {}
    for t in tolerances_:
        if t.target_kind is plan.TargetKind.OBJECT and t.label in deviations:
            by_object.setdefault(t.target, {})[t.axis] = deviations[t.label]
    return {name: deviated(poses[name], offsets) for name, offsets in by_object.items()}

