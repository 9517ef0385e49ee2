"""Which arm a program runs on: a built-in one by name, a parameter file, or a URDF / MJCF description.

A program names it in its first statement (`robot panda`, `robot "my_arm.urdf"`; docs/robots.md);
`cosmos info`, `validate`, `bench`, `hold` and `repl` take `--robot`. The choice travels in the plan
(`Plan.robot`) and `RobotChoice.models()` gives the two readings of it the runtime builds from: the
controller's model and the simulated arm. For a built-in arm or a parameter file they are one and
the same `ArmParams`; a description is read by two parsers (pinocchio's, MuJoCo's), and the parity
check (plant/parity.py) compares them before the arm runs.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from functools import lru_cache
from pathlib import Path

from cosmos_lang.errors import ModelError
from cosmos_lang.robot.params import BUILT_IN_ARMS, DEFAULT_ARM, ArmParams, built_in_params_path, load_arm_params

PARAMETER_SUFFIX = ".toml"
DESCRIPTION_SUFFIXES = (".urdf", ".xml")  # URDF, MJCF: robot/description.py reads them


class RobotSource(StrEnum):
    BUILT_IN = "built-in"  # sim/<name>.toml, shipped with COSMOS
    PARAMETER_FILE = "parameter file"  # a TOML file in the format of sim/puma560.toml
    DESCRIPTION = "description"  # a URDF or MJCF file with its sidecar (robot/description.py)


@dataclass(frozen=True)
class RobotChoice:
    """An arm: `name` as the program or the command line gave it, `path` its file (resolved; built-in: empty)."""

    source: RobotSource = RobotSource.BUILT_IN
    name: str = DEFAULT_ARM
    path: str = ""

    def models(self) -> tuple[ArmParams, ArmParams]:
        """(the controller's model, the simulated arm): one `ArmParams` twice, except for a description."""
        return _models(self)

    def model(self) -> ArmParams:
        """The controller's model (what the compile-time checks use too)."""
        return self.models()[0]

    def describe(self) -> str:
        """For messages and summaries: "panda (built-in)", "'arms/my_arm.urdf' (description)"."""
        if self.source is RobotSource.BUILT_IN:
            return f"{self.name} ({self.source.value})"
        return f"'{self.name}' ({self.source.value})"


@lru_cache(maxsize=8)
def _models(choice: RobotChoice) -> tuple[ArmParams, ArmParams]:
    if choice.source is RobotSource.BUILT_IN:
        params = load_arm_params(built_in_params_path(choice.name))
        return params, params
    if choice.source is RobotSource.PARAMETER_FILE:
        params = load_arm_params(choice.path)
        return params, params
    from cosmos_lang.robot.description import load_description  # only an arm brought by its user needs it

    description = load_description(Path(choice.path))
    return description.model, description.plant


DEFAULT_ROBOT = RobotChoice()


def built_in(name: str) -> RobotChoice:
    """The built-in arm called `name`; an unknown name is a `ModelError` naming the built-in ones."""
    built_in_params_path(name)  # raises for an unknown name
    return RobotChoice(RobotSource.BUILT_IN, name)


def from_file(path: Path, written: str | None = None) -> RobotChoice:
    """The arm described by the file at `path` (a parameter file, or a URDF / MJCF description by its suffix)."""
    suffix = path.suffix.lower()
    written = str(path) if written is None else written
    if suffix == PARAMETER_SUFFIX:
        return RobotChoice(RobotSource.PARAMETER_FILE, written, str(path.resolve()))
    if suffix in DESCRIPTION_SUFFIXES:
        return RobotChoice(RobotSource.DESCRIPTION, written, str(path.resolve()))
    raise ModelError(f"'{written}' is not an arm's file: its name ends in '{path.suffix}'", path=path,
                     hint="name a parameter file (.toml, as sim/puma560.toml), a URDF (.urdf) or an MJCF (.xml) file")


def built_in_names() -> tuple[str, ...]:
    return tuple(BUILT_IN_ARMS)
