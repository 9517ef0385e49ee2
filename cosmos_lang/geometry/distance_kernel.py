"""`distance.py`'s functions compiled with numba, for the avoidance kernel (control/avoidance_kernel.py).

Each function of distance.py is recompiled from its own code object in a namespace where the functions it
calls are the compiled ones, so that numba, which resolves a callee by its global name, calls compiled code
throughout. The source stays one: the plain functions (distance.py) are the reference the checker runs, these
are the same lines compiled; tests/geometry/test_distance.py runs its oracles on both and checks they agree.
numba's cache keys each on distance.py (its file and line), as it did when the decorators were in the file.
"""

from __future__ import annotations

import types

from numba import njit

from cosmos_lang.geometry import distance as _source

FUNCTIONS = ("_box", "_cylinder2", "_cone2", "_point", "point_signed_distance", "_piece", "_box_inside", "_div", "_box_t",
             "_segment_axis_t", "_crossings", "_inside_t", "_f_slope", "_search_t", "_to_local", "_rotate",
             "capsule_distance")


def _compiled() -> dict[str, object]:
    namespace = dict(vars(_source))  # the constants (BOX, ..., _SLOPE) and, once replaced below, the callees
    for name in FUNCTIONS:
        plain = getattr(_source, name)
        twin = types.FunctionType(plain.__code__, namespace, plain.__name__, plain.__defaults__, plain.__closure__)
        twin.__qualname__, twin.__doc__, twin.__module__ = plain.__qualname__, plain.__doc__, _source.__name__
        namespace[name] = njit(cache=True)(twin)  # compiled at its first call, callees looked up in `namespace` then
    return {name: namespace[name] for name in FUNCTIONS}


_KERNELS = _compiled()
capsule_distance = _KERNELS["capsule_distance"]
point_signed_distance = _KERNELS["point_signed_distance"]
