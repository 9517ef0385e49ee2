"""`Puma560`: the PUMA 560, an `Arm` of the shipped parameter file sim/puma560.toml."""

from __future__ import annotations

from cosmos_lang.robot.arm import Arm


class Puma560(Arm):
    """The PUMA 560 with a tool (`Arm`'s arguments; `params` defaults to sim/puma560.toml)."""
