"""Obstacle-avoidance experiments (Khatib 1987, section 10) on the simulated arm.

The arm goes from rest to a goal 45 cm away as an attractive pole with
velocity saturation (no path planner). An obstacle sits above the straight
path, low enough that the peg and the wrist would hit it. Each scenario runs
twice: with FIRAS on every link, and without, to show the collision avoided.
Contacts and clearances are the simulator's.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import mujoco
import numpy as np

from cosmos_lang.control.avoidance import Avoidance
from cosmos_lang.control.osc import OperationalSpaceController
from cosmos_lang.geometry import Box, Cone, Cylinder, PlacedShape, Pose, Sphere
from cosmos_lang.plant import Plant, Scene
from cosmos_lang.robot.arm import Arm
from cosmos_lang.runtime.obstacle_scene import scene_objects
from cosmos_lang.runtime.two_rate import run_two_rate
from cosmos_lang.robot.params import ArmParams
from cosmos_lang.setpoints import ControllerConfig, GoalAttraction, NullSpaceGains
from cosmos_lang.setpoints.obstacles import Obstacle, Waypoints
from cosmos_lang.validation.plant_choice import controller_arm, controller_config, plant_of

REDUNDANT_POSTURE_KP_1_S2 = 25.0  # as lang/compile.py's for a program on an arm with joints to spare

TOOL = "peg"
Q_START = np.radians([0, 45, -160, 0, 45, 0])
TRAVEL_M = 0.45  # along world y
V_MAX_M_S = 0.2
DURATION_S = 5.0
DROP_M = 0.03  # the obstacle's centre is this far above the straight path of the tool point


def start_and_goal(arm: Arm, q_start_rad=Q_START) -> tuple[np.ndarray, np.ndarray]:
    T0 = arm.tool_pose(q_start_rad)
    T1 = T0.copy()
    T1[1, 3] += TRAVEL_M
    return T0, T1


def scenarios(arm: Arm, q_start_rad=Q_START) -> dict[str, Obstacle]:
    """A box, a cylinder, a cone, a composite and a moving sphere, each across the way."""
    T0, T1 = start_and_goal(arm, q_start_rad)
    mid = 0.5 * (T0[:3, 3] + T1[:3, 3]) + np.array([-0.05, 0.0, DROP_M])  # over the peg, off centre
    at = Pose(tuple(mid))
    post = Pose(tuple(mid + [0.0, 0.0, 0.12]))
    return {
        "box": Obstacle("box", (PlacedShape(Box((0.05, 0.05, 0.05))),), at),
        "cylinder": Obstacle("cylinder", (PlacedShape(Cylinder(0.05, 0.05)),), at),
        "cone": Obstacle("cone", (PlacedShape(Cone(0.06, 0.12)),), at),
        "composite": Obstacle(
            "composite",
            (
                PlacedShape(Box((0.06, 0.03, 0.03))),  # a bar across the way...
                PlacedShape(Cylinder(0.02, 0.08), Pose((0.0, 0.0, 0.1))),  # ...on a post
                PlacedShape(Sphere(0.03), Pose((0.06, 0.0, 0.0))),  # ...with a knob
            ),
            at,
        ),
        # comes down into the way from 15 cm above in the first second, as the arm sets off
        "moving": Obstacle(
            "moving",
            (PlacedShape(Sphere(0.05)),),
            Pose(tuple(mid + [0.0, 0.0, 0.15])),
            motion=Waypoints((0.0, 1.0), (Pose(tuple(mid + [0.0, 0.0, 0.15])), at)),
        ),
    }


@dataclass(frozen=True)
class ReachResult:
    name: str
    avoided: bool  # FIRAS on
    contact_ticks: int  # servo ticks with any arm-obstacle contact in the simulation
    goal_error_m: float  # at the end
    min_clearance_m: float  # the simulator's smallest arm-obstacle distance over the run


def _arm_obstacle_distance(plant: Plant, arm_geoms: list[int], obstacle_geoms: list[int]) -> float:
    model, data = plant.model, plant.mujoco_data
    fromto = np.zeros(6)
    return min(mujoco.mj_geomDistance(model, data, a, o, 0.5, fromto) for a in arm_geoms for o in obstacle_geoms)


def _arm_plant_controller(params: ArmParams | None, objects, **options):
    """The PUMA on the chosen plant (plant_choice.py), or another arm (`params`) on the ideal plant, its null space
    holding its start `redundant_start` as a program's does; and the start configuration."""
    if params is None:
        return controller_arm(TOOL), plant_of(Scene(tool=TOOL, objects=objects)), controller_config(**options), Q_START
    q_start = redundant_start(params)
    posture = NullSpaceGains(kp_1_s2=REDUNDANT_POSTURE_KP_1_S2, q_posture_rad=tuple(q_start))
    return Arm(TOOL, params), Plant(Scene(params=params, tool=TOOL, objects=objects)), ControllerConfig(null_space=posture, **options), q_start


def redundant_start(params: ArmParams) -> np.ndarray:
    """Another arm's start for these experiments: its ready pose (the Panda's), else its qdown."""
    return params.configuration("ready" if "ready" in params.configurations_rad else "qdown")


def reach(obstacle: Obstacle, avoid: bool, params: ArmParams | None = None, circulation: bool | None = None) -> ReachResult:
    """From the start to a goal 45 cm along y past `obstacle`; `params`: another arm than the PUMA (`_arm_plant_controller`);
    `circulation`: ControllerConfig.obstacle_circulation (None: the arm's default)."""
    options = {} if circulation is None else {"obstacle_circulation": circulation}
    arm, plant, config, q_start = _arm_plant_controller(params, scene_objects([obstacle]), **options)
    plant.reset(q_start)
    controller = OperationalSpaceController(arm, config)
    avoidance = Avoidance(arm, [obstacle] if avoid else [], controller.config)
    model = plant.model
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or "" for g in range(model.ngeom)]
    obstacle_geoms = [g for g, n in enumerate(names) if n.startswith(f"obj_{obstacle.name}_")]
    arm_geoms = [g for g, n in enumerate(names) if n.startswith(("link", "tool_"))]
    touching, clearance = [], []

    def watch(k: int, t: float) -> None:
        touching.append(any(a.startswith("obj_") or b.startswith("obj_") for a, b, _ in plant.contacts()))
        if k % 10 == 0:  # the simulator's distance, every 10 ms
            clearance.append(_arm_obstacle_distance(plant, arm_geoms, obstacle_geoms))

    _, T1 = start_and_goal(arm, q_start)
    goal = GoalAttraction(Pose.from_matrix(T1), v_max_m_s=V_MAX_M_S)
    run_two_rate(plant, controller, goal, DURATION_S, avoidance=avoidance, scene_obstacles=[obstacle], before_step=watch)
    return ReachResult(
        obstacle.name,
        avoid,
        int(sum(touching)),
        float(np.linalg.norm(plant.tool_pose()[:3, 3] - T1[:3, 3])),
        float(min(clearance)),
    )


@dataclass(frozen=True)
class JointLimitResult:
    margin_rad: float  # how far joint 1 stayed from its limit (without limit avoidance it goes past the goal's side)
    limit_contact_ticks: int  # ticks with MuJoCo's joint-limit constraint active


def joint_limit(avoid: bool = True, params: ArmParams | None = None) -> JointLimitResult:
    """A goal that needs joint 1 15 deg past its limit (the PUMA's at 175 deg, its limit 160), from 20 deg inside it:
    the arm stops short of the limit (a redundant arm: its other joints may take up the rest)."""
    arm, plant, config, q_start = _arm_plant_controller(params, (), joint_limit_avoidance=avoid)
    if params is None:
        q0, goal_q = np.radians([140, 45, -160, 0, 45, 0]), np.radians([175, 45, -160, 0, 45, 0])
    else:
        q0, goal_q = q_start.copy(), q_start.copy()
        q0[0], goal_q[0] = arm.q_max[0] - np.radians(20.0), arm.q_max[0] + np.radians(15.0)
        if not avoid:  # the null space's limit potential off too: nothing keeps joint 1 off
            config = replace(config, null_space_joint_limits=False)
    plant.reset(q0)
    controller = OperationalSpaceController(arm, config)
    avoidance = Avoidance(arm, [], controller.config)
    active = []
    run_two_rate(
        plant,
        controller,
        GoalAttraction(Pose.from_matrix(arm.tool_pose(goal_q)), v_max_m_s=V_MAX_M_S),
        3.0,
        avoidance=avoidance,
        before_step=lambda k, t: active.append(plant.joint_limit_active()),
    )
    return JointLimitResult(float(arm.q_max[0] - plant.q[0]), int(sum(active)))
