"""Layouts of the flat float64 buffers the compiled kernels exchange.

Every buffer is a 1-D C-contiguous float64 array; matrices are row-major.
Offsets are named here once; Python code builds the buffers with them and
the kernels read them.

- terms (TERMS_SIZE), from the parameter level: J_tool (6x6), J^T Lambda
  padded to 6x6, Q (6x36), g (6), N^T A (6x6), A^-1 (6x6), diag A (6),
  tool-axis basis (2x3); for the pose estimator: q, tool position (3) and
  rotation (3x3) where they were evaluated, the position Hessian (3x6x6),
  and Lambda (task rows, padded to 6x6; for the position task in world
  translation axes).
- params (PARAMS_SIZE), constant for a controller: gains, null space,
  friction model, limits, task mode, servo period, the tool's inertial data
  for weight compensation.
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
  have sensed no contact [s].
- out (OUT_SIZE), one complete log line of a tick: tau, tau before
  saturation, error, F* (task coordinates), q, qd, tool position and
  rotation, sensed wrench (compliance frame), selection weights, obstacle
  torque, sensed wrench (world axes, moment about the tool point).
"""

# terms
T_J, T_JTL, T_Q, T_G, T_NTA, T_AINV, T_ADIAG, T_BASIS = 0, 36, 72, 288, 294, 330, 366, 372
T_QC, T_PC, T_RC, T_H, T_LAM, TERMS_SIZE = 378, 384, 387, 396, 504, 540

# params
P_KP, P_KV, P_KPKV, P_KVNULL, P_KPPOST, P_QPOST = 0, 6, 12, 18, 19, 20
P_B, P_TC, P_VS, P_H, P_TAULIM, P_QDLIM, P_QDDAMP, P_FRICTION, P_TASK = 26, 32, 38, 39, 40, 46, 47, 48, 49
P_DT, P_TOOLMASS, P_TOOLCOM, P_RTF, P_PTF, P_GRAVITY, P_VLIMGAIN, P_DECOUPLE, PARAMS_SIZE = 50, 51, 52, 55, 64, 67, 70, 71, 72

# row
R_P, R_R, R_V, R_A, R_KIND, R_VMAX, R_WMAX, ROW_SIZE = 0, 3, 12, 18, 24, 25, 26, 27
KIND_TRACK, KIND_ATTRACT = 0, 1

# compliance
C_P, C_R, C_ATTACHED, C_SEL, C_KP, C_KV, C_DEV, C_FD, C_VLIM = 0, 3, 12, 13, 19, 25, 31, 37, 43
C_FKP, C_FKI, C_FKV, C_FLIM, C_TSW, C_DECOUPLE, COMPLIANCE_SIZE = 49, 50, 51, 52, 53, 54, 55

# state
S_SEL, S_INT, S_OFF, S_BIAS, S_FD, S_FREE, STATE_SIZE = 0, 6, 12, 18, 24, 30, 31

# out
O_TAU, O_RAW, O_ERR, O_F, O_Q, O_QD, O_POS, O_ROT = 0, 6, 12, 18, 24, 30, 36, 39
O_WRENCH, O_SEL, O_OBST, O_WRENCH_WORLD, OUT_SIZE = 48, 54, 60, 66, 72

TASK_POSE, TASK_POSITION, TASK_POSITION_AXIS = 0, 1, 2
