"""The recording and the viewer for an arm of 7 joints (the Panda): body poses, a recording's round trip, the page."""

from __future__ import annotations

import mujoco
import numpy as np

from cosmos_lang import compile_source
from cosmos_lang.plant.scene import Scene, compile_scene
from cosmos_lang.recording.recording import load_recording
from cosmos_lang.robot.choice import built_in
from cosmos_lang.runtime.api import run_plan
from cosmos_lang.viz.geometry import body_names, body_poses
from cosmos_lang.viz.replay import export_html

PROGRAM = """robot panda
tool hand
start at ready
here home
move to home * trans(0 mm, 50 mm, 0 mm) speed 100 mm/s
expect distance to (home * trans(0 mm, 50 mm, 0 mm)) < 2 mm
"""


def test_the_pandas_body_poses_are_mujocos_for_random_q():
    params = built_in("panda").model()
    model = compile_scene(Scene(params=params, tool="hand"))
    data = mujoco.MjData(model)
    rng = np.random.default_rng(15)
    low = np.array([link.q_min_rad for link in params.links])
    high = np.array([link.q_max_rad for link in params.links])
    for _ in range(20):
        q = rng.uniform(low, high)
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        poses = body_poses(params, q)
        assert set(poses) == set(body_names(params)) and len(q) == 7
        for name, T in poses.items():
            body = model.body(name).id
            np.testing.assert_allclose(T[:3, 3], data.xpos[body], atol=1e-9, err_msg=name)
            np.testing.assert_allclose(T[:3, :3], data.xmat[body].reshape(3, 3), atol=1e-9, err_msg=name)


def test_a_panda_run_records_seven_joints_reads_back_and_replays_as_a_page(tmp_path):
    result, recording = run_plan(compile_source(PROGRAM, "panda.cos"), record=tmp_path / "panda.npz")
    assert result.ok, result.message
    again = load_recording(tmp_path / "panda.npz")
    assert again.channels["q_rad"].shape[1] == 7 and again.meta["plan"]["robot"]["name"] == "panda"
    np.testing.assert_array_equal(again.channels["q_rad"], recording.channels["q_rad"])
    page = export_html(again, tmp_path / "panda.html")
    text = page.read_text(encoding="utf-8")
    assert "<html" in text.lower() and len(text) > 10_000
