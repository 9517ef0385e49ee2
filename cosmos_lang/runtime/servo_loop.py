"""`ServoLoop`: one servo tick of the two-rate architecture (Khatib 1987, section 10, figure 2).

Each tick reads the joint state, evaluates the parameters (J, Lambda, mu, p
and the obstacles' distances) if their period has come round, computes the
torque from the setpoint row and holds it on the plant for one servo period.
The plant steps at its own timestep; the servo period must be a whole number
of plant steps. Both `run_two_rate` (fixed-length runs) and the plan executor
(segments that end on conditions) drive the arm through this loop.
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from cosmos_lang.control.avoidance import Avoidance, null_space_torque
from cosmos_lang.control import kernel_layout as K
from cosmos_lang.control.disturbance_observer import DisturbanceObserver
from cosmos_lang.control.osc import OperationalSpaceController
from cosmos_lang.errors import CosmosError
from cosmos_lang.plant.plant import Plant
from cosmos_lang.runtime.obstacle_scene import move_obstacles
from cosmos_lang.runtime.plant_interface import PlantInterface
from cosmos_lang.setpoints.obstacles import Obstacle


OBSERVER_MAX_W_DT = 0.3  # the observer's bandwidth times the servo period, at most
ARENA_HEADROOM = 0.5  # the fraction of MuJoCo's arena used beyond which ticks are not run compiled (run_ticks)


def servo_steps(plant: Plant, servo_rate_hz: float) -> int:
    """Plant steps per servo period; the period must be a whole number of them."""
    ratio = 1.0 / (servo_rate_hz * plant.timestep_s)
    steps = int(round(ratio))
    if steps < 1 or abs(ratio - steps) > 1e-9 * ratio:
        raise CosmosError(
            f"a servo rate of {servo_rate_hz:g} Hz is not a whole number of plant steps of {plant.timestep_s * 1e3:g} ms",
            hint="choose a servo rate that divides the plant rate (e.g. 1000, 500, 250, 125 Hz at 1 ms)",
        )
    return steps


class ServoLoop:
    """The controller driving the plant, one servo tick per `tick` call, on the task's clock.

    `avoidance` adds the obstacles' and joint limits' potentials; the moving ones of
    `scene_obstacles` (default: the avoidance's) are moved in the simulation as the clock runs.
    """

    def __init__(
        self,
        plant: Plant,
        controller: OperationalSpaceController,
        avoidance: Avoidance | None = None,
        scene_obstacles: Sequence[Obstacle] | None = None,
        interface: PlantInterface | None = None,
        observer: DisturbanceObserver | None = None,
    ):
        self.plant, self.controller, self.avoidance = plant, controller, avoidance
        config = controller.config
        self.steps = servo_steps(plant, config.servo_rate_hz)
        self.period_s = self.steps * plant.timestep_s  # [s] one servo tick
        self.parameter_period_s = 1.0 / config.parameter_rate_hz
        if scene_obstacles is None:
            scene_obstacles = avoidance.obstacles if avoidance is not None else ()
        self.moving = [o for o in scene_obstacles if o.moving]
        if interface is None:
            interface = PlantInterface(
                plant, plant.scene.plant_spec, plant.scene.seed, period_s=self.period_s, rate_filter_hz=config.joint_rate_filter_hz,
                gear_ratios=[link.gear_ratio for link in plant.scene.params.links], obstacles=scene_obstacles,
            )
        self.interface = interface
        if observer is None and config.disturbance_observer_rad_s is not None:
            # the observer's stiction logic is for dry friction: a smooth friction model's joints have none
            coulomb = ([0.0 if link.coulomb_smoothing_rad_s is not None else link.coulomb_Nm for link in controller.arm.params.links]
                       if config.friction_compensation else None)
            # at a slow servo rate the bandwidth comes down to what its period can carry (w dt <= 0.3)
            bandwidth_rad_s = min(config.disturbance_observer_rad_s, OBSERVER_MAX_W_DT / self.period_s)
            observer = DisturbanceObserver(controller.arm, bandwidth_rad_s, self.period_s,
                                           config.disturbance_limit_fraction, coulomb_Nm=coulomb)
        self.observer = observer  # None: the model's errors go uncompensated
        task_only = config.disturbance_task_only
        self._disturbance_task_only = controller.arm.dof > 6 if task_only is None else bool(task_only)
        params, L, n = controller.kernel_params, controller.layout, controller.arm.dof
        self._n, self._layout = n, L
        self._friction_on = params[K.P_FRICTION] != 0.0
        self._viscous = params[L.P_B : L.P_B + n].copy()
        self._torque_limit = params[L.P_TAULIM : L.P_TAULIM + n].copy()
        self._pose_of = self.interface.obstacle_pose if self.interface.tracked else None  # None: the scripted trajectories
        self.obstacle_torque = np.zeros(n)
        # the links' repulsion, routed through the null space (ControllerConfig.null_space_link_avoidance)
        self._link_torque = np.zeros(n) if avoidance is not None and avoidance.links_in_null_space else None
        self.clearance_m = np.full(len(avoidance.obstacles) if avoidance is not None else 0, np.inf)
        self.terms = None  # the parameter level's latest evaluation
        self._avoid_terms = None
        self._next_parameters_s = -np.inf  # the first tick evaluates them
        self._handles = plant.compiled_handles() if self.interface.exact else None

    def tick(
        self,
        t_s: float,
        row: np.ndarray,
        compliance_row: np.ndarray,
        state: np.ndarray,
        out: np.ndarray,
        before_step: Callable[[], None] | None = None,
    ) -> tuple[bool, bool]:
        """One tick at task time `t_s`: `out` gets the tick's log line; returns (saturated, parameters evaluated)."""
        reading = self.interface.read(t_s)
        q, qd = reading.q_rad, reading.qd_rad_s
        evaluated = self._evaluate_if_due(q, t_s)
        if self.avoidance is not None:
            self.avoidance.torque(q, t_s, self._avoid_terms, self.obstacle_torque, self._link_torque)
            if self._link_torque is not None:
                L = self._layout
                null_space_torque(self.terms.packed, L.T_NTA, L.T_AINV, self._n, self._link_torque, self.obstacle_torque)
            if self.avoidance.circulation and self._avoid_terms is not None and self._avoid_terms.count:
                n = self._n
                J_tool = self.terms.packed[K.T_J : K.T_J + 6 * n].reshape(6, n)
                self.avoidance.circulation_torque(self._avoid_terms, row[K.R_P : K.R_P + 3], J_tool, self.obstacle_torque)
        observer = self.observer
        if observer is not None:
            observer.update(q)
        saturated = self.controller.servo_row(
            self.terms, q, qd, reading.wrench, row, compliance_row, state, self.obstacle_torque, out
        )
        if observer is not None:
            saturated = self._compensate(observer, q, qd, reading.wrench - state[K.S_BIAS : K.S_BIAS + 6], state, out)
        if before_step is not None:
            before_step()
        self.interface.command(out[K.O_TAU : K.O_TAU + self._n], self.steps)
        if self.moving:  # the simulation's obstacles, where they are at the end of this step
            move_obstacles(self.plant, self.moving, t_s + self.period_s)
        return saturated, evaluated

    def _due(self, t_s: float) -> bool:
        # Parameters are due when their period has come round; ticks come only on the servo grid,
        # so at 125/40 Hz they are evaluated at the first tick at or after each 25 ms mark.
        return t_s >= self._next_parameters_s - 1e-9

    def _evaluate_if_due(self, q: np.ndarray, t_s: float) -> bool:
        """The parameter level at `q` if its period has come round at `t_s`: whether it was evaluated."""
        if not self._due(t_s):
            return False
        self.terms = self.controller.evaluate_parameters(q)
        if self.avoidance is not None:
            self._avoid_terms = self.avoidance.evaluate(q, t_s, self._pose_of)
            self.clearance_m = self._avoid_terms.clearance_m
        if not np.isfinite(self._next_parameters_s):
            self._next_parameters_s = t_s
        while self._next_parameters_s <= t_s + 1e-9:
            self._next_parameters_s += self.parameter_period_s
        return True

    # -- runs of ticks as one compiled call (runtime/servo_burst.py) ----------------

    @property
    def burst_ready(self) -> bool:
        """Whether `run_ticks` applies: the ideal plant's readings and commands, nothing per tick in Python
        (no obstacles or joint-limit potentials, no moving objects, no disturbance observer)."""
        return (self.interface.exact and self.interface.actuators is None and self.avoidance is None and not self.moving
                and self.observer is None and self._handles is not None and len(self._handles.ctrl) == self._n)

    def run_ticks(self, t0_s: float, rows: np.ndarray, per_tick_rows: bool, compliance_row: np.ndarray, state: np.ndarray,
                  log: np.ndarray, saturated: np.ndarray, parameter_ticks: np.ndarray) -> None:
        """`tick` for each line of `log` from task time `t0_s`, the ticks between two parameter evaluations
        in one compiled call (only when `burst_ready`). rows[k] is tick k's setpoint row (rows[0] for all
        when not `per_tick_rows`); saturated[k] and parameter_ticks[k] are set as `tick` returns them."""
        from cosmos_lang.runtime.servo_burst import NO_WARNING, burst_kernel_for, plant_operands  # numba: compiled at first use

        kernel, controller, period_s = burst_kernel_for(self._n), self.controller, self.period_s
        operands = (compliance_row, state, self.obstacle_torque)
        buffers = (controller.kernel_params, controller.kernel_work, log, saturated) + plant_operands(self._handles, self.steps)
        ticks, k = len(log), 0
        while k < ticks:
            if self.plant.arena_used() > ARENA_HEADROOM:
                # MuJoCo's fatal errors (an arena overflow) are exceptions only through its Python bindings:
                # near one, the rest of the run goes tick by tick, which computes the same
                for j in range(k, ticks):
                    saturated[j], parameter_ticks[j] = self.tick(t0_s + j * period_s, rows[j] if per_tick_rows else rows[0],
                                                                 compliance_row, state, log[j])
                return
            t_s = t0_s + k * period_s
            parameter_ticks[k] = self._evaluate_if_due(self.interface.angles(), t_s)
            end, next_s = k + 1, self._next_parameters_s - 1e-9  # the ticks until the next evaluation is due
            while end < ticks and t0_s + end * period_s < next_s:
                end += 1
            plant_t0_s = self.plant.time_s
            warned = kernel(k, end, rows, per_tick_rows, *operands, self.terms.packed, *buffers)
            if warned != NO_WARNING:
                self.plant.raise_step_warning(plant_t0_s + (warned - k) * period_s, log[warned, K.O_TAU : K.O_TAU + self._n])
            k = end

    def _compensate(self, observer: DisturbanceObserver, q, qd, wrench_sensor, state: np.ndarray, out: np.ndarray) -> bool:
        """Add the observer's cancellation of the unmodelled torque to the tick's command; saturation anew."""
        n = self._n
        raw = out[self._layout.O_RAW : self._layout.O_RAW + n]
        null_space = None
        if self._disturbance_task_only:
            L, packed = self._layout, self.terms.packed
            null_space = (packed[L.T_NTA : L.T_NTA + n * n].reshape(n, n), packed[L.T_AINV : L.T_AINV + n * n].reshape(n, n))
        raw += observer.compensation(q, null_space)
        limit = self._torque_limit
        out[K.O_TAU : K.O_TAU + n] = np.clip(raw, -limit, limit)
        friction = self._viscous * qd + state[K.S_TC : K.S_TC + n] if self._friction_on else np.zeros(n)
        coulomb = state[K.S_TC : K.S_TC + n] if self._friction_on else None
        observer.sent(q, out[K.O_TAU : K.O_TAU + n], friction, wrench_sensor, coulomb_in_effect_Nm=coulomb)
        return bool(np.any(np.abs(raw) > limit))
