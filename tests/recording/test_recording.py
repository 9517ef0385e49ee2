"""Recordings: save, load, compare; corrupt, truncated and foreign files fail clearly."""

from __future__ import annotations

import json
import os
import re
import zipfile
from pathlib import Path

import numpy as np
import pytest

from cosmos_lang.errors import RecordingError
from cosmos_lang.recording.recording import CHANNELS, SCHEMA_VERSION, Recording, load_recording


def small(n: int = 5, k: int = 2) -> Recording:
    rng = np.random.default_rng(0)
    channels = {}
    for name, (shape, dtype, _) in CHANNELS.items():
        dims = tuple(k if d == "k" else d for d in shape)
        channels[name] = (rng.normal(size=(n, *dims)) if dtype == "f8" else rng.integers(0, 3, size=(n, *dims))).astype(dtype)
    channels["clearance_m"][0, 0] = np.inf
    meta = {"program": "p.cos", "source": "wait 1 s\n", "status": "success", "obstacle_names": ["a", "b"]}
    events = [{"time_s": 0.0, "kind": "start", "instruction": 0, "line": 1, "message": "dwell"}]
    return Recording(channels, events, [{"line": 2, "text": "expect contact", "passed": False, "observed": "", "time_s": 1.0}], meta)


def test_round_trip_keeps_every_channel_and_the_metadata(tmp_path):
    original = small()
    path = original.save(tmp_path / "r.npz")
    loaded = load_recording(path)
    for name in CHANNELS:
        np.testing.assert_array_equal(loaded.channels[name], original.channels[name])
        assert loaded.channels[name].dtype == original.channels[name].dtype
    assert loaded.meta == original.meta and loaded.events == original.events and loaded.expectations == original.expectations
    assert loaded.ticks == 5 and loaded.obstacle_names == ["a", "b"] and loaded.q_rad.shape == (5, 6)


def test_loading_never_unpickles(tmp_path):
    path = small().save(tmp_path / "r.npz")
    with np.load(path, allow_pickle=False) as data:  # every array is plain data
        assert all(data[name].dtype != object for name in data.files)


def test_a_truncated_file_is_a_clear_error(tmp_path):
    path = small().save(tmp_path / "r.npz")
    data = path.read_bytes()
    (tmp_path / "cut.npz").write_bytes(data[: len(data) // 2])
    with pytest.raises(RecordingError, match="unreadable or truncated"):
        load_recording(tmp_path / "cut.npz")


def test_another_version_or_another_file_is_refused(tmp_path):
    arrays = {name: np.zeros((1,)) for name in CHANNELS}
    np.savez(tmp_path / "old.npz", schema_version=np.array(SCHEMA_VERSION + 1), meta=np.array(json.dumps({})), **arrays)
    with pytest.raises(RecordingError, match="schema version"):
        load_recording(tmp_path / "old.npz")
    np.savez(tmp_path / "other.npz", x=np.zeros(3))
    with pytest.raises(RecordingError, match="not a COSMOS recording"):
        load_recording(tmp_path / "other.npz")
    (tmp_path / "text.npz").write_text("hello")
    with pytest.raises(RecordingError):
        load_recording(tmp_path / "text.npz")
    with pytest.raises(RecordingError, match="no such recording"):
        load_recording(tmp_path / "missing.npz")


def test_a_damaged_member_is_a_clear_error(tmp_path):
    path = small(n=2000).save(tmp_path / "r.npz")
    data = bytearray(path.read_bytes())
    with zipfile.ZipFile(path) as archive:
        member = archive.getinfo("q_rad.npy")
    start = member.header_offset + 30 + len(member.filename) + len(member.extra)  # its deflated bytes
    data[start + 50 : start + 150] = bytes(b ^ 0xFF for b in data[start + 50 : start + 150])
    (tmp_path / "damaged.npz").write_bytes(bytes(data))
    with pytest.raises(RecordingError, match="damaged"):
        load_recording(tmp_path / "damaged.npz")


def test_what_is_not_a_recording_is_named_and_pickle_is_never_suggested(tmp_path):
    (tmp_path / "notes.npz").write_text("a text file renamed .npz\n")
    arrays = {name: np.zeros((1,)) for name in CHANNELS} | {key: np.array("[]") for key in ("events", "expectations")}
    np.savez(tmp_path / "objects.npz", meta=np.array([{"a": 1}], dtype=object), schema_version=np.array(SCHEMA_VERSION),
             **arrays)  # all there, but meta pickled: numpy's error would advise allow_pickle=True
    for path, words in ((tmp_path / "notes.npz", "not a COSMOS recording (not an .npz archive)"),
                        (tmp_path / "objects.npz", "not a COSMOS recording: it holds Python objects"),
                        (tmp_path, "is a folder, not a recording"),
                        (Path(os.devnull), "not a regular file")):
        with pytest.raises(RecordingError, match=re.escape(words)) as error:
            load_recording(path)
        assert "pickle" not in str(error.value), str(error.value)


def test_save_below_a_file_says_so(tmp_path):
    (tmp_path / "notes.txt").write_text("")
    with pytest.raises(RecordingError, match="notes.txt is a file, not a folder") as error:
        small().save(tmp_path / "notes.txt" / "r.npz")
    assert "File exists" not in str(error.value)
