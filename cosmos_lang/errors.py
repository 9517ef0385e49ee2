"""The one error tree of COSMOS, rooted at `CosmosError`.

Every error a user can cause (a broken model file, later a syntax error in a
`.cos` program) is a `CosmosError` carrying where it happened and a hint; the
command line prints it without a traceback.
"""

from __future__ import annotations

from pathlib import Path


class CosmosError(Exception):
    """Base of every error COSMOS raises on purpose.

    `where` names the place (a file, `file:line:col`, a model element), `hint`
    says what to do about it. `str()` gives the full message.
    """

    def __init__(self, message: str, *, where: str | None = None, hint: str | None = None):
        super().__init__(message)
        self.message = message
        self.where = where
        self.hint = hint

    def __str__(self) -> str:
        text = f"{self.where}: {self.message}" if self.where else self.message
        if self.hint:
            text += f"\n  hint: {self.hint}"
        return text


class ModelError(CosmosError):
    """A robot, tool or scene description that cannot be loaded or compiled."""

    def __init__(
        self,
        message: str,
        *,
        path: str | Path | None = None,
        element: str | None = None,
        hint: str | None = None,
    ):
        where = None
        if path is not None and element:
            where = f"{path}: {element}"
        elif path is not None:
            where = str(path)
        elif element:
            where = element
        super().__init__(message, where=where, hint=hint)
        self.path = None if path is None else Path(path)
        self.element = element


class ResourceError(ModelError):
    """A data file that should ship with the package cannot be found."""


class SimulationError(CosmosError):
    """The plant could not be stepped (diverged, invalid command)."""


class RecordingError(CosmosError):
    """A recording that cannot be written or read (missing, corrupt, another version)."""


class PlanFormatError(CosmosError):
    """A plan's JSON form (a recording's `meta["plan"]`, `cosmos compile --json`) that is not a plan."""
