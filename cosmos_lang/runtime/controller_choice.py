"""The controller's settings for the arm it drives: what `cosmos run`, `validate`, the REPL and `run_file` choose.

On the ideal plant the controller is the paper's: its model is exact and sensed exactly, and
nothing is added (every figure of docs/controller.md is the 1987 controller's). Off it, a cell's
integrator would calibrate the arm first; that is the default there, and can be said otherwise:

- the model: `identified` (the arm's friction and weight measured before the task,
  runtime/identification.py; the default off the ideal plant) or `nominal` (the parameter file);
- the disturbance observer (control/disturbance_observer.py) at a bandwidth, or off (the default
  everywhere: with the identified model it makes the realistic steps and presses worse, measured
  in docs/plant.md; it is for what a calibration cannot see, a load picked up, say);
- with joint rates estimated from encoders (no tachometers), the force axes' velocity limits
  watch the velocity through a LIMIT_FILTER_HZ low-pass: a sensor property, not a choice.
"""

from __future__ import annotations

from dataclasses import replace
from enum import Enum

from cosmos_lang.errors import ModelError
from cosmos_lang.plant.plant_spec import PlantSpec, RateSource
from cosmos_lang.setpoints.task import ControllerConfig

AUTO = "auto"  # the plant's default, as above
LIMIT_FILTER_HZ = 3.0  # [Hz] with encoder-estimated rates (docs/controller.md, "Velocity limits and encoders")


class ModelSource(str, Enum):
    NOMINAL = "nominal"  # the parameter file
    IDENTIFIED = "identified"  # the parameter file with the friction and weight measured on the arm


def model_source(value) -> ModelSource | str:
    """`value` as a `ModelSource`, or AUTO; anything else is a `ModelError` that lists the choices."""
    if value == AUTO or isinstance(value, ModelSource):
        return value
    try:
        return ModelSource(value)
    except ValueError:
        raise ModelError(f"unknown model {value!r}", hint="the model is nominal, identified or auto") from None


def observer_bandwidth(value) -> float | None | str:
    """AUTO, None (off) or a bandwidth > 0 rad/s; "off" is None."""
    if value == AUTO or value is None:
        return value
    if value == "off":
        return None
    try:
        bandwidth = float(value)
    except (TypeError, ValueError):
        raise ModelError(f"the observer is a bandwidth in rad/s, off or auto, not {value!r}", hint="for example 100") from None
    if not bandwidth > 0:
        raise ModelError(f"the observer's bandwidth must be > 0 rad/s, got {bandwidth:g}", hint="for example 100, or off")
    return bandwidth


def choose(config: ControllerConfig, spec: PlantSpec, *, model=AUTO, observer_rad_s=AUTO) -> ControllerConfig:
    """`config` for the arm of `spec`: the model and the observer as asked (AUTO: the plant's default, above)."""
    observer_rad_s = observer_bandwidth(observer_rad_s)
    if observer_rad_s == AUTO:
        observer_rad_s = config.disturbance_observer_rad_s
    limit_filter_hz = config.velocity_limit_filter_hz if config.velocity_limit_filter_hz is not None else limit_filter_for(spec)
    return replace(config, identify_model=identifies(spec, model), disturbance_observer_rad_s=observer_rad_s,
                   velocity_limit_filter_hz=limit_filter_hz)


def identifies(spec: PlantSpec, model=AUTO) -> bool:
    """Whether the controller calibrates the arm first: `model` identified, or AUTO off the ideal plant."""
    model = model_source(model)
    return model is ModelSource.IDENTIFIED or (model == AUTO and not spec.is_ideal)


def limit_filter_for(spec: PlantSpec) -> float | None:
    """The velocity limits' low-pass for the arm's sensors: LIMIT_FILTER_HZ with encoder-estimated rates, else None."""
    return LIMIT_FILTER_HZ if spec.sensors.joint_rates == RateSource.ENCODERS else None


def describe(config: ControllerConfig) -> str:
    """What was chosen, for a run's or a report's header: "identified model, no observer"."""
    words = ["identified model" if config.identify_model else "nominal model"]
    words.append("no observer" if config.disturbance_observer_rad_s is None else f"observer {config.disturbance_observer_rad_s:g} rad/s")
    return ", ".join(words)
