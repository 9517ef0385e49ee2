"""Layouts of the flat float64 buffers the compiled kernels exchange.

Every buffer is a 1-D C-contiguous float64 array; matrices are row-major.
The blocks are placed by `buffer_layout.Layout` from the named sizes below,
so a size changes in one place (the arm's joint count, issue 15: N_JOINTS);
Python code builds the buffers with the offsets and the kernels read them.

- terms (TERMS_SIZE), from the parameter level: J_tool (6 x n), J^T Lambda
  (n x m, padded to n x 6), Q (n x n^2), g (n), N^T A (n x n), A^-1 (n x n),
  diag A (n), tool-axis basis (2x3); for the pose estimator: q, tool position
  (3) and rotation (3x3) where they were evaluated, the position Hessian
  (3 x n x n), and Lambda (task rows, padded to 6x6; for the position task in
  world translation axes).
- params (PARAMS_SIZE), constant for a controller: gains, null space,
  friction model (with the Coulomb term's slew per tick), limits, task mode, servo period, the tool's inertial data
  for weight compensation, the force axes' velocity-limit gain and the coefficient of the low-pass their limits
  watch the velocity through.
- row (ROW_SIZE), the motion setpoint of one tick: x_d (3), R_d (3x3),
  [v_d; w_d] (6), [a_d; alpha_d] (6), kind (track or attract), v_max, w_max.
- compliance (COMPLIANCE_SIZE), constant within a segment: the compliance
  frame (position, rotation, attached-to-tool flag), per axis the target
  selection (1 position, 0 force), stiffness, damping, maximum deviation,
  desired wrench and velocity limit; the force-loop gains; the switch time;
  whether sensed external forces are decoupled on the position axes.
- state (STATE_SIZE), owned by the runtime, updated by the servo: per axis
  the selection blend, the force integrator, the setpoint offset and the
  desired wrench in effect (it fades with the blend when an axis returns to
  position control); the sensor bias (sensor frame); how long the force axes
  have sensed no contact [s]; per joint the Coulomb compensation in effect
  and the last tick's torque before friction compensation (the Coulomb term's
  change per tick is limited by both) [N m]; per axis how long a force axis has
  been pushing against something (sensing at least 1 N in the sense of its
  desired wrench), net of the ticks it has not [s]; per axis the low-passed
  velocity the force axes' limits watch (frame axes).
- out (OUT_SIZE), one complete log line of a tick: tau, tau before
  saturation, error, F* (task coordinates), q, qd, tool position and
  rotation, sensed wrench (compliance frame), selection weights, obstacle
  torque, sensed wrench (world axes, moment about the tool point).

The runtime relies on three orders (tests/control/test_kernel_layout.py):
tau first in out, the wrench in world axes last in it, a_d right after v_d.
"""

from cosmos_lang.control.buffer_layout import Layout

SPACE = 3  # a point or a direction in the world
TWIST = 2 * SPACE  # [linear; angular]: a twist, a wrench, a pose error; the axes of a compliance frame
N_JOINTS = 6  # n, the arm's joints (the PUMA 560)
TASK = TWIST  # m of the largest task, the pose; the position (3) and position_axis (5) tasks use the first m
AXIS_ROWS = 2  # position_axis: the two rotations normal to the tool axis

TERMS = Layout("terms")
T_J = TERMS.add("J_tool", TWIST, N_JOINTS)
T_JTL = TERMS.add("JT_Lambda", N_JOINTS, TASK)
T_Q = TERMS.add("Q", N_JOINTS, N_JOINTS * N_JOINTS)
T_G = TERMS.add("g", N_JOINTS)
T_NTA = TERMS.add("NT_A", N_JOINTS, N_JOINTS)
T_AINV = TERMS.add("A_inv", N_JOINTS, N_JOINTS)
T_ADIAG = TERMS.add("A_diag", N_JOINTS)
T_BASIS = TERMS.add("axis_basis", AXIS_ROWS, SPACE)
T_QC = TERMS.add("q_c", N_JOINTS)
T_PC = TERMS.add("p_c", SPACE)
T_RC = TERMS.add("R_c", SPACE, SPACE)
T_H = TERMS.add("position_hessian", SPACE, N_JOINTS, N_JOINTS)
T_LAM = TERMS.add("Lambda", TASK, TASK)
TERMS_SIZE = TERMS.size

PARAMS = Layout("params")
P_KP = PARAMS.add("kp", TASK)
P_KV = PARAMS.add("kv", TASK)
P_KPKV = PARAMS.add("kp_over_kv", TASK)
P_KVNULL = PARAMS.add("kv_null")
P_KPPOST = PARAMS.add("kp_posture")
P_QPOST = PARAMS.add("q_posture", N_JOINTS)
P_B = PARAMS.add("viscous", N_JOINTS)
P_TC = PARAMS.add("coulomb", N_JOINTS)
P_VS = PARAMS.add("coulomb_smoothing")
P_H = PARAMS.add("coulomb_horizon")
P_SLEW = PARAMS.add("coulomb_slew", N_JOINTS)  # [N m per tick]
P_TAULIM = PARAMS.add("torque_limit", N_JOINTS)
P_QDLIM = PARAMS.add("joint_rate_limit")
P_QDDAMP = PARAMS.add("joint_rate_damping")
P_FRICTION = PARAMS.add("friction_compensation")
P_TASK = PARAMS.add("task")
P_DT = PARAMS.add("dt")
P_TOOLMASS = PARAMS.add("tool_mass")
P_TOOLCOM = PARAMS.add("tool_com_flange", SPACE)
P_RTF = PARAMS.add("R_tool_flange", SPACE, SPACE)
P_PTF = PARAMS.add("p_tool_flange", SPACE)
P_GRAVITY = PARAMS.add("gravity", SPACE)
P_VLIMGAIN = PARAMS.add("velocity_limit_gain")
P_DECOUPLE = PARAMS.add("external_force_decoupling")
P_VLIMALPHA = PARAMS.add("velocity_limit_alpha")  # the low-pass the velocity limits watch through (1: none)
PARAMS_SIZE = PARAMS.size

ROW = Layout("row")
R_P = ROW.add("x_d", SPACE)
R_R = ROW.add("R_d", SPACE, SPACE)
R_V = ROW.add("twist_d", TWIST)
R_A = ROW.add("accel_d", TWIST)
R_KIND = ROW.add("kind")
R_VMAX = ROW.add("v_max")
R_WMAX = ROW.add("w_max")
ROW_SIZE = ROW.size
KIND_TRACK, KIND_ATTRACT = 0, 1

COMPLIANCE = Layout("compliance")
C_P = COMPLIANCE.add("frame_position", SPACE)
C_R = COMPLIANCE.add("frame_rotation", SPACE, SPACE)
C_ATTACHED = COMPLIANCE.add("attached_to_tool")
C_SEL = COMPLIANCE.add("selection", TWIST)
C_KP = COMPLIANCE.add("kp", TWIST)
C_KV = COMPLIANCE.add("kv", TWIST)
C_DEV = COMPLIANCE.add("max_deviation", TWIST)
C_FD = COMPLIANCE.add("wrench_d", TWIST)
C_VLIM = COMPLIANCE.add("velocity_limit", TWIST)
C_FKP = COMPLIANCE.add("force_kp")
C_FKI = COMPLIANCE.add("force_ki")
C_FKV = COMPLIANCE.add("force_kv")
C_FLIM = COMPLIANCE.add("pi_limit")
C_TSW = COMPLIANCE.add("switch_time")
C_DECOUPLE = COMPLIANCE.add("decouple_external")
COMPLIANCE_SIZE = COMPLIANCE.size

STATE = Layout("state")
S_SEL = STATE.add("selection_blend", TWIST)
S_INT = STATE.add("force_integral", TWIST)
S_OFF = STATE.add("setpoint_offset", TWIST)
S_BIAS = STATE.add("sensor_bias", TWIST)
S_FD = STATE.add("wrench_d_in_effect", TWIST)
S_FREE = STATE.add("free_for_s")
S_TC = STATE.add("coulomb_in_effect", N_JOINTS)  # [N m]
S_TAUPREV = STATE.add("tau_before_friction", N_JOINTS)  # [N m], the last tick's
S_CONTACT = STATE.add("in_contact_for_s", TWIST)  # [s] per axis: a force axis pushing against something, net time
S_VLIM = STATE.add("limit_velocity", TWIST)  # [m/s, rad/s] frame axes: the velocity the limits watch (low-passed)
STATE_SIZE = STATE.size

OUT = Layout("out")
O_TAU = OUT.add("tau", N_JOINTS)
O_RAW = OUT.add("tau_unsaturated", N_JOINTS)
O_ERR = OUT.add("error", TWIST)
O_F = OUT.add("F_star", TASK)
O_Q = OUT.add("q", N_JOINTS)
O_QD = OUT.add("qd", N_JOINTS)
O_POS = OUT.add("position", SPACE)
O_ROT = OUT.add("rotation", SPACE, SPACE)
O_WRENCH = OUT.add("wrench_frame", TWIST)
O_SEL = OUT.add("selection", TWIST)
O_OBST = OUT.add("obstacle_torque", N_JOINTS)
O_WRENCH_WORLD = OUT.add("wrench_world", TWIST)
OUT_SIZE = OUT.size

TASK_POSE, TASK_POSITION, TASK_POSITION_AXIS = 0, 1, 2
