"""The one place where test tolerances live.

Every comparison in the suite takes its tolerance from here, so that a change of precision is a
change in one file and the closing notes can quote these numbers. (One-sided claims about the size
of an effect, such as "the foot lands more than 0.2 m ahead", stay in their test.)
"""

import numpy as np

#: engine vs Pinocchio vs MuJoCo on the same model (relative to the largest entry)
DYNAMICS_REL = 1e-9
#: absolute floor for quantities that are zero in exact arithmetic
DYNAMICS_ABS = 1e-10
#: biomech.tree's compiled RNEA / CRBA / nonlinear effects / frame placements and Jacobians vs
#: Pinocchio's (the same recursions, operations in another order: measured <= 1e-15)
TREE_REL = 1e-12
#: forward dynamics qdd vs aba: bounded by cond(M) x eps, and cond(M) reaches ~1e9 on human models
#: near gimbal lock of 3-DOF joints made of single joints and massless "virtual" links
ILL_CONDITIONED_REL = 1e-7
#: closed-chain / constrained dynamics (KKT solves are less well conditioned)
CONSTRAINED_REL = 1e-8
#: central finite differences (step ~1e-6) vs analytic derivatives
FINITE_DIFF_REL = 1e-6
#: symbolic (sympy) closed forms evaluated numerically vs code
SYMBOLIC_REL = 1e-10
#: the writing optimiser's pen path vs the prescribed letter, metres
PEN_PATH_M = 1e-4
#: QP solutions compared between two solvers
QP_ABS = 1e-8
#: meshcat stores mesh vertices as float32: absolute error (m) for points within a few metres
FLOAT32_M = 1e-6
#: central differences on the 2 ms control grid of a C2 path (first order where the jerk jumps)
GRID_DIFF_REL = 5e-2
#: a point drawn in a PNG figure is found within this many pixels of where the axes put it
#: (half a line width plus antialiasing)
FIGURE_PX = 2
#: largest RGB distance (0-255 per channel) of a drawn pixel from the colour of its line
FIGURE_RGB = 60
#: Pinocchio Data size estimate (a cubic fit in nv) vs a fresh measurement
DATA_ESTIMATE_REL = 5e-2

#: muscle curves with closed forms (Thelen 2003, De Groote 2016) vs OpenSim 4.6
MUSCLE_CURVE_REL = 1e-10
#: Millard 2012 Bézier curves vs OpenSim 4.6 (both solve x(u) = x for the Bézier parameter)
BEZIER_CURVE_REL = 1e-8
#: compliant-tendon equilibrium and fibre velocity vs OpenSim 4.6 (OpenSim's equilibrium stops
#: at a force residual of 1e-8 f_max; ours solves to machine precision)
EQUILIBRIUM_REL = 1e-8
#: activation derivatives vs OpenSim 4.6
ACTIVATION_REL = 1e-12
#: forward simulation: an isometric excitation step integrated by biomech and by OpenSim's
#: Manager (tendon force relative to its peak; activation absolute): measured 9e-8 (Thelen
#: 2003) and 1.3e-8 (Millard 2012) of the peak force
FORWARD_FORCE_REL = 1e-4
#: Arm26 replayed by biomech and by OpenSim's Manager from the same state (rtol 1e-8 against
#: accuracy 1e-9): measured 7e-8 rad, 5e-8, 1e-8 m over 0.17 s (the compiled integrator at
#: rtol 1e-9: 6e-9 rad, 8.8e-8, 2.2e-9 m)
FORWARD_Q_RAD = 1e-6
FORWARD_ACTIVATION = 1e-6
FORWARD_FIBER_M = 1e-7
#: the implicit methods' Jacobian (forward differences per muscle, step 1e-7) vs central
#: differences of the whole chain, relative to each row's largest entry
FORWARD_JACOBIAN_REL = 1e-4
#: the same with all of Arm26's wraps over 0.3 s at rtol 1e-7: measured 3.1e-7 rad, 7.6e-7
#: (activation), 2.4e-8 m (LSODA); the compiled integrator at its default rtol 1e-8: 9.8e-7
#: rad, 1.9e-6, 2.1e-8 m
FORWARD_REPLAY_Q_RAD = 1e-5
FORWARD_REPLAY_ACTIVATION = 5e-6
#: Arm26 replaying CMC's excitations open loop vs CMC's own (closed-loop) states, over
#: 0.03-0.33 s: activations (they follow the excitations; measured 0.0086 over the whole
#: run), coordinates (the replay drifts: measured 0.27 rad at 0.33 s, OpenSim's Manager the
#: same) and fibre lengths (measured 6.1e-3 m)
CMC_ACTIVATION = 0.01
CMC_REPLAY_Q_RAD = 0.4
CMC_REPLAY_FIBER_M = 0.01


# -- recordings (biomech.io) and the inverse dynamics of a trial (biomech.id) ---------------------
#: a number read from text by biomech vs by OpenSim's readers (both parse the same digits)
READ_REL = 1e-15
#: C3D marker positions, ezc3d vs the `c3d` package (float32 points times POINT:SCALE), m
C3D_MARKER_M = 1e-6
#: force-plate force, moment and centre of pressure recomputed from the raw analogs (float64)
FORCEPLATE_REL = 1e-9
#: centre of pressure recomputed from the `c3d` package's analogs (float32 values: M/Fz near the
#: 20 N threshold amplifies their rounding to ~1e-8 m), m
COP_M = 1e-6
#: biomech's padding, resampling and Butterworth filter vs OpenSim's Storage::pad and lowpassIIR
#: on the same samples (the same operations in a different order of rounding)
FILTER_REL = 1e-12
#: q, q_dot, q_ddot from biomech's natural quintic spline vs OpenSim's GCVSpline(5) (measured
#: 5e-14 on the walk's accelerations)
SPLINE_REL = 1e-10
#: inverse dynamics of a trial vs OpenSim's InverseDynamicsSolver on the same q, u, u_dot and
#: ground reactions (measured 2e-14)
ID_SOLVER_REL = 1e-9
#: OpenSim's shipped Arm26 ID outputs are printed with 8 decimals: half a unit of the last one
#: (N m) plus the float rounding
PRINTED_8_DECIMALS = 5.1e-9
#: the shipped subject01_walk_ID.sto vs OpenSim 4.6's own InverseDynamicsTool on the same files:
#: 1.0e-4 N m (an older OpenSim wrote it); biomech equals 4.6 to ID_SOLVER_REL
SHIPPED_WALK_ID = 2e-4
#: generalized forces of a sampled smooth motion (200 Hz, 1 Hz harmonics) from the quintic
#: spline's derivatives vs those from the exact q_dot, q_ddot: the spline's error on q_ddot
#: (O(h^4) inside, larger at the natural ends, which are left out)
SPLINE_ID_REL = 1e-5
#: IK coordinates vs OpenSim's InverseKinematicsSolver (accuracy 1e-9) on the same markers and
#: weights: the cost is flat along some directions (measured 6.7e-6 rad by the batched solver),
#: rad or m
IK_Q = 1e-5
#: IK per-frame RMS marker error vs OpenSim's at its solution (measured 4e-13), m
IK_RMS_M = 1e-9
#: IK of markers placed by the model itself: the coordinates recovered, rad or m
IK_EXACT = 1e-7


def assert_close(a, b, rel=DYNAMICS_REL, what="") -> None:
    """Assert max |a-b| <= rel * max(|b|_max, tiny) with a message naming the quantity."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    assert a.shape == b.shape, f"{what}: shape {a.shape} != {b.shape}"
    scale = max(float(np.max(np.abs(b))) if b.size else 0.0, DYNAMICS_ABS / rel)
    err = float(np.max(np.abs(a - b))) if a.size else 0.0
    assert err <= rel * scale, f"{what}: max abs error {err:.3e} > {rel:.1e} x scale {scale:.3e}"


#: constraint drift of the simulated step (Baumgarte-corrected semi-implicit Euler, first order
#: in dt: 0.05 mm at the default 1 ms, 0.1 mm at the largest accepted 2 ms), m and rad
STEP_DRIFT = 2e-4
#: energy balance of the simulated step, relative to the potential-energy scale m g (1 m)
STEP_ENERGY_REL = 1e-3
#: OpenSim 4.6 vs biomech on the same .osim file: body placements and marker positions (m; the
#: rotation matrices' entries alike)
OPENSIM_POSITION_M = 1e-12
#: OpenSim 4.6 vs biomech: inverse dynamics, mass matrix, gravity (relative to the largest entry)
OPENSIM_DYNAMICS_REL = 1e-9
#: OpenSim 4.6's functions (SimmSpline, PiecewiseLinearFunction, ...) vs biomech's: value and
#: first and second derivatives (relative to max(1, |value|))
OPENSIM_FUNCTION_REL = 1e-13

# --- round-off: both sides compute the same number, in another order (eps = 2.2e-16) ----------
#: one or two roundings apart: a product, a quotient or a sum of a few terms (relative, or
#: absolute for numbers of order 1)
ULP = 1e-15
#: a closed form of a handful of operations against the code's evaluation of it (~50 eps)
FEW_ULPS = 1e-14
#: tens to hundreds of operations on numbers of order 1 (rad, m, kg, mass fractions; ~5000 eps),
#: relative or absolute: the same formula evaluated another way, or a value that is exactly zero
#: in exact arithmetic
ROUNDOFF = 1e-12
#: a float32 input converted to a Python float (float32 keeps 2^-24 = 6e-8 relative)
FLOAT32_REL = 1e-7

# --- integration and iteration ------------------------------------------------------------------
#: scipy's DOP853 as a reference solution of the activation dynamics, taken as exact
REFERENCE_ODE_RTOL = 1e-12
REFERENCE_ODE_ATOL = 1e-14
#: scipy's DOP853 replaying the writer's torques: its error stays far below RK4_VS_REFERENCE
WRITER_ODE_RTOL = 1e-11
WRITER_ODE_ATOL = 1e-13
#: the writer's own RK4 at its 2e-4 s step against the DOP853 replay, rad
RK4_VS_REFERENCE = 1e-6
#: the same for writer8 (rad): its arm is held against gravity and the open-loop dynamics of the
#: light fingers amplify the RK4 error (1.7e-5 rad measured on the "m" at its 1 ms step)
RK4_VS_REFERENCE_GRAVITY = 1e-4
#: what an ODE integration at stride.RTOL = stride.ATOL = 1e-12 carries over one stride of the
#: passive walker (about 4 time units): energy conservation, the fixed point re-simulated, the
#: heel-strike point, a real eigenvalue's imaginary part (relative, or absolute in rad and l)
INTEGRATION_REL = 1e-9
#: energy law of a period-one compass gait (heel-strike loss = m g step sin gamma), the gait
#: located by Newton on the stride map to stride.NEWTON_TOL = 1e-9
GAIT_ENERGY_REL = 1e-8
#: Richardson extrapolation beta -> 0 from beta = 1e-5, 2e-5 against Garcia's 14-digit fixed
#: point (the O(beta^2) remainder is ~1e-10; rad, rad per time unit)
RICHARDSON_ABS = 2e-9
#: the simplest walker at beta = 1e-8 (not 0) against Garcia's beta -> 0 fixed point
SIMPLEST_WALKER_REL = 1e-6
#: a value printed to 4 significant digits (Garcia's step time 3.882: half a unit in the last
#: digit is 1.3e-4 of it)
FOUR_DIGITS_REL = 2e-4
#: |eigenvalue 3| of the simplest walker: the swing-leg rate is slaved to theta-dot as beta -> 0
SLAVED_EIGENVALUE = 1e-3
#: the distance to the fixed point after 30 strides of the stable gait (rad, rad/s)
CONVERGED_ABS = 1e-6
#: a decay rate measured over 3 to 10 strides of the nonlinear stride map against the
#: linearisation's eigenvalue (the nonlinear terms and the transient bias the estimate)
EIGEN_RATE_REL = 0.1
#: spread of theta over the attractor's strides, relative to its mean: a period-one gait
PERIOD_ONE_SPREAD_REL = 1e-3

# --- derivatives by differences -----------------------------------------------------------------
#: absolute floor of FINITE_DIFF_REL for first derivatives near zero (step 1e-5)
FINITE_DIFF_ABS = 1e-8
#: a second derivative by central differences of the first (step 1e-5: truncation of order h^2
#: plus round-off of order eps / h)
FINITE_DIFF2_REL = 1e-5
FINITE_DIFF2_ABS = 1e-6
#: the slope changes by less than this across 2 h = 2e-6: no kink between the two samples of a
#: central difference
KINK_JUMP = 1e-3

# --- files --------------------------------------------------------------------------------------
#: numbers read back from a CSV written with %.10g (5e-10 relative) against a recomputation
CSV_REL = 1e-8
#: absolute floor of CSV_REL for joint torques near zero, N m
CSV_ABS = 1e-8
#: the pen reference (about 0.1 m) read back from the writer's %.10g CSV, m
CSV_M = 1e-9

# --- signals ------------------------------------------------------------------------------------
#: a Butterworth design's gain at its cut-off is 1/sqrt(2) up to the round-off of the design
FILTER_DESIGN_REL = 1e-9
#: a sinusoid at the cut-off through the forward-backward filter has amplitude 1/2, away from
#: the ends (the residual is the start-up transient)
FILTFILT_ABS = 2e-3
#: power gain within this of 1 in the pass band and below it in the stop band (a decade or more
#: from the cut-off)
BAND_POWER_ABS = 1e-3
#: a stable second-order recursion after 400 samples of a constant input: at its steady state
SETTLED_ABS = 1e-9
#: modulation depth of a rectified, low-passed noise envelope against the modulation's 0.8 (the
#: noise of 50 folded cycles)
ENVELOPE_DEPTH_ABS = 0.02

# --- motions and contacts -----------------------------------------------------------------------
#: a letter's path sampled 1 ns either side of a segment boundary where the pen is at rest:
#: position (m), velocity (m/s) and acceleration (m/s^2) agree to these
JOIN_POSITION_M = 1e-9
JOIN_VELOCITY = 1e-6
JOIN_ACCELERATION = 1e-3
#: a glyph's spline through its polyline overshoots the glyph's height by less than this
SPLINE_OVERSHOOT_REL = 0.03
#: method "dp" keeps the basic configuration on its smooth motion to this, rad
BASIC_ON_SMOOTH_RAD = 1e-3
#: constraint drift of the gait phases at the default 1 ms step (0.1 mm, 0.1 mrad; STEP_DRIFT is
#: the bound at the largest accepted 2 ms)
PHASE_DRIFT = 1e-4
#: a contact event is detected within one 1 ms step of touching: penetration below this, m
CONTACT_DEPTH_M = 1e-3
#: the swing foot lands at the height it left from, m
LANDING_HEIGHT_M = 1e-3
#: the mean vertical force of a weight shift is the body weight up to the mean vertical
#: acceleration of the mass centre
WEIGHT_SHIFT_MEAN_REL = 0.05
#: the stationarity residual of the polished stance QP, relative to |H lambda|
QP_STATIONARITY_REL = 1e-6
#: dual feasibility (z >= -this) and complementarity |z (C lambda)| < QP_COMPLEMENTARITY of the
#: stance QP's inequality multipliers
QP_DUAL_ABS = 1e-9
QP_COMPLEMENTARITY = 1e-6

# --- tables and pictures ------------------------------------------------------------------------
#: de Leva's tables are typed to 4 decimals: half a unit in the last one
TABLE_ROUNDING = 5e-5
#: a pixel counts as a line's colour within this RGB distance (0-255 per channel)
PIXEL_RGB = 40
#: a drawn circle's width and height in pixels agree to this (antialiasing, odd pixel counts)
CIRCLE_ROUND_REL = 0.05
#: sampled population moments vs the survey's: standard errors allowed (a seeded sample of
#: n subjects; mean SE = SD / sqrt(n), SD and correlation SE ~ 1 / sqrt(n))
SAMPLE_SE = 4.0
#: a physical scaling law (torque linear in mass; Froude: period ~ sqrt(l)) through a QP or a
#: Newton solve, relative
SCALING_REL = 1e-6
#: a quasi-static motion's ground reaction vs the body weight, relative
QUASI_STATIC_REL = 1e-3
#: hand proportions vs a second published source (de Leva's wrist-MET3 length; OpenSim's
#: WristModel index finger): different subjects and landmark definitions, measured 3-8 %
HAND_PROPORTION_REL = 0.10
#: hand segment lengths vs MyoSuite's MyoHand (one modelled subject, joint centres placed by its
#: authors, fingertips by sites): each segment, and the RMS over the 19 segments (measured: the
#: largest 22 %, the thumb metacarpal; RMS 9 %)
MYOHAND_SEGMENT_REL = 0.25
MYOHAND_RMS_REL = 0.12
#: the index finger's joint axes vs a second model (deg): OpenSim's WristModel has the same
#: axes as ours to rounding; MyoHand's PIP axis is tilted 11.4 deg from its MCP flexion axis
#: (measured), its MCP abduction 92.6 deg from it
FINGER_AXIS_DEG = 15.0
#: the EMG low-pass at its lowest accepted cut-off (CUTOFF_MIN_FRACTION of Nyquist), forwards
#: and backwards over a constant: its gain at 0 Hz is 1 to this (2.6e-7 measured; 1e-8 of
#: Nyquist, which is refused, already gives a wrong envelope)
FILTER_DC_GAIN_ABS = 1e-6


# --- muscle paths vs OpenSim 4.6 ----------------------------------------------------------
#: muscle path lengths vs OpenSim 4.6's GeometryPath::getLength on the same .osim file (m)
PATH_LENGTH_M = 1e-9
#: muscle moment arms vs OpenSim 4.6's computeMomentArm (m, or m/m for translations)
MOMENT_ARM_M = 1e-6
#: analytic moment arms vs central differences of the path lengths (step PATH_FD_STEP): the
#: differences' truncation and rounding error, m
PATH_FD_M = 1e-7
PATH_FD_STEP = 1e-6
#: the same over a wrap surface, where OpenSim's tangent points are tangent only approximately
#: (its moment arm is the tension's pull there, not -dl/dq of its length): measured up to
#: 4e-4 m on Arm26's cylinders
PATH_FD_WRAPPED_M = 1e-3
#: generalized muscle forces through Pinocchio vs the covariant engine (relative)
MUSCLE_FORCES_REL = 1e-10
#: OpenSim's cylinder path vs the exact helix of the unrolled surface (ends out of one normal
#: plane): its apex-plane tangent points, measured 2e-7 m on a 13 cm path
WRAP_GEODESIC_M = 1e-6
#: OpenSim's ellipsoid path vs the exact shortest path (equal semi-axes, ends in a plane of
#: symmetry): its surface path is chords of 1 mm (R theta dphi^2 / 24 short) and its tangent
#: points are tangent only within its iteration's residual; measured 1.3e-6 m on 12-14 cm paths
WRAP_ELLIPSOID_SAMPLED_M = 5e-6

# --- muscles on biomech's own models (arm7, body, leg2) vs the OpenSim models they come from ---
#: moment arms of biomech's muscles vs the same muscles of Gait10dof18musc / Arm26 at matching
#: joint angles (mid-range): within this fraction or MUSCLE_SKELETON_M. The points are the
#: same published ones carried onto another skeleton: de Leva's segment lengths (the scaling
#: alone moves a moment arm by |s - 1|, up to 7 %), biomech's hinge knee at Gait10dof18musc's
#: instantaneous centre at 30 deg where its tibia slides (the centre moves by ~1 cm over
#: 0-60 deg), Arm26's humeral-head ellipsoids left out. Measured: hip and ankle <= 4 %, knee
#: <= 14 % (0.37 cm), gluteus medius <= 17 % (0.24 cm), elbow <= 11 % (0.49 cm), shoulder
#: <= 27 % (0.58 cm: the biceps' long head, without Arm26's humeral-head wrap)
MUSCLE_SKELETON_REL = 0.30
MUSCLE_SKELETON_M = 0.01
#: where the knee's instantaneous centre is found: the tibia point's speed there (m/rad),
#: central differences of Pinocchio's placements of Gait10dof18musc (step 1e-6)
KNEE_CENTRE_SPEED = 1e-7

# --- static optimisation vs OpenSim 4.6 -------------------------------------------------------
#: F_0 (rigid-tendon active force at a = 1) vs OpenSim's printed force / activation, relative:
#: both columns are printed to 8 decimals (activations ~0.01); measured 5.3e-7 on the walk
SO_F0_REL = 1e-5
#: activations vs OpenSim's StaticOptimization: its IPOPT stops at a 1e-4 convergence criterion,
#: leaving its objective 1e-7 to 1e-4 above the exact minimum, and along the objective's flat
#: directions the activations move by up to 5.7e-3 (measured over the whole walk)
SO_ACTIVATION_ABS = 1e-2
#: the same with p = 3, whose objective is flatter still near zero (3 a^2 da): measured 2.1e-2,
#: on a reserve control of 0.01 N m (OpenSim's objective is the higher, by 2e-8 relative)
SO_ACTIVATION_P3_ABS = 3e-2
#: OpenSim's objective sum a^p above the exact minimum: relative on the walk's window
#: (measured 4e-7 there, 1.6e-4 at worst over the whole walk), plus an absolute part where
#: the objective is small (IPOPT's 1e-4 criterion; measured 1.6e-4 on Arm26, J ~ 1e-3..1e-1)
SO_OBJECTIVE_REL = 1e-5
SO_OBJECTIVE_ABS = 1e-3
#: Arm26's activations vs the shipped output of an older OpenSim, beyond OpenSim 4.6's own
#: difference from it (0.060: the old minimum activation was 0, 4.6's is 0.01)
SO_SHIPPED_ARM26 = SO_ACTIVATION_ABS
#: OpenSim's printed activations in biomech's moment balance (N m or N): its constraints are
#: the same to the printing's rounding (8 decimals x F_0 of a few kN; measured < 5e-5)
SO_OPENSIM_BALANCE = 1e-3
#: biomech's moment balance after the polish, relative to the largest generalized force
SO_BALANCE_REL = 1e-9
#: arm7's peak isometric forces (Holzbaur et al. 2005) vs MyoArm's (the same MoBL model in
#: MuJoCo, forces retuned): the Arm26 muscles, known exactly, differ by factors 0.85-1.48;
#: all twelve measured 0.85-1.59
MYOARM_FORCE_FACTOR = 1.7

# -- the body model on a real walk (biomech.plugin_gait, Gait.c3d) ---------------------------------
#: IK of Gait.c3d on body scaled to it: the mean per-frame RMS marker error (measured 23.9 mm;
#: OpenSim's scaled Gait10dof18musc on its own walk, every marker weight 1: 35.4 mm), m
GAIT_IK_RMS_M = 0.030
#: Zeni et al. (2008)'s heel strike from the markers vs the plates' contact start (measured
#: 54 and 49 ms early; Zeni's method is a kinematic proxy), s
ZENI_HS_S = 0.06
#: Newton's law for the whole body over the interval with every contact on a plate: the RMS of
#: m a_com - (sum of plate forces + m g), relative to m g, per axis (measured 0.046, 0.038,
#: 0.072: marker noise, soft tissue and the segment tables; OpenSim's residual guideline is
#: 5 % of the largest ground reaction), dimensionless
NEWTON_RESIDUAL_REL = 0.10
#: correlation over the gait cycle with OpenSim's Gait10dof18musc walk (another subject and
#: model): the ankle (measured 0.88) and the knee (0.67); the hip is not claimed (0.32: see
#: docs/recordings.md)
GAIT_ANKLE_R = 0.8
GAIT_KNEE_R = 0.5
#: stance moments vs the ground reaction's moment about the joint centres found from the markers
#: alone (quasi-static: the segments' weight and inertia left out): correlation of the ankle and
#: knee (measured 1.000, 0.998) and of the hip (0.79: the leg's weight and inertia, the impact),
#: and the RMS difference of the ankle and knee (measured 0.046, 0.082 N m/kg)
GRF_LEVER_R = 0.99
GRF_LEVER_R_HIP = 0.7
GRF_LEVER_RMS = 0.12
#: the compiled forward chain's derivative vs the Python chain's (the same kernels; Cholesky
#: against the inverse mass matrix), relative to each block's largest entry
COMPILED_CHAIN_REL = 1e-12
#: the compiled Dormand-Prince 5(4) vs SciPy's RK45 on one control interval (the same steps:
#: the states agree to rounding accumulated over the steps)
COMPILED_RK45_REL = 1e-10
#: the ARK3(2)4L[2]SA tableau's order conditions (rational coefficients in double precision)
IMEX_TABLEAU = 1e-14
#: the implicit fibre stage: residual of Z = base + h gamma v_M(Z), relative to the fibre's
#: Newton stopping step (a fraction of its error tolerance; quadratic convergence leaves less)
IMEX_STAGE_RESIDUAL = 1.0
#: the "imex" integrator at its default rtol (1e-5) on the Arm26 replay with all its wraps
#: against OpenSim's Manager at accuracy 1e-9 over CMC's first 0.33 s (measured: 2.5e-6 rad,
#: activations 2.5e-5, fibre lengths 1.3e-6 m)
IMEX_REPLAY_Q_RAD = 1e-5
IMEX_REPLAY_ACTIVATION = 1e-4
IMEX_REPLAY_FIBER_M = 1e-5
