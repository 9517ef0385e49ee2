"""The plan's JSON form: `to_plain` writes it (`Plan.to_dict`), `from_plain` reads it back (`Plan.from_dict`).

The form, as `cosmos compile --json` prints it and a recording's `meta["plan"]` keeps it: every
dataclass is an object of its fields with its class name under "type"; a `Pose` is
{"position_m", "quat_wxyz"} (no type); an enum is its value; tuples and lists are lists; a
non-finite float is a string ("inf", "-inf", "nan").

Reading is driven by the annotations of the dataclasses (`typing.get_type_hints`), starting from
the class asked for: a field's type says what to build, "type" picks the member of a union, a string
becomes the enum, str or float the union allows (in that order). So a dataclass added to the plan
is read back with no code here, provided its annotations resolve at run time (no names imported
only under TYPE_CHECKING). A field missing from the JSON takes its default: a field added to a plan
dataclass needs one, or the recordings written before it cannot be read back
(tests/recording/test_old_recordings.py holds one). Fields the JSON has and the class does not are
ignored (a newer writer). Poses are taken bit for bit (`Pose.from_stored`), so that
`from_plain(to_plain(x))` equals `x` and writes the same JSON again.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import types
import typing
from enum import Enum
from typing import Any, Union

import numpy as np

from cosmos_lang.errors import PlanFormatError
from cosmos_lang.geometry.pose import Pose


def to_plain(value):
    """Dataclasses to dicts (with their type), poses to position + quaternion, for JSON."""
    if isinstance(value, Pose):
        return {"position_m": list(value.position_m), "quat_wxyz": list(value.quat_wxyz)}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        out = {"type": type(value).__name__}
        for f in dataclasses.fields(value):
            out[f.name] = to_plain(getattr(value, f.name))
        return out
    if isinstance(value, Enum):
        return value.value
    if isinstance(value, (list, tuple)):
        return [to_plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): to_plain(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    return value


def from_plain(value, hint, where: str):
    """`value` (JSON, as `to_plain` wrote it) as an instance of the type `hint`; `where` names it in errors."""
    origin = typing.get_origin(hint)
    if origin is Union or origin is types.UnionType:
        return _union(value, typing.get_args(hint), where)
    if origin is tuple:
        return _tuple(value, typing.get_args(hint), where)
    if hint is Any:
        return value
    if hint is Pose:
        return _pose(value, where)
    if isinstance(hint, type) and issubclass(hint, Enum):
        try:
            return hint(value)
        except ValueError:
            raise PlanFormatError(f"{value!r} is not a {hint.__name__} ({', '.join(m.value for m in hint)})",
                                  where=where) from None
    if dataclasses.is_dataclass(hint):
        return _dataclass(value, hint, where)
    if hint is float:
        if isinstance(value, str):
            return _float(value, where)
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return value  # as written: an int stays an int, so it is written back the same
    elif hint is np.ndarray:
        return np.asarray(value)
    elif hint is type(None):
        if value is None:
            return None
    elif hint in (str, int, bool) and type(value) is hint:
        return value
    raise PlanFormatError(f"expected {_name(hint)}, found {_found(value)}", where=where)


def _dataclass(value, cls, where: str):
    if not isinstance(value, dict) or value.get("type") != cls.__name__:
        raise PlanFormatError(f"expected a {cls.__name__}, found {_found(value)}", where=where)
    hints, kwargs = _hints(cls), {}
    for f in dataclasses.fields(cls):
        if not f.init:
            continue
        if f.name in value:
            kwargs[f.name] = from_plain(value[f.name], hints[f.name], f"{where}.{f.name}")
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            raise PlanFormatError(f"a {cls.__name__} without its `{f.name}`", where=where,
                                  hint="written by an older COSMOS that did not have it: record the run again")
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as exc:  # the class's own checks (`__post_init__`)
        raise PlanFormatError(f"not a valid {cls.__name__}: {exc}", where=where) from None


def _union(value, options: tuple, where: str):
    if value is None and type(None) in options:
        return None
    if isinstance(value, dict):
        if "type" in value:
            for option in options:
                if dataclasses.is_dataclass(option) and option.__name__ == value["type"]:
                    return _dataclass(value, option, where)
        elif Pose in options:
            return _pose(value, where)
    elif isinstance(value, bool):
        if bool in options:
            return value
    elif isinstance(value, str):
        for option in options:
            if isinstance(option, type) and issubclass(option, Enum) and value in option._value2member_map_:
                return option(value)
        if str in options:
            return value
        if float in options:
            return _float(value, where)
    elif isinstance(value, (int, float)):
        if float in options or int in options:
            return value
    elif isinstance(value, list):
        for option in options:
            if typing.get_origin(option) is tuple:
                return _tuple(value, typing.get_args(option), where)
    kinds = ", ".join(_name(o) for o in options)
    raise PlanFormatError(f"expected one of {kinds}, found {_found(value)}", where=where)


def _tuple(value, args: tuple, where: str) -> tuple:
    if not isinstance(value, list):
        raise PlanFormatError(f"expected a list, found {_found(value)}", where=where)
    if len(args) == 2 and args[1] is Ellipsis:
        return tuple(from_plain(v, args[0], f"{where}[{i}]") for i, v in enumerate(value))
    if len(args) != len(value):
        raise PlanFormatError(f"expected {len(args)} items, found {len(value)}", where=where)
    return tuple(from_plain(v, a, f"{where}[{i}]") for i, (v, a) in enumerate(zip(value, args)))


def _pose(value, where: str) -> Pose:
    if not (isinstance(value, dict) and isinstance(value.get("position_m"), list) and isinstance(value.get("quat_wxyz"), list)):
        raise PlanFormatError(f"expected a pose (position_m, quat_wxyz), found {_found(value)}", where=where)
    try:
        return Pose.from_stored(value["position_m"], value["quat_wxyz"])
    except ValueError as exc:
        raise PlanFormatError(f"not a pose: {exc}", where=where) from None


def _float(text: str, where: str) -> float:
    if text not in ("inf", "-inf", "nan"):  # the only strings `to_plain` writes for a float
        raise PlanFormatError(f"expected a number, found {text!r}", where=where)
    return float(text)


@functools.cache
def _hints(cls) -> dict[str, Any]:
    return typing.get_type_hints(cls)


def _name(hint) -> str:
    if hint is type(None):
        return "null"
    return getattr(hint, "__name__", None) or str(hint)


def _found(value) -> str:
    if isinstance(value, dict):
        return f"an object of type {value['type']!r}" if "type" in value else "an object"
    return "null" if value is None else f"{type(value).__name__} {value!r}"[:80]
