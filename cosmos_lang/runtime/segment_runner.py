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
from cosmos_lang.control.osc import CREEP_RATE_RAD_S, STATIC_RATE_RAD_S
from cosmos_lang.errors import SimulationError
from cosmos_lang.geometry.pose import Pose
from cosmos_lang.lang import plan as P
from cosmos_lang.lang.joint_paths import ZONE_FRACTION
from cosmos_lang.lang.plan import SegmentKind
from cosmos_lang.runtime import outcome as O
from cosmos_lang.runtime.conditions import Sensed, observed, predicate
from cosmos_lang.runtime.outcome import SegmentOutcome
from cosmos_lang.runtime.recorder import EventKind
from cosmos_lang.runtime.segment_motion import SegmentMotion, dwell_motion, path_motion, segment_motion
from cosmos_lang.setpoints.compliance import Compliance

_add_reduce = np.add.reduce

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
SETTLE_MAX_S = 1.0  # [s] ...and longer, up to this, until the arm is still (a plant that is not its model sags at first)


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
        q = self.loop.interface.angles()
        self.state = self.controller.new_state(None)
        T = self.arm.tool_pose(q)
        self.sensed = Sensed(np.zeros(6), T[:3, 3].copy(), T[:3, :3].copy(), time_s=self.t,
                             obstacles={o.name: o for o in executor.plan.obstacles})
        self.layout = self.controller.layout
        self.out = np.zeros(self.layout.OUT_SIZE)
        self._qd_slice = slice(self.layout.O_QD, self.layout.O_QD + self.arm.dof)  # the joint rates in `out`
        self.hold = Pose.from_matrix(T)  # what a dwell holds: the last target reached, or where the arm is
        self.compliance: Compliance | None = None  # of the last segment (a selection blends out in its frame)
        self.rate_limit = RUNAWAY_FACTOR * self.controller.config.joint_velocity_limit_rad_s
        self.wall0 = None
        self._current = Compliance.position()
        self._rotation_of, self._R_frame = None, None  # compliance_frame_rotation's
        self._ticks_since_contact_check = 0
        self._saturated_since_s: float | None = None

    def start(self) -> None:
        """Hold the start configuration for SETTLE_S (longer, up to SETTLE_MAX_S, until the arm is still),
        then zero the wrist sensor (at rest, out of contact).

        At the very first instant the motors give no torque yet: the arm is released
        under gravity and the sensor feels the tool falling, not its weight at rest. On a
        plant that is not its model the arm sags a little at first and comes to rest later.
        """
        crow = self.controller.compliance_row(Compliance.position())
        row = dwell_motion(self.hold).rows[0]
        self.ex.recorder.event(self.t, EventKind.SETTLE, -1, 0, f"holding the start configuration for {SETTLE_S * 1e3:.0f} ms, zeroing the wrist sensor")
        ticks = max(1, int(round(SETTLE_S / self.period_s)))
        most = max(ticks, int(round(SETTLE_MAX_S / self.period_s)))
        for k in range(most):
            self._tick(-1, 0, row, crow)
            qd = self.out[self.layout.O_QD : self.layout.O_QD + self.arm.dof]
            if not np.all(np.isfinite(self.out)) or np.max(np.abs(qd)) > self.rate_limit:
                raise SimulationError(
                    f"the arm did not hold its start configuration (joint rates up to {np.max(np.abs(qd)):.3g} rad/s "
                    f"at t = {self.t:.3f} s): the gains are unstable at this servo rate",
                    hint="kp dt^2 and kv dt must stay well below 1: e.g. gains bandwidth 10 rad/s at 1000 Hz",
                )
            if k + 1 >= ticks and self.loop.interface.resting_rate() <= STATIC_RATE_RAD_S:
                break
        interface = self.loop.interface
        reading = interface.reading  # the sensors, as the last tick read them
        resting = interface.resting_rate()
        if resting > CREEP_RATE_RAD_S:
            raise SimulationError(
                f"the arm is still moving after holding its start configuration for {SETTLE_MAX_S:g} s "
                f"(joint rates up to {resting:.3g} rad/s): the gains may be unstable"
            )
        terms = self.controller.evaluate_parameters(reading.q_rad)
        # at rest: an encoder count's step in the rate estimate is not motion
        qd = reading.qd_rad_s if interface.exact else np.zeros_like(reading.qd_rad_s)
        self.controller.tare(terms, reading.q_rad, qd, reading.wrench, self.state)
        if self.loop.observer is not None:  # it sees an unmodelled payload only now: hold until still again
            for k in range(max(1, int(round(SETTLE_MAX_S / self.period_s)))):
                self._tick(-1, 0, row, crow)
                if k + 1 >= ticks and interface.resting_rate() <= STATIC_RATE_RAD_S:
                    break

    def _q_sensed(self):
        """The joint angles as the controller last read them (before any tick: the plant's, at rest at the start)."""
        reading = self.loop.interface.reading
        return reading.q_rad if reading is not None else self.loop.interface.angles()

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
    def run(self, pc: int, segment: P.Segment, following: tuple = ()) -> list[O.SegmentResult]:
        """`segment` on the arm, and the blended segments `following` it ((pc, segment) pairs) as one path
        with it; the result of each segment that started, in order."""
        ex, plan = self.ex, self.ex.plan
        chain = [(pc, segment), *following]
        results = [O.SegmentResult(p, s.span.line, plan.statement_text(s.span), s.kind, SegmentOutcome.REACHED, start_s=self.t)
                   for p, s in chain]
        start = self.measured_pose()
        compliance = self._compliance(segment)
        if following or segment.kind is SegmentKind.PATH:
            # a path starts where the setpoint is (the last target reached, else where the arm is), so the
            # curve is the one programmed and the setpoint does not jump by the last motion's settling error
            start = self.hold
        try:
            if following:
                motion = path_motion([s for _, s in chain], start, self.sensed.captured, self.period_s)
            else:
                motion = segment_motion(segment, self.arm, start, self._q_sensed(), self.hold, self.sensed.captured, self.period_s)
        except SimulationError as error:  # a path that cannot be built from where the arm is
            result = results[0]
            result.outcome, result.detail, result.end_s = SegmentOutcome.FAULT, error.message, self.t
            ex.recorder.event(self.t, EventKind.END, pc, segment.span.line, f"{result.outcome}: {result.detail}", outcome=result.outcome)
            return [result]
        crow = self.controller.compliance_row(compliance)
        self.state = self.controller.new_state(compliance, self.state)
        self._current = compliance
        guards = [(predicate(g.condition), g) for g in segment.guards]
        stiff = self._stiff_axes(compliance, crow)
        leg, leg_start_s, brake, elapsed = 0, 0.0, None, 0.0
        result, (pc, segment) = results[0], chain[0]
        stops, timeout = self._begin(pc, segment, result)
        k, previous = 0, self.sensed.position_m.copy()
        along = PathMeasure.of(motion, start, self.period_s) if motion.kind in (SegmentKind.LINE, SegmentKind.PATH) else None
        try:
            while True:
                row = motion.row(k)
                self._tick(pc, segment.span.line, row, crow)
                k += 1
                elapsed = k * self.period_s
                if leg < len(chain) - 1 and elapsed >= motion.leg_ends_s[leg]:  # the path passes into the next segment's part
                    result.end_s = self.t
                    self._end(pc, segment, result)
                    leg, leg_start_s = leg + 1, elapsed
                    result, (pc, segment) = results[leg], chain[leg]
                    result.start_s = self.t
                    stops, timeout = self._begin(pc, segment, result)
                self._measure(result)
                speed = math.hypot(*(self.sensed.position_m - previous).tolist()) / self.period_s
                previous = self.sensed.position_m  # (each tick's reading is a new array)
                if along is not None:
                    along.tick(result, row, self.sensed.position_m, speed, k)
                ended = self._checks(pc, segment, motion, result, stops, guards, timeout, elapsed, stiff, speed, elapsed - leg_start_s)
                if ended:
                    break
            brake = motion.stop_from(elapsed) if result.outcome in (SegmentOutcome.STOPPED, SegmentOutcome.GUARD) else None
            if brake is not None and result.outcome == SegmentOutcome.STOPPED:
                self._brake(pc, segment.span.line, brake, result, crow, guards)
        except KeyboardInterrupt as stop:  # str(stop) names a signal other than SIGINT (cli/interrupts.py)
            result.outcome, result.detail = SegmentOutcome.INTERRUPTED, str(stop) or "Ctrl-C"
        except SimulationError as error:
            result.outcome, result.detail = SegmentOutcome.FAULT, error.message
        result.end_s = self.t
        self.compliance = compliance
        self.hold = motion.target if result.outcome == SegmentOutcome.REACHED and motion.target is not None else self.measured_pose()
        if result.outcome == SegmentOutcome.GUARD:
            self._safe_stop(pc, segment.span.line, brake, result)
        self._end(pc, segment, result)
        return results[: leg + 1]

    def _begin(self, pc: int, segment: P.Segment, result: O.SegmentResult):
        """A segment starts (alone or as its part of a chain): its event, its flags cleared, its stops and timeout."""
        self.ex.recorder.event(self.t, EventKind.START, pc, segment.span.line, f"{segment.kind}: {result.statement}")
        for label in segment.labels:
            self.sensed.flags[label] = False
        stops = [(predicate(s.condition), s) for s in segment.stops]
        return stops, segment.timeout_s if segment.timeout_s is not None else np.inf

    def _end(self, pc: int, segment: P.Segment, result: O.SegmentResult) -> None:
        self.ex.recorder.event(self.t, EventKind.END, pc, segment.span.line,
                               f"{result.outcome}{': ' + result.detail if result.detail else ''}", outcome=result.outcome, label=result.label)

    def _brake(self, pc: int, line: int, brake, result: O.SegmentResult, crow: np.ndarray, guards=()) -> None:
        """A stopped motion's setpoint decelerates to rest along its path within its limits (faults and guards watched)."""
        result.stop_distance_mm = brake.distance_m * 1e3
        result.detail += f"; braked to rest in {brake.distance_m * 1e3:.1f} mm"
        self.ex.recorder.event(self.t, EventKind.BRAKE, pc, line, f"braking to rest in {brake.duration_s * 1e3:.0f} ms, "
                               f"{brake.distance_m * 1e3:.1f} mm along the path")
        for row in brake.rows:
            self._tick(pc, line, row, crow)
            self._measure(result)
            if self._fault(result) or self._guard_fails(result, guards):
                return

    def _fault(self, result: O.SegmentResult) -> bool:
        """A fault at this tick (a diverged or runaway state, saturation too long, deep contact): fills in `result`."""
        out = self.out
        qd = out[self._qd_slice]
        # (a sum is finite when every term is, short of an overflow, which the exact test below then confirms;
        # np.add.reduce is ndarray.sum without its Python wrapper)
        if not math.isfinite(_add_reduce(out)) and not np.all(np.isfinite(out)):
            result.outcome, result.detail = SegmentOutcome.FAULT, f"the state is not finite at t = {self.t:.3f} s (the simulation diverged)"
            return True
        if max(map(abs, qd.tolist())) > self.rate_limit:  # (|qd|'s largest: exact, without two numpy calls on n numbers)
            j = int(np.argmax(np.abs(qd)))
            result.outcome = SegmentOutcome.FAULT
            result.detail = f"runaway: joint {j + 1} at {qd[j]:.1f} rad/s, beyond {self.rate_limit:g} rad/s (t = {self.t:.3f} s)"
            return True
        # (1e-9: the clock is a sum of periods, so 1000 ticks of 1 ms may come to 0.999999... s)
        if self._saturated_since_s is not None and self.t - self._saturated_since_s >= SATURATION_FAULT_S - 1e-9:
            result.outcome = SegmentOutcome.FAULT
            result.detail = (
                f"the motor torques stayed at their limits for {SATURATION_FAULT_S:g} s (from t = {self._saturated_since_s:.2f} s): "
                "the gains are too high for the servo rate, or the task asks more than the motors can give"
            )
            return True
        penetration = self._penetration()
        if penetration is not None:
            result.outcome, result.detail = SegmentOutcome.FAULT, penetration
            return True
        return False

    def _guard_fails(self, result: O.SegmentResult, guards) -> bool:
        for holds, guard in guards:
            if not holds(self.sensed):
                text = self.ex.plan.statement_text(guard.span)
                result.outcome = SegmentOutcome.GUARD
                result.detail = f"guard at line {guard.span.line} ({text}) did not hold: {observed(guard.condition, self.sensed)}"
                return True
        return False

    def _checks(self, pc, segment, motion: SegmentMotion, result, stops, guards, timeout, elapsed, stiff, speed, since_s=None) -> bool:
        """Whether the segment ends at this tick; fills in `result` when it does (`since_s`: since its part of a chain began)."""
        since_s = elapsed if since_s is None else since_s
        s = self.sensed
        if self._fault(result) or self._guard_fails(result, guards):
            return True
        for fired, stop in stops:
            if fired(s):
                result.outcome, result.label = SegmentOutcome.STOPPED, stop.label
                result.detail = f"until {'`' + stop.label + '`' if stop.label else 'condition'} ({observed(stop.condition, s)})"
                if stop.label:
                    s.flags[stop.label] = True
                self.ex.recorder.event(self.t, EventKind.CONDITION, pc, segment.span.line, result.detail, label=stop.label)
                return True
        if since_s >= timeout - 1e-9:
            if segment.timeout_is_end:
                result.outcome = SegmentOutcome.REACHED
                return True
            result.outcome, result.label = SegmentOutcome.TIMEOUT, segment.timeout_label
            result.detail = f"after {timeout:g} s" + ("" if segment.timeout_label else " (not handled: no `as` label)")
            if segment.timeout_label:
                s.flags[segment.timeout_label] = True
            return True
        if self.t >= self.duration_limit_s - 1e-9:
            result.outcome, result.detail = SegmentOutcome.FAULT, f"the run reached its duration limit of {self.duration_limit_s:g} s"
            return True
        if motion.kind is SegmentKind.DWELL or elapsed < min(motion.trajectory_s, motion.limit_s):
            return False  # (the errors are computed only once they can end the segment)
        error = self._axis_errors(stiff)
        settled = error[0] < POSITION_TOLERANCE_M and error[1] < ROTATION_TOLERANCE_RAD and speed < SPEED_TOLERANCE_M_S
        if elapsed >= motion.trajectory_s and settled:
            return True
        if elapsed >= motion.limit_s:
            result.outcome = SegmentOutcome.NOT_REACHED
            result.detail = f"{error[0] * 1e3:.1f} mm and {np.degrees(error[1]):.1f} deg from the target after {elapsed:.1f} s"
            # why, if a joint is held at a limit: the measured joint angles, as the controller has them
            margin = ZONE_FRACTION * self.controller.config.joint_limit_zone_rad
            result.detail += joint_limit_note(self.out[self.layout.O_Q : self.layout.O_Q + self.arm.dof], self.arm.q_min, self.arm.q_max, margin)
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
            self.ex.recorder.event(since, EventKind.SATURATION, pc, line, f"motor torques at their limits for {(self.t - since) * 1e3:.0f} ms")
        self._saturated_since_s = None

    def _measure(self, result: O.SegmentResult) -> None:
        result.max_force_N = max(result.max_force_N, math.hypot(*self.sensed.wrench_world[:3].tolist()))
        if len(self.loop.clearance_m):
            result.min_clearance_mm = min(result.min_clearance_mm, float(np.min(self.loop.clearance_m)) * 1e3)
        result.max_error_mm = max(result.max_error_mm, self.position_error_m() * 1e3)

    def position_error_m(self) -> float:
        """The position error on the position-controlled axes: |Omega C^T (x_d - x)| [m].

        Omega is the selection in the compliance frame C (1 position, 0 force,
        blending in between; Khatib 1987, section 9): a force axis's position
        error is what the force control lets go, not an error.
        """
        # in plain Python on three numbers (numpy's calls cost more than the arithmetic, every tick); the same as
        # |sel * (C^T e)| in numpy to rounding (tests/runtime/test_program_measures.py)
        (c00, c01, c02), (c10, c11, c12), (c20, c21, c22) = self.compliance_frame_rotation().tolist()
        e0, e1, e2 = self.out[K.O_ERR : K.O_ERR + 3].tolist()
        s0, s1, s2 = self.out[K.O_SEL : K.O_SEL + 3].tolist()
        f0 = s0 * (c00 * e0 + c10 * e1 + c20 * e2)
        f1 = s1 * (c01 * e0 + c11 * e1 + c21 * e2)
        f2 = s2 * (c02 * e0 + c12 * e1 + c22 * e2)
        return math.sqrt(f0 * f0 + f1 * f1 + f2 * f2)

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
        """R_world_frame of the running segment's compliance frame (not to be written to)."""
        c = self._current
        if c is not self._rotation_of:  # the frame's own rotation, once per compliance
            self._rotation_of, self._R_frame = c, c.frame.rotation
        return self.sensed.rotation @ self._R_frame if c.attached_to_tool else self._R_frame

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

    def _safe_stop(self, pc: int, line: int, brake=None, result: O.SegmentResult | None = None) -> None:
        """A tripped guard: every axis position-controlled (no force command), the setpoint braked to rest
        along its path if it was moving (`brake`), then the pose held for SAFE_STOP_S."""
        hold = Compliance(frame=self.compliance.frame, attached_to_tool=self.compliance.attached_to_tool, decouple_external=False)
        crow = self.controller.compliance_row(hold)
        self.state = self.controller.new_state(hold, self.state)
        self._current = hold
        if brake is not None and result is not None:
            self._brake(pc, line, brake, result, crow)
        # then hold where the arm is: on a contact that tripped the guard, not where the braked setpoint went on to
        row = dwell_motion(self.measured_pose()).rows[0]
        self.ex.recorder.event(self.t, EventKind.SAFE_STOP, pc, line, f"holding the pose for {SAFE_STOP_S:g} s")
        for _ in range(int(round(SAFE_STOP_S / self.period_s))):
            self._tick(pc, line, row, crow)


PATH_END_M = 0.010  # the lowest speed along a path is taken this far from its ends (where it speeds up and stops)
DEVIATION_EVERY = 5  # ticks between two measurements of the deviation from the path
SAMPLE_M = 2e-4  # [m] the chords a curved path is measured against
DEVIATION_WINDOW_M = 0.02  # [m] the part of the path around the setpoint searched for the nearest point


class PathMeasure:
    """For a motion along a path: how far its setpoint went, the tool point's deviation from it, the lowest speed."""

    def __init__(self, length_m: float, distance_to_path, period_s: float):
        self.length_m, self.distance_to_path, self.period_s = length_m, distance_to_path, period_s
        self.travelled_m = 0.0  # along the whole path (a chain's too), by the setpoint

    @classmethod
    def of(cls, motion: SegmentMotion, start: Pose, period_s: float) -> PathMeasure:
        if motion.path is None:  # a line: the segment from start to target
            a, b = start.position_m, motion.target.position_m
            return cls(math.dist(a, b), lambda p, s: _to_segment(a, b, p.tolist()), period_s)
        length_m = motion.path.length_m
        # the path as a polyline of chords at most SAMPLE_M long (on a 40 mm radius the chord is 0.8 um off the arc)
        n = max(2, int(math.ceil(length_m / SAMPLE_M)) + 1)
        points = motion.path.path.geometry(np.linspace(0.0, length_m, n)).position
        window = int(math.ceil(DEVIATION_WINDOW_M / (length_m / (n - 1))))

        def near_setpoint(p, s_m: float) -> float:  # the polyline around the setpoint's arclength
            i = int(round(s_m / length_m * (n - 1))) if length_m > 0 else 0
            return _to_polyline(points[max(0, i - window): i + window + 2], p)

        return cls(length_m, near_setpoint, period_s)

    def tick(self, result: O.SegmentResult, row: np.ndarray, position_m: np.ndarray, speed_m_s: float, k: int) -> None:
        v = row[K.R_V : K.R_V + K.SPACE]
        step_m = math.sqrt(v.dot(v)) * self.period_s  # |v| dt (np.linalg.norm's sum, without its overhead)
        self.travelled_m += step_m
        result.path_length_mm = (result.path_length_mm or 0.0) + step_m * 1e3
        if k % DEVIATION_EVERY == 0:
            d_mm = self.distance_to_path(position_m, self.travelled_m) * 1e3
            result.max_deviation_mm = d_mm if result.max_deviation_mm is None else max(result.max_deviation_mm, d_mm)
        if PATH_END_M <= self.travelled_m <= self.length_m - PATH_END_M:
            v_mm_s = speed_m_s * 1e3
            result.min_speed_mm_s = v_mm_s if result.min_speed_mm_s is None else min(result.min_speed_mm_s, v_mm_s)


def _to_segment(a, b, p) -> float:
    """The distance from `p` to the segment from `a` to `b` (3-sequences of floats; plain Python: once in
    DEVIATION_EVERY ticks, where numpy's overhead on three numbers would be most of the tick's work)."""
    ab = [b[i] - a[i] for i in range(3)]
    ap = [p[i] - a[i] for i in range(3)]
    span2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2]
    u = min(1.0, max(0.0, (ap[0] * ab[0] + ap[1] * ab[1] + ap[2] * ab[2]) / span2)) if span2 > 0.0 else 0.0
    return math.dist(p, [a[i] + u * ab[i] for i in range(3)])


def _to_polyline(points: np.ndarray, p: np.ndarray) -> float:
    """The distance from `p` to the polyline through `points` (n >= 2)."""
    a, b = points[:-1], points[1:]
    ab = b - a
    span2 = np.einsum("ij,ij->i", ab, ab)
    u = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.where(span2 > 0.0, span2, 1.0), 0.0, 1.0)
    return float(np.min(np.linalg.norm(p - (a + u[:, None] * ab), axis=1)))
