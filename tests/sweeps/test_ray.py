"""The Ray backend: the same rows as the local one, on a local Ray started for the sweep; a clear word when Ray is missing.

Ray is an optional extra (`cosmos-lang[ray]`); the README's set-up installs it, and under CI=true a
missing Ray fails this test rather than skipping it.
"""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path

import pytest

import cosmos_lang
from cosmos_lang.sweeps.store import SweepError

TOUCH = Path(__file__).parent / "programs" / "touch.cos"
HAVE_RAY = importlib.util.find_spec("ray") is not None


@pytest.mark.skipif(not HAVE_RAY and os.environ.get("CI") != "true", reason="Ray is not installed (pip install -e '.[ray]')")
def test_ray_runs_the_same_trials_as_local_workers(tmp_path):
    local = cosmos_lang.sweep(TOUCH, n=6, jobs=1, plant="ideal", out=tmp_path / "local")
    on_ray = cosmos_lang.sweep(TOUCH, n=6, jobs=2, plant="ideal", out=tmp_path / "ray", ray="")
    assert on_ray.complete and sorted(on_ray.rows) == list(range(6))
    for i, row in local.rows.items():
        assert on_ray.rows[i].same_run(row), (on_ray.rows[i], row)
    assert (on_ray.folder / "trials.csv").read_bytes() == (local.folder / "trials.csv").read_bytes()
    kept = [p for m in on_ray.summary["failure_modes"] for p in m["recordings"]]
    assert kept and all(Path(p).is_file() for p in kept)  # the recordings came back from the actors


def test_without_ray_the_error_says_how_to_install_it(monkeypatch, tmp_path):
    from cosmos_lang.sweeps.ray_backend import import_ray

    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` raises ImportError
    with pytest.raises(SweepError, match="needs Ray") as error:
        import_ray()
    assert "pip install 'cosmos-lang[ray]'" in error.value.hint
