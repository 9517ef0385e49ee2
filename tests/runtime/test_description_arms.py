"""A program on an arm of the user's own: `robot "arm4.urdf"` and `robot "arm4.xml"` (tests/robot/data/), run.

The two 4-joint test arms (robot/description.py reads each file twice: pinocchio for the controller's model,
MuJoCo for the plant) move between two configurations and meet their `expect`; a sidecar that contradicts its
file (an armature the MJCF gives otherwise) is refused by the parity check before anything moves.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

import cosmos_lang
from cosmos_lang.errors import ModelError

DATA = Path(__file__).resolve().parents[1] / "robot" / "data"
PROGRAM = """robot "{file}"
tool {tool}
move joints to joints(20 deg, 10 deg, -30 deg, 45 deg) speed 30 deg/s
move joints to qdown speed 30 deg/s
expect distance to qdown < 1 mm
"""


@pytest.fixture
def folder(tmp_path):
    for path in DATA.iterdir():
        shutil.copy(path, tmp_path / path.name)
    return tmp_path


@pytest.mark.parametrize("file, tool", [("arm4.urdf", "peg"), ("arm4.xml", "stub")])
def test_a_program_runs_on_an_arm_described_in_a_urdf_or_an_mjcf_file(folder, file, tool):
    program = folder / "p.cos"
    program.write_text(PROGRAM.format(file=file, tool=tool))
    recording = cosmos_lang.run_file(program)
    assert recording.meta["status"] == "success", recording.meta["message"]
    assert recording.channels["q_rad"].shape[1] == 4
    assert recording.meta["plan"]["robot"]["source"] == "description" and recording.meta["plan"]["robot"]["name"] == file


def test_a_sidecar_that_contradicts_its_file_is_refused_before_the_run(folder):
    sidecar = folder / "arm4.xml.toml"
    sidecar.write_text(sidecar.read_text().replace("[joints.j4]", "[joints.j2]\narmature_kgm2 = 0.5\n\n[joints.j4]", 1))
    program = folder / "p.cos"
    program.write_text(PROGRAM.format(file="arm4.xml", tool="stub"))
    cosmos_lang.compile_file(program)  # the program itself is fine
    with pytest.raises(ModelError, match=r"disagree: mass matrix \(relative\) differs by"):
        cosmos_lang.run_file(program)
