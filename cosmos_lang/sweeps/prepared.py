"""What every worker of a sweep does once (compile the program, choose its controller), and per trial (draw)."""

from __future__ import annotations

from dataclasses import dataclass, replace

from cosmos_lang.sweeps.draws import draw, recompiles, shown, tolerance_rng
from cosmos_lang.sweeps.store import SweepError, SweepSettings, program_digest


@dataclass(frozen=True)
class Prepared:
    """The nominal plan (its controller chosen for the plant) and the plant, ready for any number of trials."""

    plan: object  # lang.plan.Plan
    plant_spec: object  # plant.plant_spec.PlantSpec
    settings: SweepSettings


@dataclass(frozen=True)
class TrialInputs:
    """What trial i runs: the plan (the nominal one, or compiled with its frames' and consts' draws), the cell as
    built (where the varied objects really are, the varied fixtures' friction), and the drawn values as its row
    shows them."""

    plan: object  # None when the program does not compile with this draw
    as_built: object  # lang.plan.AsBuilt: the varied objects' poses, the varied fixtures' friction
    values: dict
    compile_error: Exception | None = None  # lang.source.CompileError: a frame out of reach, ...


def observer_option(text: str):
    """`SweepSettings.observer` as `choose` takes it: AUTO, None (off) or a bandwidth [rad/s]."""
    from cosmos_lang.runtime.controller_choice import AUTO, observer_bandwidth

    return AUTO if text == "auto" else observer_bandwidth(text)


def prepare(settings: SweepSettings) -> Prepared:
    """Compile `settings.program` (it must be the program the sweep started with) for `settings.plant`."""
    from cosmos_lang.lang.api import compile_file
    from cosmos_lang.plant.plant_spec import load_plant_spec

    plan = compile_file(settings.program)
    if program_digest(plan) != settings.digest:
        raise SweepError("the program (or a file it includes) has changed since the sweep started: its trials "
                         "would not be of one program", where=settings.program,
                         hint="restore the program, or start a new sweep (another --out)")
    spec = load_plant_spec(settings.plant)
    return Prepared(_for_plant(plan, spec, settings), spec, settings)


def _for_plant(plan, spec, settings: SweepSettings):
    from cosmos_lang.runtime.controller_choice import choose

    config = choose(plan.controller, spec, model=settings.model, observer_rad_s=observer_option(settings.observer))
    return replace(plan, controller=config)


def trial_inputs(prepared: Prepared, index: int) -> TrialInputs:
    """Trial `index`'s draw of the tolerances, applied (with `compile_error` if the program does not compile
    with it: a varied frame out of reach, say; the trial fails there)."""
    from cosmos_lang.lang.api import compile_file
    from cosmos_lang.lang.source import CompileError
    from cosmos_lang.lang.plan import AsBuilt
    from cosmos_lang.lang.tolerances import as_built

    plan, settings = prepared.plan, prepared.settings
    if not plan.tolerances:
        return TrialInputs(plan, AsBuilt(), {})
    tolerances = plan.tolerances
    drawn = draw(tolerances, tolerance_rng(settings.seed, index))
    values = shown(tolerances, drawn)
    if recompiles(tolerances):
        try:
            plan = _for_plant(compile_file(settings.program, deviations=drawn), prepared.plant_spec, settings)
        except CompileError as error:  # CompileErrors is one too: its first error says where
            return TrialInputs(None, AsBuilt(), values, error)
    return TrialInputs(plan, as_built(plan, drawn), values)
