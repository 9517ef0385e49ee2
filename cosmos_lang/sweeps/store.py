"""A sweep's folder: what it runs (`sweep.json`), one line per finished trial (`trials.jsonl`), kept recordings.

The trials file is only ever appended to, one whole line per trial in one write, flushed to disk
before the next trial counts as done: a sweep stopped anywhere (a signal, a crash, the machine)
keeps every trial it finished, and `--resume` runs exactly the others. A last line cut short by a
crash in mid-write is not a trial; it is dropped when the sweep resumes.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import asdict, dataclass
from pathlib import Path

from cosmos_lang.errors import CosmosError
from cosmos_lang.sweeps.trial import TrialRow

FORMAT = 1
SETTINGS, TRIALS, SUMMARY, CSV, REPORT, FAILURES = "sweep.json", "trials.jsonl", "summary.json", "trials.csv", "report.png", "failures"


def default_folder(program: str | Path) -> Path:
    """sweeps/<program>-<date>-<time>, in the current folder."""
    import time

    return Path("sweeps") / f"{Path(program).stem}-{time.strftime('%Y%m%d-%H%M%S')}"


class SweepError(CosmosError):
    """A sweep cannot start, resume or rerun as asked."""


@dataclass(frozen=True)
class SweepSettings:
    """What a sweep runs; written once when it starts, read back by `--resume` and `--rerun`."""

    program: str  # the program's path, absolute
    digest: str  # sha256 of the program's text and its includes': a resumed sweep runs the same program
    n: int
    seed: int
    plant: str  # a preset's name or a plant file's absolute path
    model: str  # "auto", "nominal" or "identified"
    observer: str  # "auto", "off" or a bandwidth [rad/s]
    keep_failures: int  # recordings kept per failure mode
    format: int = FORMAT

    def to_json(self) -> dict:
        return asdict(self)

    @classmethod
    def from_json(cls, data: dict, where: str) -> SweepSettings:
        try:
            settings = cls(**{name: data[name] for name in cls.__dataclass_fields__ if name in data})
        except TypeError as error:
            raise SweepError(f"not a sweep's settings ({error})", where=where) from None
        if settings.format != FORMAT:
            raise SweepError(f"a sweep of format {settings.format}; this COSMOS reads format {FORMAT}", where=where)
        return settings


def program_digest(plan) -> str:
    """sha256 over the program's text and every include's (file names and texts)."""
    h = hashlib.sha256(plan.source.encode())
    for name, text in plan.include_sources:
        h.update(b"\0" + Path(name).name.encode() + b"\0" + text.encode())
    return h.hexdigest()


class SweepFolder:
    """The folder of one sweep."""

    def __init__(self, path: str | Path, settings: SweepSettings):
        self.path, self.settings = Path(path), settings

    @classmethod
    def create(cls, path: str | Path, settings: SweepSettings) -> SweepFolder:
        """A new sweep in `path` (made if missing); a folder that holds anything already is refused."""
        path = Path(path)
        if path.exists() and (not path.is_dir() or any(path.iterdir())):
            raise SweepError("the folder is not empty: a sweep never writes over another",
                             where=str(path), hint=f"`cosmos sweep --resume {path}` continues the sweep there; or give another --out")
        try:
            path.mkdir(parents=True, exist_ok=True)
            _write_json(path / SETTINGS, settings.to_json())
        except OSError as error:
            raise SweepError(f"cannot write the sweep here ({error.strerror})", where=str(path)) from None
        return cls(path, settings)

    @classmethod
    def open(cls, path: str | Path) -> SweepFolder:
        """An existing sweep's folder (for --resume and --rerun)."""
        path = Path(path)
        settings_file = path / SETTINGS
        if not settings_file.is_file():
            raise SweepError("not a sweep's folder (no sweep.json)", where=str(path),
                             hint="give the --out folder of a `cosmos sweep`")
        try:
            data = json.loads(settings_file.read_text(encoding="utf-8"))
        except (OSError, ValueError) as error:
            raise SweepError(f"cannot read the sweep's settings ({error})", where=str(settings_file)) from None
        return cls(path, SweepSettings.from_json(data, str(settings_file)))

    def rows(self) -> dict[int, TrialRow]:
        """The finished trials, by index (a torn last line is cut off the file: it was no trial)."""
        file = self.path / TRIALS
        if not file.exists():
            return {}
        data = file.read_bytes()
        whole = data[: data.rfind(b"\n") + 1]
        if len(whole) < len(data):
            with open(file, "r+b") as f:
                f.truncate(len(whole))
        rows = {}
        for number, line in enumerate(whole.decode("utf-8").splitlines(), start=1):
            try:
                row = TrialRow.from_json(json.loads(line))
            except (ValueError, KeyError, TypeError) as error:
                raise SweepError(f"line {number} is not a trial ({error})", where=str(file)) from None
            rows[row.index] = row
        return rows

    def append(self, row: TrialRow) -> None:
        """Add a finished trial: one line, in one write, on disk before this returns."""
        line = (json.dumps(row.to_json(), allow_nan=True, separators=(",", ":")) + "\n").encode("utf-8")
        fd = os.open(self.path / TRIALS, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o666)
        try:
            os.write(fd, line)
            os.fsync(fd)
        finally:
            os.close(fd)

    def failure_recording(self, index: int) -> Path:
        return self.path / FAILURES / f"trial-{index:05d}.npz"

    def kept_recordings(self) -> list[int]:
        folder = self.path / FAILURES
        return sorted(int(p.stem.split("-")[1]) for p in folder.glob("trial-*.npz")) if folder.is_dir() else []

    def write_json(self, name: str, data: dict) -> Path:
        return _write_json(self.path / name, data)


def _write_json(path: Path, data: dict) -> Path:
    """Write JSON whole or not at all (a temporary file renamed over the old one)."""
    temporary = path.with_name(f".{path.name}.{os.getpid()}.part")
    temporary.write_text(json.dumps(data, indent=2, allow_nan=True) + "\n", encoding="utf-8")
    os.replace(temporary, path)
    return path
