"""A trial's draw of the program's tolerances (`vary`), from the sweep's seed and the trial's index."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from cosmos_lang.lang.plan import Tolerance, TargetKind
from cosmos_lang.lang.units import in_unit

TOLERANCE_STREAM = 1  # SeedSequence([seed, index, 1]): apart from the plant's stream (trial.trial_seed)


def tolerance_rng(sweep_seed: int, index: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([int(sweep_seed), int(index), TOLERANCE_STREAM]))


def draw(tolerances: Sequence[Tolerance], rng: np.random.Generator) -> dict[str, float]:
    """label -> the deviation drawn [SI]: uniform within +-amount, or normal with sigma amount; one draw per
    tolerance in the program's order, so adding a tolerance at the end leaves the earlier ones' draws as they were."""
    drawn = {}
    for t in tolerances:
        drawn[t.label] = float(rng.uniform(-t.amount, t.amount) if t.distribution == "uniform" else rng.normal(0.0, t.amount))
    return drawn


def shown(tolerances: Sequence[Tolerance], drawn: dict[str, float]) -> dict[str, float]:
    """The drawn deviations as a trial's row shows them: `block.x [mm]` -> the value in the program's unit."""
    return {f"{t.label} [{t.unit}]" if t.unit else t.label: in_unit(drawn[t.label], t.unit) for t in tolerances}


def recompiles(tolerances: Sequence[Tolerance]) -> bool:
    """Whether a trial compiles the program anew: a frame's or a const's value varies (an object's does not)."""
    return any(t.target_kind is not TargetKind.OBJECT for t in tolerances)
