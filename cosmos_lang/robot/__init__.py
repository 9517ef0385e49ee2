"""The arm: its parameters (one source of truth) and the controller's model of it."""

from cosmos_lang.robot.params import ArmParams, Link, Tool, load_arm_params

__all__ = ["Arm", "ArmParams", "Link", "Puma560", "Tool", "load_arm_params"]


def __getattr__(name: str):
    # pinocchio loads only when the model is asked for, so `import cosmos_lang.robot` stays cheap.
    if name == "Arm":
        from cosmos_lang.robot.arm import Arm

        return Arm
    if name == "Puma560":
        from cosmos_lang.robot.puma560 import Puma560

        return Puma560
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
