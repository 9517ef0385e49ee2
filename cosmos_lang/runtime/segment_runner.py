"""`SegmentRunner`: one plan segment on the arm, tick by tick, until it ends, and how it ended.

Every servo tick, after the controller's torque has been applied: faults
(non-finite or runaway state, deep penetration), then the guards (each must
hold, or the task stops safely), then the `until` conditions (level-
triggered: the first that holds ends the motion), then the timeout, then
whether the motion is done (reached and settled, or a dwell's time is up).
"""

from __future__ import annotations

import math
import time

import numpy as np

from cosmos_lang.control import kernel_layout as K
from cosmos_lang.control.osc import STATIC_RATE_RAD_S
from cosmos_lang.errors import SimulationError
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.lang import plan as P
from cosmos_lang.lang.joint_paths import ZONE_FRACTION
from cosmos_lang.runtime import outcome as O
from cosmos_lang.runtime.conditions import Sensed, observed, predicate
from cosmos_lang.runtime.segment_motion import SegmentMotion, dwell_motion, segment_motion
from cosmos_lang.setpoints.compliance import Compliance

POSITION_TOLERANCE_M = 1e-3  # reached: within 1 mm on every stiff position axis...
ROTATION_TOLERANCE_RAD = np.radians(0.5)  # ...and 0.5 deg on every stiff rotation axis...
SPEED_TOLERANCE_M_S = 5e-3  # ...and moving slower than 5 mm/s
SAFE_STOP_S = 0.5  # [s] a tripped guard: hold the pose (all axes position-controlled) this long
RUNAWAY_FACTOR = 4.0  # a joint rate beyond this times the controller's joint-rate limit is a fault
PENETRATION_FAULT_M = 0.010  # [m] deeper contact than this is a fault (the contact model is soft, not this soft)
PENETRATION_CHECK_TICKS = 10
SATURATION_FAULT_S = 1.0  # [s] motor torques at their limits this long, without a break, is a fault
SATURATION_EVENT_S = 0.02  # [s] a stretch of saturation this long is an event of the recording
SETTLE_S = 0.05  # [s] the start configuration is held this long before the program's first instruction


def joint_limit_note(q_rad, q_min, q_max, margin_rad: float) -> str:
    """"; joint 6 at its limit (264.6 deg, the limit is 266 deg)" for each joint within `margin_rad` of a limit, else "".

    The controller's joint-limit potential holds a joint a degree or two off its limit, so a motion that
    asks for more stalls there (`lang.joint_paths`: within half the potential's zone).
    """
    notes = []
    for j, (q, low, high) in enumerate(zip(q_rad, q_min, q_max)):
        limit = high if high - q < q - low else low
        if abs(limit - q) <= margin_rad:
            notes.append(f"joint {j + 1} at its limit ({np.degrees(q):.1f} deg, the limit is {np.degrees(limit):g} deg)")
    return "".join(f"; {note}" for note in notes)


class SegmentRunner:
    """The run's servo state across segments: clock, last log line, sensed values, flags, poses."""

    def __init__(self, executor, duration_limit_s: float, speed: float | None, on_tick, observers=(), start_time_s: float = 0.0):
        self.ex, self.duration_limit_s, self.on_tick = executor, duration_limit_s, on_tick
        self.speed = speed  # simulated seconds per wall-clock second; None: as fast as it goes
        self.observers = tuple(observers)
        setup = executor.setup
        self.plant, self.arm, self.controller, self.loop = setup.plant, setup.arm, setup.controller, executor.loop
        self.period_s = self.loop.period_s
        self.t = start_time_s  # [s] task time
        self.instruction = 0
        q = self.plant.q
        self.state = self.controller.new_state(None)
        T = self.arm.tool_pose(q)
        self.sensed = Sensed(np.zeros(6), T[:3, 3].copy(), T[:3, :3].copy(), time_s=self.t,
                             obstacles={o.name: o for o in executor.plan.obstacles})
        self.out = np.zeros(K.OUT_SIZE)
        self.hold = Pose.from_matrix(T)  # what a dwell holds: the last target reached, or where the arm is
        self.compliance: Compliance | None = None  # of the last segment (a selection blends out in its frame)
        self.rate_limit = RUNAWAY_FACTOR * self.controller.config.joint_velocity_limit_rad_s
        self.wall0 = None
        self._current = Compliance.position()
        self._ticks_since_contact_check = 0
        self._saturated_since_s: float | None = None

    def start(self) -> None:
        """Hold the start configuration for SETTLE_S, then zero the wrist sensor (at rest, out of contact).

        At the very first instant the motors give no torque yet: the arm is released
        under gravity and the sensor feels the tool falling, not its weight at rest.
        """
        crow = self.controller.compliance_row(Compliance.position())
        row = dwell_motion(self.hold).rows[0]
        self.ex.recorder.event(self.t, "settle", -1, 0, f"holding the start configuration for {SETTLE_S * 1e3:.0f} ms, zeroing the wrist sensor")
        for _ in range(max(1, int(round(SETTLE_S / self.period_s)))):
            self._tick(-1, 0, row, crow)
            qd = self.out[K.O_QD : K.O_QD + 6]
            if not np.all(np.isfinite(self.out[: K.O_WRENCH_WORLD + 6])) or np.max(np.abs(qd)) > self.rate_limit:
                raise SimulationError(
                    f"the arm did not hold its start configuration (joint rates up to {np.max(np.abs(qd)):.3g} rad/s "
                    f"at t = {self.t:.3f} s): the gains are unstable at this servo rate",
                    hint="kp dt^2 and kv dt must stay well below 1: e.g. gains bandwidth 10 rad/s at 1000 Hz",
                )
        if np.max(np.abs(self.plant.qd)) > STATIC_RATE_RAD_S:
            raise SimulationError(
                f"the arm is still moving after holding its start configuration for {SETTLE_S * 1e3:.0f} ms "
                f"(joint rates up to {np.max(np.abs(self.plant.qd)):.3g} rad/s): the gains may be unstable"
            )
        terms = self.controller.evaluate_parameters(self.plant.q)
        self.controller.tare(terms, self.plant.q, self.plant.qd, self.plant.wrench_on_tool(), self.state)

    def measured_pose(self) -> Pose:
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = self.sensed.rotation, self.sensed.position_m
        return Pose.from_matrix(T)

    def _compliance(self, segment: P.Segment) -> Compliance:
        if segment.compliance is not None:
            return segment.compliance
        if self.compliance is not None and any(self.compliance.force_axes):
            # leaving a compliance block: every axis position-controlled, in the block's frame, so the
            # selection blends back per axis of that frame (no snap-back)
            c = self.compliance
            return Compliance(frame=c.frame, attached_to_tool=c.attached_to_tool, switch_time_s=c.switch_time_s, decouple_external=False)
        return Compliance.position()

    # ------------------------------------------------------------ one segment
    def run(self, pc: int, segment: P.Segment) -> O.SegmentResult:
        ex, plan = self.ex, self.ex.plan
        line = segment.span.line
        result = O.SegmentResult(pc, line, plan.statement_text(segment.span), segment.kind, O.REACHED, start_s=self.t)
        start = self.measured_pose()
        motion = segment_motion(segment, self.arm, start, self.plant.q, self.hold, self.sensed.captured, self.period_s)
        compliance = self._compliance(segment)
        crow = self.controller.compliance_row(compliance)
        self.state = self.controller.new_state(compliance, self.state)
        self._current = compliance
        stops = [(predicate(s.condition), s) for s in segment.stops]
        guards = [(predicate(g.condition), g) for g in segment.guards]
        timeout = segment.timeout_s if segment.timeout_s is not None else np.inf
        stiff = self._stiff_axes(compliance, crow)
        ex.recorder.event(self.t, "start", pc, line, f"{segment.kind}: {result.statement}")
        for label in segment.labels:
            self.sensed.flags[label] = False
        k, previous = 0, self.sensed.position_m.copy()
        try:
            while True:
                row = motion.row(k)
                self._tick(pc, line, row, crow)
                k += 1
                elapsed = k * self.period_s
                self._measure(result)
                speed = math.hypot(*(self.sensed.position_m - previous)) / self.period_s
                previous = self.sensed.position_m.copy()
                ended = self._checks(pc, segment, motion, result, stops, guards, timeout, elapsed, stiff, speed)
                if ended:
                    break
        except KeyboardInterrupt as stop:  # str(stop) names a signal other than SIGINT (cli/interrupts.py)
            result.outcome, result.detail = O.INTERRUPTED, str(stop) or "Ctrl-C"
        except SimulationError as error:
            result.outcome, result.detail = O.FAULT, error.message
        result.end_s = self.t
        self.compliance = compliance
        self.hold = motion.target if result.outcome == O.REACHED and motion.target is not None else self.measured_pose()
        if result.outcome == O.GUARD:
            self._safe_stop(pc, line)
        ex.recorder.event(self.t, "end", pc, line, f"{result.outcome}{': ' + result.detail if result.detail else ''}",
                          outcome=result.outcome, label=result.label)
        return result

    def _checks(self, pc, segment, motion: SegmentMotion, result, stops, guards, timeout, elapsed, stiff, speed) -> bool:
        """Whether the segment ends at this tick; fills in `result` when it does."""
        s, out = self.sensed, self.out
        qd = out[K.O_QD : K.O_QD + 6]
        if not np.all(np.isfinite(out[: K.O_WRENCH_WORLD + 6])):
            result.outcome, result.detail = O.FAULT, f"the state is not finite at t = {self.t:.3f} s (the simulation diverged)"
            return True
        if np.max(np.abs(qd)) > self.rate_limit:
            j = int(np.argmax(np.abs(qd)))
            result.outcome = O.FAULT
            result.detail = f"runaway: joint {j + 1} at {qd[j]:.1f} rad/s, beyond {self.rate_limit:g} rad/s (t = {self.t:.3f} s)"
            return True
        # (1e-9: the clock is a sum of periods, so 1000 ticks of 1 ms may come to 0.999999... s)
        if self._saturated_since_s is not None and self.t - self._saturated_since_s >= SATURATION_FAULT_S - 1e-9:
            result.outcome = O.FAULT
            result.detail = (
                f"the motor torques stayed at their limits for {SATURATION_FAULT_S:g} s (from t = {self._saturated_since_s:.2f} s): "
                "the gains are too high for the servo rate, or the task asks more than the motors can give"
            )
            return True
        penetration = self._penetration()
        if penetration is not None:
            result.outcome, result.detail = O.FAULT, penetration
            return True
        for holds, guard in guards:
            if not holds(s):
                text = self.ex.plan.statement_text(guard.span)
                result.outcome = O.GUARD
                result.detail = f"guard at line {guard.span.line} ({text}) did not hold: {observed(guard.condition, s)}"
                return True
        for fired, stop in stops:
            if fired(s):
                result.outcome, result.label = O.STOPPED, stop.label
                result.detail = f"until {'`' + stop.label + '`' if stop.label else 'condition'} ({observed(stop.condition, s)})"
                if stop.label:
                    s.flags[stop.label] = True
                self.ex.recorder.event(self.t, "condition", pc, segment.span.line, result.detail, label=stop.label)
                return True
        if elapsed >= timeout - 1e-9:
            if segment.timeout_is_end:
                result.outcome = O.REACHED
                return True
            result.outcome, result.label = O.TIMEOUT, segment.timeout_label
            result.detail = f"after {timeout:g} s" + ("" if segment.timeout_label else " (not handled: no `as` label)")
            if segment.timeout_label:
                s.flags[segment.timeout_label] = True
            return True
        if self.t >= self.duration_limit_s - 1e-9:
            result.outcome, result.detail = O.FAULT, f"the run reached its duration limit of {self.duration_limit_s:g} s"
            return True
        if motion.kind == "dwell" or elapsed < min(motion.trajectory_s, motion.limit_s):
            return False  # (the errors are computed only once they can end the segment)
        error = self._axis_errors(stiff)
        settled = error[0] < POSITION_TOLERANCE_M and error[1] < ROTATION_TOLERANCE_RAD and speed < SPEED_TOLERANCE_M_S
        if elapsed >= motion.trajectory_s and settled:
            return True
        if elapsed >= motion.limit_s:
            result.outcome = O.NOT_REACHED
            result.detail = f"{error[0] * 1e3:.1f} mm and {np.degrees(error[1]):.1f} deg from the target after {elapsed:.1f} s"
            # why, if a joint is held at a limit: the measured joint angles, as the controller has them
            margin = ZONE_FRACTION * self.controller.config.joint_limit_zone_rad
            result.detail += joint_limit_note(out[K.O_Q : K.O_Q + 6], self.arm.q_min, self.arm.q_max, margin)
            return True
        return False

    # ------------------------------------------------------------ the tick
    def _tick(self, pc: int, line: int, row: np.ndarray, crow: np.ndarray) -> None:
        saturated, evaluated = self.loop.tick(self.t, row, crow, self.state, self.out)
        if not saturated:
            self.end_saturation(pc, line)
        elif self._saturated_since_s is None:
            self._saturated_since_s = self.t
        self.ex.recorder.tick(self.t, self.out, row, crow, pc, line, evaluated, saturated, self.loop.clearance_m,
                              self.plant.applied_torque)
        s, out = self.sensed, self.out
        s.time_s = self.t  # the time of this measurement, as the recording logs it
        self.t += self.period_s
        s.wrench_world = out[K.O_WRENCH_WORLD : K.O_WRENCH_WORLD + 6].copy()
        s.position_m = out[K.O_POS : K.O_POS + 3].copy()
        s.rotation = out[K.O_ROT : K.O_ROT + 9].reshape(3, 3).copy()
        s.clearance_m = float(np.min(self.loop.clearance_m)) if len(self.loop.clearance_m) else float("inf")
        if self.on_tick is not None:
            self.on_tick(self.t, pc, line)
        for observer in self.observers:
            observer.tick(self.t, self.ex.recorder)
        if self.speed is not None:
            if self.wall0 is None:
                self.wall0, self.t_wall0 = time.perf_counter(), self.t
            ahead = (self.t - self.t_wall0) / self.speed - (time.perf_counter() - self.wall0)
            if ahead > 0:
                time.sleep(ahead)

    def end_saturation(self, pc: int, line: int) -> None:
        """End the stretch of saturated ticks, if any: one of SATURATION_EVENT_S or more is an event (at its start)."""
        since = self._saturated_since_s
        if since is not None and self.t - since >= SATURATION_EVENT_S - 1e-9:
            self.ex.recorder.event(since, "saturation", pc, line, f"motor torques at their limits for {(self.t - since) * 1e3:.0f} ms")
        self._saturated_since_s = None

    def _measure(self, result: O.SegmentResult) -> None:
        result.max_force_N = max(result.max_force_N, math.hypot(*self.sensed.wrench_world[:3]))
        if len(self.loop.clearance_m):
            result.min_clearance_mm = min(result.min_clearance_mm, float(np.min(self.loop.clearance_m)) * 1e3)
        result.max_error_mm = max(result.max_error_mm, self.position_error_m() * 1e3)

    def position_error_m(self) -> float:
        """The position error on the position-controlled axes: |Omega C^T (x_d - x)| [m].

        Omega is the selection in the compliance frame C (1 position, 0 force,
        blending in between; Khatib 1987, section 9): a force axis's position
        error is what the force control lets go, not an error.
        """
        c = self.compliance_frame_rotation()
        e_frame = c.T @ self.out[K.O_ERR : K.O_ERR + 3]
        return float(np.linalg.norm(self.out[K.O_SEL : K.O_SEL + 3] * e_frame))

    def _stiff_axes(self, compliance: Compliance, crow: np.ndarray) -> np.ndarray:
        """Which compliance-frame axes must settle: position-controlled with a stiffness."""
        position = ~np.array(compliance.force_axes)
        return position & (crow[K.C_KP : K.C_KP + 6] > 0.0)

    def _axis_errors(self, stiff: np.ndarray) -> tuple[float, float]:
        """The largest position [m] and rotation [rad] errors along the stiff axes of the compliance frame."""
        c = self.compliance_frame_rotation()
        e = self.out[K.O_ERR : K.O_ERR + 6]
        e_frame = np.concatenate([c.T @ e[:3], c.T @ e[3:]])
        e_frame = np.where(stiff, np.abs(e_frame), 0.0)
        return float(np.max(e_frame[:3])), float(np.max(e_frame[3:]))

    def compliance_frame_rotation(self) -> np.ndarray:
        """R_world_frame of the running segment's compliance frame."""
        c = self._current
        return self.sensed.rotation @ c.frame.rotation if c.attached_to_tool else c.frame.rotation

    def _penetration(self) -> str | None:
        """A contact deeper than the fault depth, in words (checked every PENETRATION_CHECK_TICKS ticks)."""
        self._ticks_since_contact_check += 1
        if self._ticks_since_contact_check < PENETRATION_CHECK_TICKS:
            return None
        self._ticks_since_contact_check = 0
        deepest = self.plant.deepest_contact()
        if deepest is not None and deepest[2] < -PENETRATION_FAULT_M:
            a, b, dist = deepest
            if a.startswith("obj_"):  # the arm's part first
                a, b = b, a
            return (f"{self._part(a)} went {-dist * 1e3:.0f} mm into {self._part(b)} (t = {self.t:.3f} s): "
                    "the simulation cannot be trusted")
        return None

    def _part(self, geom: str) -> str:
        """A geom of the plant (`tool_0`, `link3_1`, `obj_table_0`: a part's name and number) in the program's words."""
        name = geom.rsplit("_", 1)[0]
        if name in ("tool", "base"):
            return f"the {name}"
        if name.startswith("obj_"):
            name = name[len("obj_"):]
            return f"{'fixture' if name in {f.name for f in self.ex.plan.fixtures} else 'obstacle'} '{name}'"
        return name

    def _safe_stop(self, pc: int, line: int) -> None:
        """Hold where the arm is, every axis position-controlled (no force command), for SAFE_STOP_S."""
        hold = Compliance(frame=self.compliance.frame, attached_to_tool=self.compliance.attached_to_tool, decouple_external=False)
        crow = self.controller.compliance_row(hold)
        self.state = self.controller.new_state(hold, self.state)
        self._current = hold
        row = dwell_motion(self.measured_pose()).rows[0]
        self.ex.recorder.event(self.t, "safe stop", pc, line, f"holding the pose for {SAFE_STOP_S:g} s")
        for _ in range(int(round(SAFE_STOP_S / self.period_s))):
            self._tick(pc, line, row, crow)
