"""The visualisation's error: Meshcat could not start or stopped answering."""

from __future__ import annotations

from cosmos_lang.errors import CosmosError


class VizError(CosmosError):
    """The Meshcat view cannot be started or reached (port in use, no loopback interface, server died)."""
