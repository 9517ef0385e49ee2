"""docs/recording.md documents every channel of the schema it names."""

from __future__ import annotations

from pathlib import Path

from cosmos_lang.recording.recording import CHANNELS, SCHEMA_VERSION

DOC = (Path(__file__).resolve().parents[2] / "docs" / "recording.md").read_text()


def test_every_channel_is_documented():
    missing = [name for name in CHANNELS if f"| `{name}` |" not in DOC]
    assert not missing


def test_the_documented_version_is_the_one_written():
    assert f"## Schema version {SCHEMA_VERSION}" in DOC
