"""Runs on a plant that is not the model: the same seed, the same run; what the controller reads and commands."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from cosmos_lang import run_file
from cosmos_lang.cli.main import main
from cosmos_lang.lang.api import compile_source
from cosmos_lang.plant.plant_spec import ActuationSpec, PlantSpec, RateSource, SensorSpec, TrackerSpec, load_plant_spec
from cosmos_lang.runtime.api import run_plan
from cosmos_lang.runtime.executor import Executor

SHORT = "tool probe\nstart at qdown\nframe p = trans(550 mm, -150 mm, 300 mm) * rotx(180 deg)\nmove to p speed 100 mm/s\n"
REALISTIC = load_plant_spec("realistic")


def _run(spec: PlantSpec, seed: int = 0, text: str = SHORT):
    return run_plan(compile_source(text, "t.cos"), plant_spec=spec, seed=seed)


def _same(a, b) -> bool:
    return all(np.array_equal(a.channels[k], b.channels[k]) for k in a.channels)


def test_the_ideal_preset_runs_exactly_as_the_default_plant():
    (_, default), (_, ideal) = _run(PlantSpec()), _run(load_plant_spec("ideal"))
    assert _same(default, ideal)
    assert ideal.meta["plant"] == {"name": "ideal", "seed": 0}


def test_the_same_seed_gives_the_same_run_bit_for_bit_and_another_seed_another():
    (r1, a), (_, b), (_, c) = _run(REALISTIC, 4), _run(REALISTIC, 4), _run(REALISTIC, 5)
    assert _same(a, b)
    assert not np.array_equal(a.channels["tau_commanded_Nm"], c.channels["tau_commanded_Nm"])
    meta = a.meta["plant"]
    assert meta["name"] == "realistic" and meta["seed"] == 4
    assert len(meta["draw"]["mass_factor"]) == 6 and len(meta["wrist_sensor_bias"]) == 6
    assert meta["spec"]["sensors"]["joint_rates"] == "encoders"


def test_the_controller_reads_encoder_counts_and_estimated_rates():
    _, rec = _run(replace(PlantSpec(), sensors=SensorSpec(encoder_resolution_rad=1e-4, joint_rates=RateSource.ENCODERS)))
    counts = rec.channels["q_rad"] / 1e-4
    assert np.allclose(counts, np.round(counts), atol=1e-6)
    # the rates are the filtered differences of those counts (the simulator's rates are not quantised)
    q, qd = rec.channels["q_rad"], rec.channels["qd_rad_s"]
    raw = np.diff(q, axis=0) / 1e-3
    alpha = 1 - np.exp(-2 * np.pi * 100.0 * 1e-3)
    assert np.allclose(qd[1:], qd[:-1] + alpha * (raw - qd[:-1]), atol=1e-12)


def test_the_torque_reaches_the_motors_one_tick_late():
    _, rec = _run(replace(PlantSpec(), actuation=ActuationSpec(delay_ticks=1)))
    commanded, applied = rec.channels["tau_commanded_Nm"], rec.channels["tau_applied_Nm"]
    assert np.allclose(applied[1:], commanded[:-1], atol=1e-9)
    assert not np.allclose(applied[1:], commanded[1:], atol=1e-3)


def test_a_moving_obstacle_is_avoided_through_the_tracker(tmp_path):
    """Program 03 with only the tracker's latency and noise: its expectations still hold."""
    spec = replace(PlantSpec(), tracker=TrackerSpec(rate_hz=30.0, latency_s=0.020, noise_m=0.002))
    plan = compile_source((Path(__file__).parents[2] / "programs" / "03_moving_obstacle.cos").read_text(), "03.cos")
    executor = Executor(plan, plant_spec=spec, seed=1)
    result, _ = executor.run()
    assert str(result.status) == "success", result.message
    tracked = executor.loop.interface.tracked
    assert tracked and all(t.position_m is not None for t in tracked.values())


def test_run_file_takes_a_plant_by_name(tmp_path):
    path = tmp_path / "t.cos"
    path.write_text(SHORT)
    rec = run_file(path, plant="realistic", seed=2)
    assert rec.meta["plant"]["name"] == "realistic" and rec.meta["plant"]["seed"] == 2


def test_cosmos_run_says_which_plant_ran_and_refuses_a_bad_one(capsys, tmp_path):
    path = tmp_path / "t.cos"
    path.write_text(SHORT)
    code = main(["run", str(path), "--no-record", "--plant", "realistic", "--seed", "3"])
    out, _ = capsys.readouterr()
    assert "plant: realistic, seed 3" in out and code in (0, 1)
    code = main(["run", str(path), "--no-record", "--plant", "perfect"])
    _, err = capsys.readouterr()
    assert code == 2 and "unknown plant 'perfect'" in err and "hint:" in err
    code = main(["run", str(path), "--no-record", "--seed", "-1"])
    _, err = capsys.readouterr()
    assert code == 2 and "--seed must be >= 0" in err


@pytest.mark.parametrize("seed", [0, 1])
def test_realistic_runs_keep_a_finite_bounded_state(seed):
    result, rec = _run(REALISTIC, seed)
    assert np.all(np.isfinite(rec.channels["tau_commanded_Nm"]))
    assert str(result.status) in ("success", "failed")
