"""The control tests once more, bounds-checked and from an empty numba cache (slow: CI runs it).

numba does not check bounds: an index past a buffer reads or writes its neighbour silently.
NUMBA_BOUNDSCHECK=1 turns every out-of-range index into an IndexError. A fresh NUMBA_CACHE_DIR
makes every kernel compile anew in that run: numba keys a function's cache on its own file, so a
caller cached before a callee (or a layout constant in another file) changed could otherwise
make the kernel-against-reference tests pass or fail wrongly, and a kernel cached without the
checks would load without them. test_bounds_probe.py proves the checks are on in that run.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().relative_to(ROOT).as_posix()
PROBE = "test_bounds_probe"
HANG_GUARD_S = 1800  # a hang, not a duration target: the run takes a few minutes (docs/architecture.md)


@pytest.mark.slow
def test_control_tests_pass_bounds_checked_from_an_empty_cache(tmp_path):
    env = dict(os.environ, NUMBA_BOUNDSCHECK="1", NUMBA_CACHE_DIR=str(tmp_path / "numba-cache"))
    env.pop("CI", None)  # the inner run skips slow tests: this one does not run itself
    junit = tmp_path / "control.xml"
    command = [sys.executable, "-m", "pytest", "tests/control", "-q", "-p", "no:cacheprovider", f"--junitxml={junit}", "--deselect", HERE]
    start = time.monotonic()
    done = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True, timeout=HANG_GUARD_S)
    took = time.monotonic() - start
    output = f"$ {' '.join(command)}  ({took:.0f} s)\n{done.stdout[-30000:]}\n{done.stderr[-10000:]}"
    assert done.returncode == 0, output
    cases = ET.parse(junit).getroot().iter("testcase")
    outcome = {f"{case.get('classname')}.{case.get('name')}": [child.tag for child in case] for case in cases}
    probes = {name: tags for name, tags in outcome.items() if PROBE in name}
    assert len(probes) == 3 and not any(probes.values()), f"the bounds probe did not run and pass: {probes}\n{output}"
    ran = [name for name, tags in outcome.items() if "skipped" not in tags]
    assert any("test_servo_reference" in name for name in ran) and any("test_compliance_reference" in name for name in ran), output
    print(f"bounds-checked control tests from an empty cache: {len(ran)} passed in {took:.0f} s")
