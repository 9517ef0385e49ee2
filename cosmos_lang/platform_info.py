"""A one-line description of the machine, stamped on benchmark and validation tables."""

from __future__ import annotations

import os
import platform
from pathlib import Path


def describe_machine() -> str:
    """e.g. 'AMD EPYC, 2 cores, x86_64, Linux, Python 3.11.7'."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, {platform.machine()}, {platform.system()}, Python {platform.python_version()}"
