"""Locate the data that ships with COSMOS: `sim/` (models), `grammar/` and `docs/language.md` (the editor's hover).

In a wheel the build places both inside the package (`cosmos_lang/sim`,
`cosmos_lang/grammar`, see pyproject.toml). In a source checkout or an
editable install they are the top-level folders of the repository. The
installed copy wins, so an installed package never reads a stray checkout.
"""

from __future__ import annotations

from pathlib import Path

from cosmos_lang.errors import ResourceError

_PACKAGE_DIR = Path(__file__).resolve().parent
_DATA_DIRS = ("sim", "grammar", "docs")  # docs: the wheel ships language.md alone


def data_dir(name: str) -> Path:
    """The folder of shipped data called `name` ("sim", "grammar" or "docs")."""
    if name not in _DATA_DIRS:
        raise ValueError(f"unknown data folder {name!r}; expected one of {_DATA_DIRS}")
    for candidate in (_PACKAGE_DIR / name, _PACKAGE_DIR.parent / name):
        if candidate.is_dir():
            return candidate
    raise ResourceError(
        f"the data folder {name!r} is missing from the installation",
        path=_PACKAGE_DIR,
        hint="reinstall cosmos-lang (pip install --force-reinstall cosmos-lang)",
    )


def sim_file(filename: str) -> Path:
    """A file under `sim/`, checked to exist."""
    path = data_dir("sim") / filename
    if not path.is_file():
        raise ResourceError(f"missing model file {filename!r}", path=path.parent)
    return path
