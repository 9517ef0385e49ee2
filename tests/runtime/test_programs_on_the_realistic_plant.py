"""Every example program on the realistic plant, 5 seeds, with the controller `cosmos run --plant realistic` uses.

Issue 13 asks that each meets its `expect`s there. Not all do yet: the cases marked below fail, each for
the reason given (measured; docs/plant.md). They are strict: a case that starts to pass must be
unmarked, and one that starts to fail is a regression. Two are on a knife-edge (MARGINAL): the
calibration's torque summed in another order (a rounding difference) made them pass; they are
expected to fail, not required to.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import cosmos_lang

ROOT = Path(__file__).resolve().parents[2]
PROGRAMS = sorted((ROOT / "programs").glob("*.cos"))
SEEDS = (1, 2, 3, 4, 5)
PEG = ("the peg lurches sideways with the joints' stick-slip under the force axis and rubs the hole's wall: the wall's "
       "friction reads as seated, or the tilted peg wedges short of the floor")
PANDA_START = ("the Panda's joint 7, its lightest (no rotor inertia is published), limit-cycles on the encoders' counts "
               "with the tick of delay: its estimated rate stays above the start's hold threshold (0.05-0.3 rad/s)")
FAILING = {
    **{("05_peg_in_hole.cos", seed): PEG for seed in (1, 2, 3)},
    **{("06_procedures_and_loops.cos", seed): PEG for seed in SEEDS},
    **{("07_spiral_search.cos", seed): "the spiral's step over the hole drops the peg while it moves sideways: the "
       "wall's impact trips the 40 N guard" for seed in (1, 2)},
    ("08_polishing_contour.cos", 2): "the circle's radius is 0.5 mm off at its first expect (0.5 mm allowed)",
    # The Panda on the realistic plant (issue 15: not done; measured 2026-12-18)
    **{(name, seed): PANDA_START for name, seed in (("10_panda_peg_in_hole.cos", 2), ("11_panda_contour.cos", 2),
                                                    ("12_panda_elbow_obstacle.cos", 1), ("12_panda_elbow_obstacle.cos", 5))},
    **{("10_panda_peg_in_hole.cos", seed): "the peg wedges 8 mm into the hole (as program 05's on the PUMA)" for seed in (1, 3, 4, 5)},
    **{("11_panda_contour.cos", seed): "the radius is 1.1 mm off at the first expect (0.5 mm allowed)" for seed in (1, 3, 5)},
    ("11_panda_contour.cos", 4): "the second arc ends 1.5 mm / 1.2 deg from its target: not reached",
}
MARGINAL = {("06_procedures_and_loops.cos", 5), ("08_polishing_contour.cos", 2)}


PANDA_SEEDS = (1, 2, 3)  # the Panda's programs on three seeds (CI's time; seeds 4 and 5 measured too, above)


def cases():
    for path in PROGRAMS:
        for seed in PANDA_SEEDS if "panda" in path.name else SEEDS:
            reason = FAILING.get((path.name, seed))
            strict = (path.name, seed) not in MARGINAL
            marks = [pytest.mark.xfail(strict=strict, reason=f"issue 13: {reason}")] if reason else []
            yield pytest.param(path, seed, marks=marks, id=f"{path.stem}-seed{seed}")


@pytest.mark.slow
@pytest.mark.parametrize("path, seed", list(cases()))
def test_the_program_meets_its_expects_on_the_realistic_plant(path, seed):
    recording = cosmos_lang.run_file(path, plant="realistic", seed=seed)
    assert recording.meta["plan"]["controller"]["identify_model"]  # what cosmos run does there
    summary = recording.meta["summary"]
    assert recording.meta["status"] == "success", recording.meta["message"]
    assert summary["expectations"] and all(e["passed"] for e in summary["expectations"])
