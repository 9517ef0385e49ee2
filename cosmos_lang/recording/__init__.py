"""Recordings of runs: what every servo tick measured and commanded, with the program and its scene."""

from cosmos_lang.recording.files import Existing
from cosmos_lang.recording.recording import SCHEMA_VERSION, Recording, load_recording

__all__ = ["SCHEMA_VERSION", "Existing", "Recording", "load_recording"]
