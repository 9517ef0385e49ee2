"""control/precompile.py: the groups compiled ahead are what a run calls, and a cold cache is filled on two processes."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from cosmos_lang.control.precompile import KernelGroup, cached, compile_group, dispatchers, groups_for
from cosmos_lang.lang.api import compile_source
from cosmos_lang.robot.arm import Arm
from cosmos_lang.robot.choice import built_in
from cosmos_lang.runtime.api import run_plan

PROGRAM = """\
tool peg
start at qdown
obstacle post cylinder radius 30 mm length 300 mm at trans(450 mm, 150 mm, 400 mm)
here p
move to p * trans(0 mm, 20 mm, 0 mm) speed 100 mm/s
"""


def _signatures(n_joints: int) -> dict:
    return {(group, kernel.py_func.__qualname__): list(kernel.signatures)
            for group in KernelGroup for kernel in dispatchers(group, n_joints)}


@pytest.mark.parametrize("robot", ["puma560", "panda"])
def test_a_run_calls_the_kernels_with_the_types_compiled_ahead(robot):
    """After every group is compiled ahead, a run with an obstacle adds no specialisation: nothing compiles twice."""
    params = built_in(robot).model()
    arm = Arm("none", params)
    for group in KernelGroup:
        compile_group(group, arm)
    before = _signatures(params.dof)
    assert all(len(sigs) == 1 for sigs in before.values()), before
    source = PROGRAM if robot == "puma560" else PROGRAM.replace("tool peg", "robot panda\ntool hand").replace("qdown", "ready")
    run_plan(compile_source(source, "<test>"))
    assert _signatures(params.dof) == before


def test_a_program_without_obstacles_needs_no_obstacle_kernels():
    assert KernelGroup.OBSTACLES not in groups_for(obstacles=False)
    assert groups_for(obstacles=True)[-1] is KernelGroup.OBSTACLES


def test_the_helper_fills_the_cache_it_is_given(tmp_path):
    """The helper process compiles into numba's cache (here a fresh one) and exits 0; the groups read as cached."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    probe = "from cosmos_lang.control.precompile import cached, KernelGroup as G; print(cached([G.PARAMETERS], 6))"
    assert subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True).stdout.strip() == "False"
    helper = subprocess.run([sys.executable, "-m", "cosmos_lang.control.precompile", "parameters", "--robot", "puma560"],
                            env=env, capture_output=True, text=True, timeout=1200)
    assert helper.returncode == 0 and helper.stdout == "", helper.stderr
    assert subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True).stdout.strip() == "True"


@pytest.mark.slow
def test_compile_ahead_on_a_cold_cache_leaves_every_group_cached(tmp_path):
    """The whole path of a first run: the servo here, the other groups in the helper, all cached after."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    script = ("from cosmos_lang.control.precompile import compile_ahead, cached, groups_for\n"
              "from cosmos_lang.robot.choice import built_in\n"
              "robot = built_in('puma560')\n"
              "compile_ahead(robot.model(), robot, obstacles=True)\n"
              "print(cached(groups_for(True), 6))\n")
    done = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, timeout=1800)
    assert done.returncode == 0 and done.stdout.strip() == "True", done.stderr


def test_cached_is_true_for_this_suites_warm_cache():
    arm = Arm("none", built_in("puma560").model())
    for group in KernelGroup:
        compile_group(group, arm)
    assert cached(list(KernelGroup), 6) is True
