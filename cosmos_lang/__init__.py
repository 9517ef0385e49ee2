"""COSMOS: Control in Operational Space of a Manipulator-with-Obstacles System.

A task-programming language and its interpreter, rebuilt after Khatib (1987),
driving a simulated PUMA 560 (MuJoCo plant, pinocchio model).

Importing this package is cheap: the heavy stages (pinocchio, MuJoCo) load
only when their modules are imported.
"""

__version__ = "0.1.0"

from cosmos_lang.errors import CosmosError, ModelError

__all__ = ["__version__", "CosmosError", "ModelError"]
