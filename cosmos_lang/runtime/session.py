"""`ArmSession`: a simulated PUMA that persists across plans (the REPL's arm), and its runs as one recording.

Each plan runs on the same plant through `Executor(plan, setup=..., settle=False)`,
its clock continuing where the last run stopped. When a plan's scene differs
(tool, obstacles, fixtures, controller), the plant is rebuilt at the arm's
current joint angles. `concatenate` joins the runs' recordings into one that
`cosmos replay` and `cosmos plot` read like any other.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, replace

import numpy as np

from cosmos_lang import __version__
from cosmos_lang.lang.plan import Plan
from cosmos_lang.plant.plant_spec import IDEAL, PlantSpec
from cosmos_lang.recording.meta import RecordingMeta
from cosmos_lang.recording.recording import CHANNELS, Recording
from cosmos_lang.robot.params import ArmParams
from cosmos_lang.runtime.build import Setup, build
from cosmos_lang.runtime.controller_choice import AUTO, choose
from cosmos_lang.runtime.executor import DEFAULT_DURATION_LIMIT_S, Executor
from cosmos_lang.runtime.outcome import RunResult, RunStatus

OBSTACLE_CHANNELS = ("clearance_m", "obstacle_position_m", "obstacle_quat_wxyz")


def scene_key(plan: Plan) -> str:
    """What the plant and the controller are built from: equal keys share a plant."""
    d = plan.to_dict()
    return json.dumps([d["tool"], d["obstacles"], d["fixtures"], d["controller"]], sort_keys=True)


@dataclass(frozen=True)
class Piece:
    """One run of the session: its recording, and where its lines go in the session's program.

    Lines from `input_line` on are the input's; they become `saved_line` + (line - input_line)."""

    recording: Recording
    input_line: int
    saved_line: int

    def line(self, line: int) -> int:
        if line <= 0:
            return line
        return self.saved_line + max(0, line - self.input_line)


class ArmSession:
    """The arm of an interactive session, starting at `plan.start_q_rad` in `plan`'s scene."""

    def __init__(self, plan: Plan, params: ArmParams | None = None, plant_spec: PlantSpec = IDEAL, seed: int = 0,
                 model=AUTO, observer_rad_s=AUTO):
        self.params, self.plant_spec, self.seed = params, plant_spec, seed
        self.model, self.observer_rad_s = model, observer_rad_s  # the controller's (runtime/controller_choice.py)
        self.start_q_rad = tuple(plan.start_q_rad)
        self.t_s = 0.0  # [s] the session's task time: where the next run's clock starts
        self.settled = False  # the first run holds the start and zeroes the wrist sensor
        self.wrench_world = np.zeros(6)  # [N, N m] the last tick's sensed wrench
        self.setup: Setup = self._build(plan, self.start_q_rad)
        self._key = scene_key(plan)
        self._carried = None  # (servo state, compliance) at the end of the last run on this plant
        self.flags: dict[str, bool] = {}  # the labels of `until ... as NAME` that runs have set (or cleared)

    def _build(self, plan: Plan, q_rad) -> Setup:
        controller = choose(plan.controller, self.plant_spec, model=self.model, observer_rad_s=self.observer_rad_s)
        setup = build(replace(plan, controller=controller), self.params, self.plant_spec, self.seed)
        setup.plant.reset(q=np.array(q_rad))
        return setup

    @property
    def q_rad(self) -> np.ndarray:
        return self.setup.plant.q

    def tool_pose(self) -> np.ndarray:
        """T_world_tool at the measured joint angles (the controller's model)."""
        return self.setup.arm.tool_pose(self.q_rad)

    def use_scene(self, plan: Plan) -> bool:
        """Rebuild the plant at the current joint angles if `plan`'s scene differs; True if it did."""
        key = scene_key(plan)
        if key == self._key:
            return False
        self.setup = self._build(plan, self.q_rad)
        self._key = key
        self._carried = None  # a new controller: hold, and zero the sensor again (it does so only at rest)
        self.settled = False
        return True

    def reset(self, plan: Plan) -> None:
        """The arm back at the start configuration, at rest, in `plan`'s scene; the clock goes on."""
        self.setup = self._build(plan, self.start_q_rad)
        self._key = scene_key(plan)
        self._carried = None
        self.settled = False
        self.wrench_world = np.zeros(6)

    def run(self, plan: Plan, *, on_print=None, on_result=None, observers=(), speed: float | None = None,
            duration_limit_s: float = DEFAULT_DURATION_LIMIT_S) -> tuple[RunResult, Recording]:
        """Run `plan` on the arm as it is; never raises for what happens on the robot."""
        self.use_scene(plan)
        # go on from the last run as one program would (the sensor's bias, a compliance block's blend)
        executor = Executor(plan, setup=self.setup, start_time_s=self.t_s, settle=not self.settled, on_print=on_print,
                            on_result=on_result,
                            observers=observers, speed=speed, duration_limit_s=duration_limit_s, resume=self._carried,
                            flags=self.flags)
        result, recording = executor.run()
        self._carried = executor.carried()
        self.flags = dict(executor.runner.sensed.flags)
        self.settled = True
        if recording.ticks:
            self.t_s = float(recording.time_s[-1]) + executor.loop.period_s
            self.wrench_world = recording.wrench_world[-1].copy()
        return result, recording


def _union(groups) -> tuple:
    """The named things (obstacles, fixtures) of every group, the first of each name."""
    out: dict[str, object] = {}
    for group in groups:
        for thing in group:
            out.setdefault(thing.name, thing)
    return tuple(out.values())


def concatenate(pieces: list[Piece], *, program: str, source: str, start_q_rad, status: RunStatus, message: str) -> Recording:
    """The pieces as one recording: channels end to end, obstacles the union of theirs (by name).

    An obstacle absent from a piece has infinite clearance there and sits at its declared pose.
    Instruction indices are offset so they index the joined instruction list of meta["plan"].
    """
    if not pieces:
        raise ValueError("concatenate needs at least one piece")
    metas = [RecordingMeta.from_dict(p.recording.meta) for p in pieces]
    plans = [m.plan for m in metas]
    obstacles = _union(plan.obstacles for plan in plans)
    names = [o.name for o in obstacles]
    channels: dict[str, list[np.ndarray]] = {name: [] for name in CHANNELS}
    events: list[dict] = []
    expectations: list[dict] = []
    instructions: tuple = ()
    for piece, plan in zip(pieces, plans):
        rec, offset, n = piece.recording, len(instructions), piece.recording.ticks
        for name in CHANNELS:
            if name not in OBSTACLE_CHANNELS:
                channels[name].append(rec.channels[name])
        here = rec.obstacle_names
        clearance = np.full((n, len(names)), np.inf)
        position = np.zeros((n, len(names), 3))
        quat = np.zeros((n, len(names), 4))
        for j, obstacle in enumerate(obstacles):
            if obstacle.name in here:
                i = here.index(obstacle.name)
                clearance[:, j], position[:, j], quat[:, j] = rec.clearance_m[:, i], rec.obstacle_position_m[:, i], rec.obstacle_quat_wxyz[:, i]
            else:
                position[:, j], quat[:, j] = obstacle.pose.position_m, obstacle.pose.quat_wxyz
        channels["clearance_m"].append(clearance)
        channels["obstacle_position_m"].append(position)
        channels["obstacle_quat_wxyz"].append(quat)
        channels["instruction"][-1] = np.where(rec.instruction >= 0, rec.instruction + offset, rec.instruction).astype("i4")
        channels["line"][-1] = np.array([piece.line(int(v)) for v in rec.line], dtype="i4")
        for event in rec.events:
            shifted = dict(event, line=piece.line(int(event["line"])))
            if shifted["instruction"] >= 0:
                shifted["instruction"] += offset
            events.append(shifted)
        expectations += [dict(e, line=piece.line(int(e["line"]))) for e in rec.expectations]
        instructions += plan.instructions
    joined = {name: np.concatenate(parts) for name, parts in channels.items()}
    # the last run's scene and controller, with every obstacle and fixture of the session
    plan = dataclasses.replace(plans[-1], obstacles=obstacles, fixtures=_union(p.fixtures for p in plans),
                               instructions=instructions, start_q_rad=tuple(start_q_rad))
    meta = RecordingMeta.of(
        plan, cosmos_version=__version__, program=program, source=source, include_sources=(), status=status,
        message=message,
        # the bugs in COSMOS that ended inputs of the session (each piece keeps its own), or None
        traceback="\n".join(t for m in metas if (t := m.traceback)) or None,
        summary={"segments": [s for m in metas for s in m.summary.get("segments", [])], "expectations": expectations},
        plant=metas[-1].plant if metas else None,  # one session, one plant (the last run's meta has it whole)
    )
    return Recording(joined, events, expectations, meta.to_dict())
