"""`Recording`: a run's per-tick arrays, its events and its metadata; `.npz` without pickle.

The file holds one array per channel (see `CHANNELS`, and docs/recording.md)
and three JSON strings: `meta` (the program's source and plan, the scene, the
versions, the run's outcome and summary), `events` (segment starts and ends,
conditions fired, guards, faults, prints) and `expectations`. A replay needs
nothing else. Loading never unpickles: `np.load(..., allow_pickle=False)`.
"""

from __future__ import annotations

import json
import zipfile
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cosmos_lang.errors import RecordingError
from cosmos_lang.recording.files import DestinationError, Existing, write_atomically

SCHEMA_VERSION = 1
ZIP_MAGIC = b"PK\x03\x04"  # how every .npz (a zip archive) begins

# channel -> (shape after the tick axis, dtype, meaning); k is the number of obstacles
CHANNELS: dict[str, tuple[tuple, str, str]] = {
    "time_s": ((), "f8", "task time of the tick [s]"),
    "q_rad": ((6,), "f8", "measured joint angles [rad]"),
    "qd_rad_s": ((6,), "f8", "measured joint rates [rad/s]"),
    "tau_commanded_Nm": ((6,), "f8", "torque the controller commanded, after saturation [N m]"),
    "tau_unsaturated_Nm": ((6,), "f8", "torque before saturation [N m]"),
    "tau_applied_Nm": ((6,), "f8", "torque the simulated motors applied (MuJoCo's actuator force) [N m]"),
    "saturated": ((), "?", "a torque limit clipped the command"),
    "position_m": ((3,), "f8", "tool point in the world (controller's model) [m]"),
    "rotation": ((3, 3), "f8", "R_world_tool"),
    "desired_position_m": ((3,), "f8", "the setpoint's (or goal's) position [m]"),
    "desired_rotation": ((3, 3), "f8", "the setpoint's rotation"),
    "error": ((6,), "f8", "pose error, world axes: [x_d - x [m]; rotation vector of R_d R^T [rad]]"),
    "wrench_frame": ((6,), "f8", "sensed wrench, robot on environment, compliance frame axes [N, N m]"),
    "wrench_world": ((6,), "f8", "sensed wrench, world axes, moment about the tool point [N, N m]"),
    "desired_wrench": ((6,), "f8", "the force/moment setpoint on force axes, compliance frame [N, N m]"),
    "selection": ((6,), "f8", "per compliance axis: 1 position, 0 force (blends in between)"),
    "instruction": ((), "i4", "index of the plan instruction running"),
    "line": ((), "i4", "its source line"),
    "parameter_tick": ((), "?", "the parameters (J, Lambda, mu, p) were evaluated at this tick"),
    "clearance_m": (("k",), "f8", "each obstacle's smallest distance to the arm [m] (inf: out of reach)"),
    "obstacle_position_m": (("k", 3), "f8", "each obstacle's position [m]"),
    "obstacle_quat_wxyz": (("k", 4), "f8", "each obstacle's orientation"),
}


@dataclass(frozen=True, eq=False)
class Recording:
    """A run: `channels` (name -> array, first axis the tick), `events`, `expectations`, `meta`."""

    channels: dict[str, np.ndarray]
    events: list[dict]
    expectations: list[dict]
    meta: dict

    def __getattr__(self, name: str) -> np.ndarray:
        channels = self.__dict__.get("channels", {})
        if name in channels:
            return channels[name]
        raise AttributeError(name)

    @property
    def ticks(self) -> int:
        return len(self.channels["time_s"])

    @property
    def obstacle_names(self) -> list[str]:
        return list(self.meta.get("obstacle_names", []))

    def save(self, path: str | Path, *, existing: Existing = Existing.REPLACE) -> Path:
        """Write the recording (compressed `.npz`) atomically; returns the path written.

        `existing`: what to do if `path` is taken (see `recording.files`): replace it (the default),
        refuse (`RecordingError`), or write to the first free `name-N.npz` beside it.
        """
        arrays = {name: np.asarray(value) for name, value in self.channels.items()}
        for key, value in (("meta", self.meta), ("events", self.events), ("expectations", self.expectations)):
            arrays[key] = np.array(json.dumps(value, allow_nan=True))
        arrays["schema_version"] = np.array(SCHEMA_VERSION)
        try:
            return write_atomically(path, lambda out: np.savez_compressed(out, **arrays), existing=existing)
        except DestinationError as exc:
            raise RecordingError(f"cannot write the recording: {exc.message}", where=exc.where, hint=exc.hint) from None


def load_recording(path: str | Path) -> Recording:
    """Read a recording written by `Recording.save`; anything else is a clear `RecordingError`."""
    path = Path(path)
    _check_is_an_archive(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            files = set(data.files)
            if "schema_version" not in files:
                raise RecordingError("not a COSMOS recording (no schema version)", where=str(path))
            version = int(data["schema_version"])
            if version != SCHEMA_VERSION:
                raise RecordingError(
                    f"a recording of schema version {version}; this COSMOS reads version {SCHEMA_VERSION}",
                    where=str(path),
                    hint="record the run again with this version",
                )
            missing = [name for name in (*CHANNELS, "meta", "events", "expectations") if name not in files]
            if missing:
                raise RecordingError(f"the recording lacks {', '.join(missing)}", where=str(path))
            channels = {name: data[name] for name in CHANNELS}
            meta, events, expectations = (json.loads(str(data[key])) for key in ("meta", "events", "expectations"))
    except RecordingError:
        raise
    except FileNotFoundError:
        raise RecordingError("no such recording", where=str(path)) from None
    except ValueError as exc:
        if "pickle" in str(exc):  # an object array: numpy would suggest allow_pickle, which we never do
            raise RecordingError("not a COSMOS recording: it holds Python objects, which COSMOS never loads",
                                 where=str(path)) from None
        raise _unreadable(path, exc) from None
    except (OSError, KeyError, EOFError, zipfile.BadZipFile, zlib.error, json.JSONDecodeError) as exc:
        raise _unreadable(path, exc) from None
    n = len(channels["time_s"])
    if any(len(a) != n for a in channels.values()):
        raise RecordingError("the recording's channels have different lengths: it is corrupt", where=str(path))
    return Recording(channels, events, expectations, meta)


def _check_is_an_archive(path: Path) -> None:
    """A recording is a regular file holding a zip archive (`.npz`); say plainly what else it is."""
    if not path.exists():
        raise RecordingError("no such recording", where=str(path))
    if path.is_dir():
        raise RecordingError("is a folder, not a recording", where=str(path))
    if not path.is_file():  # a device, a FIFO (which would block the read)
        raise RecordingError("not a regular file, so not a recording", where=str(path))
    try:
        with open(path, "rb") as f:
            head = f.read(4)
    except OSError as exc:
        raise RecordingError(f"cannot read it ({exc.strerror})", where=str(path)) from None
    if head != ZIP_MAGIC and not zipfile.is_zipfile(path):
        raise RecordingError("not a COSMOS recording (not an .npz archive)", where=str(path),
                             hint="a recording is the .npz file `cosmos run` writes (see docs/recording.md)")


def _unreadable(path: Path, exc: BaseException) -> RecordingError:
    reason = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
    if isinstance(exc, zlib.error):
        reason = f"a compressed member is damaged: {exc}"
    return RecordingError(f"the recording is unreadable or truncated ({reason})", where=str(path),
                          hint="the file is damaged; record the run again")
