"""COSMOS: Control in Operational Space of a Manipulator-with-Obstacles System.

A task-programming language and its interpreter, rebuilt after Khatib (1987),
driving a simulated PUMA 560 (MuJoCo plant, pinocchio model).

Importing this package is cheap: the heavy stages (pinocchio, MuJoCo) load
only when their modules are imported.
"""

__version__ = "0.1.0"

from cosmos_lang.errors import CosmosError, ModelError

__all__ = ["__version__", "CosmosError", "ModelError", "compile_file", "compile_source"]


def compile_source(text: str, filename: str = "<input>", **options):
    """A program's text to its plan (`cosmos_lang.lang.plan.Plan`); see `cosmos_lang.lang.api`."""
    from cosmos_lang.lang.api import compile_source as compile_

    return compile_(text, filename, **options)


def compile_file(path):
    """A `.cos` file to its plan; includes are read from the file's folder."""
    from cosmos_lang.lang.api import compile_file as compile_

    return compile_(path)
