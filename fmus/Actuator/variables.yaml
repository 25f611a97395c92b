# The single variable spec of Actuator.fmu: fmugen.py turns it into modelDescription.xml and model_vars.h.
# Drivetrain of the powered knee of seed 001 (section 2.2.3): brushless motor (maxon EC-4pole 30 class) on a
# PWM amplifier (maxon DEC Module 50/5 class), gearbox + timing pulley 1:22.4, 15 mm-lead ball screw, and a
# lever at the knee (slider-crank). The transmission is rigid: the knee motion is an input from Leg.fmu, the
# rotor inertia is declared to Leg as J_reflected, and the only continuous state is the motor current.
# Sign convention: knee angle + = flexion, torque + = flexion direction on the shank; motor speed + and nut
# travel + (screw lengthening) both correspond to knee flexion. SI units throughout.
#
# Motor datasheet = maxon catalogue, March 2021 edition, p. 261, "EC-4pole 30, 30 mm, brushless, 200 W, High
# Power", 36 V winding, part 305014 (line numbers of the datasheet in brackets). Seed 001 names part 309757
# of the same frame; its winding table could not be retrieved, so the 36 V winding of the 200 W frame is
# used (assumption; the 24 V winding 305013 has the same 16 700 rpm no-load speed at its nominal voltage,
# so the speed limit of section 4.2 does not depend on this choice).
model:
  name: Actuator
  description: >-
    BLDC motor + PWM amplifier with current limit + gearbox/pulley + ball screw + knee lever (slider-crank)
    of the seed-001 powered prosthesis. Rigid transmission: takes knee.phi/w/a from Leg, integrates the motor
    current, returns the knee torque and declares the reflected rotor inertia J_rotor N(theta)^2.
  version: 0.1.0
  h_max: 4.0e-5
  default_experiment: {step_size: 0.001, stop_time: 5.0}

variables:
  # ---- amplifier
  - {name: V_supply, vr: 1, type: Real, causality: parameter, variability: fixed, unit: V, start: 36.0,
     min: 6.0, max: 50.0, description: "Supply voltage of the amplifier; pwm = +-pwm_full_scale applies +-V_supply",
     source: "assumption: seed 001 gives no supply voltage; 36 V = nominal voltage of the motor winding (datasheet [1]), inside the DEC Module 50/5 supply range 6-50 VDC (maxon 380200 operating instructions, April 2015)"}
  - {name: I_max, vr: 2, type: Real, causality: parameter, variability: fixed, unit: A, start: 10.0,
     min: 0.1, max: 10.0,
     description: "Current limit of the amplifier (the amplifier lowers the terminal voltage so |i| stays at or below it)",
     source: "maxon 380200 DEC Module 50/5 operating instructions (April 2015): max. output current limit adjustable up to 10 A; default = that peak setting (the continuous rating of the module is 5 A, see README)"}
  - {name: pwm_full_scale, vr: 26, type: Real, causality: parameter, variability: fixed, unit: "1", start: 255.0,
     min: 1.0, max: 255.0,
     description: "PWM command that applies the full supply, v_cmd = pwm / pwm_full_scale * V_supply (a larger |pwm| is clamped at V_supply); at most the range of the pwm input",
     source: "seed 001 section 2.2.1: 'In this system, the maximum PWM value is 255'"}
  # ---- motor (datasheet values, terminal = phase-to-phase)
  - {name: R, vr: 3, type: Real, causality: parameter, variability: fixed, unit: Ohm, start: 0.21,
     min: 1.0e-3, max: 100.0, description: "Terminal resistance, phase to phase",
     source: "maxon catalogue 2021 p. 261, EC-4pole 30 200 W 36 V (305014), line [10]"}
  - {name: L, vr: 4, type: Real, causality: parameter, variability: fixed, unit: H, start: 3.7e-5,
     min: 1.0e-7, max: 1.0, description: "Terminal inductance, phase to phase",
     source: "maxon catalogue 2021 p. 261, 305014, line [11] (0.037 mH)"}
  - {name: k_t, vr: 5, type: Real, causality: parameter, variability: fixed, unit: N.m/A, start: 0.0206,
     min: 1.0e-4, max: 10.0,
     description: "Torque constant; in SI the back-EMF constant k_e (V.s/rad) is the same number",
     source: "maxon catalogue 2021 p. 261, 305014, line [12] (20.6 mNm/A); speed constant [13] 465 rpm/V gives k_e = 0.02054 V.s/rad (0.3 % apart)"}
  - {name: J_rotor, vr: 6, type: Real, causality: parameter, variability: fixed, unit: kg.m2, start: 3.33e-6,
     min: 0.0, max: 1.0e-2, description: "Rotor inertia of the motor",
     source: "maxon catalogue 2021 p. 261, 305014, line [16] (33.3 gcm2)"}
  - {name: J_gear, vr: 7, type: Real, causality: parameter, variability: fixed, unit: kg.m2, start: 1.0e-7,
     min: 0.0, max: 1.0e-2,
     description: "Inertia of gearhead, pulleys and screw referred to the motor shaft",
     source: "assumption: maxon GP 32 planetary gearheads list 0.7-0.8 gcm2 at the input; pulleys and the screw behind the 22.4 reduction add < 0.1 gcm2"}
  - {name: tau_coulomb, vr: 8, type: Real, causality: parameter, variability: fixed, unit: N.m, start: 4.96e-3,
     min: 0.0, max: 1.0, description: "Coulomb friction torque of the motor (bearings), regularized with w_eps",
     source: "assumption: half of the no-load friction k_t I_0 = 0.0206 * 0.482 A = 9.93 mN.m (datasheet [3], [12])"}
  - {name: b_viscous, vr: 9, type: Real, causality: parameter, variability: fixed, unit: N.m.s/rad,
     start: 2.84e-6, min: 0.0, max: 1.0e-2,
     description: "Viscous friction of the motor (iron losses grow with speed)",
     source: "assumption: the other half of k_t I_0 at the no-load speed 16 700 rpm = 1748.8 rad/s (datasheet [2], [3])"}
  - {name: w_eps, vr: 10, type: Real, causality: parameter, variability: fixed, unit: rad/s, start: 50.0,
     min: 1.0e-3, max: 1.0e3,
     description: "Motor-speed scale of the tanh regularization of Coulomb friction and of the power-flow direction",
     source: "assumption: 2.9 % of the no-load speed; keeps the friction and efficiency switching smooth across one 1 ms step (README, step size)"}
  - {name: tau_eps, vr: 25, type: Real, causality: parameter, variability: fixed, unit: N.m, start: 1.0e-3,
     min: 1.0e-6, max: 1.0,
     description: "Mesh-torque scale of the tanh regularization of the power-flow direction",
     source: "assumption: 0.5 % of the motor torque at the current limit (0.206 N.m), a fifth of the Coulomb friction"}
  # ---- transmission
  - {name: gear_ratio, vr: 11, type: Real, causality: parameter, variability: fixed, unit: "1", start: 22.4,
     min: 1.0, max: 1000.0, description: "Reduction of gearbox and timing pulley (motor turns per screw turn)",
     source: "seed 001 section 2.2.3 (1:22.4)"}
  - {name: lead, vr: 12, type: Real, causality: parameter, variability: fixed, unit: m, start: 0.015,
     min: 1.0e-4, max: 0.1, description: "Ball-screw lead (nut travel per screw turn)",
     source: "seed 001 section 2.2.3 (15 mm pitch; single-start screw assumed, so lead = pitch)"}
  - {name: eta_gear, vr: 13, type: Real, causality: parameter, variability: fixed, unit: "1", start: 0.72,
     min: 0.05, max: 1.0, description: "Efficiency of gearbox + timing pulley (used as eta forward, 1/eta back-driven)",
     source: "assumption: two-stage maxon GP 32 planetary gearhead max. efficiency 0.75 times a timing belt 0.96"}
  - {name: eta_screw, vr: 14, type: Real, causality: parameter, variability: fixed, unit: "1", start: 0.9,
     min: 0.05, max: 1.0, description: "Efficiency of the ball screw (used as eta forward, 1/eta back-driven)",
     source: "assumption: ball screws run at 0.9-0.95 forward efficiency (rolling contact, lead angle ~20 deg)"}
  # ---- knee lever (slider-crank); geometry is an assumption sized for the 350 mm, 3 kg prosthesis
  - {name: lever_length, vr: 15, type: Real, causality: parameter, variability: fixed, unit: m, start: 0.0425,
     min: 1.0e-3, max: 0.3, description: "Knee axis to the nut joint on the lever (fixed to the thigh side)",
     source: "assumption: gives a 30-42.5 mm moment arm over 0-90 deg and reproduces seed 001's 0-60 deg in ~0.4 s at PWM 135 (README)"}
  - {name: pivot_distance, vr: 16, type: Real, causality: parameter, variability: fixed, unit: m, start: 0.23,
     min: 0.01, max: 1.0, description: "Knee axis to the screw pivot on the shank, along the shank axis",
     source: "assumption: motor and screw housing in the upper 2/3 of the 350 mm shank (seed 001 Fig. 10)"}
  - {name: lever_angle_straight, vr: 17, type: Real, causality: parameter, variability: fixed, unit: rad,
     start: -0.9163, min: -1.55, max: 1.55,
     description: "Lever angle alpha at the straight knee, from the normal to the shank axis (alpha = this + knee angle)",
     source: "assumption: -52.5 deg makes the moment arm symmetric over 0-90 deg (30.1 mm at both ends, 42.5 mm at 42 deg)"}
  # ---- nut end stops (on the screw), one-sided spring-dampers
  - {name: nut_x_min, vr: 18, type: Real, causality: parameter, variability: fixed, unit: m, start: -0.0020,
     min: -0.5, max: 0.5, description: "Retracted end stop of the nut, from its position at the straight knee",
     source: "assumption: about 4 deg of hyperextension, just behind the Leg's 0 deg stop"}
  - {name: nut_x_max, vr: 19, type: Real, causality: parameter, variability: fixed, unit: m, start: 0.0621,
     min: -0.5, max: 0.5, description: "Extended end stop of the nut, from its position at the straight knee",
     source: "assumption: about 94 deg of flexion, just behind the Leg's 90 deg stop"}
  - {name: k_nut, vr: 20, type: Real, causality: parameter, variability: fixed, unit: N/m, start: 1.0e6,
     min: 0.0, max: 1.0e8, description: "Stiffness of the nut end stops",
     source: "assumption: stalled motor at the current limit (about 2 kN on the nut) compresses the stop by 2 mm"}
  - {name: b_nut, vr: 21, type: Real, causality: parameter, variability: fixed, unit: N.s/m, start: 1.2e4,
     min: 0.0, max: 1.0e6, description: "Damping of the nut end stops (only while in contact, never pulling)",
     source: "assumption: damping ratio about 0.3 with the reflected inertia at the stops"}
  - {name: average_torque, vr: 23, type: Boolean, causality: parameter, variability: fixed, start: true,
     description: "knee.tau = mean torque over the coming communication step (look-ahead with the PWM held and the knee at its present velocity) instead of the instantaneous torque",
     source: "kneecosim coupling contract: Leg holds tau_device over the step, so the held value should carry the step's impulse (README, Coupling)"}
  - {name: H_first, vr: 24, type: Real, causality: parameter, variability: fixed, unit: s, start: 0.001,
     min: 0.0, max: 1.0,
     description: "Averaging horizon before the first doStep (afterwards the last communication step size is used)",
     source: "kneecosim default communication step (1 ms)"}
  - {name: phi_nominal, vr: 27, type: Real, causality: parameter, variability: fixed, unit: rad,
     start: 0.5235987755982988, min: 0.0, max: 1.5707963267948966,
     description: "Knee angle (30 deg) at which ratio_nominal and pwm_per_knee_speed are reported; changes no dynamics",
     source: "assumption: mid-range of the 0-90 deg prosthetic knee (seed 001 section 2.2.3), the operating point `kneecosim analyze` linearizes at when the Leg starts from a gait reference"}
  - {name: i_start, vr: 22, type: Real, causality: parameter, variability: fixed, unit: A, start: 0.0,
     min: -100.0, max: 100.0, description: "Motor current at initialization", source: "user choice"}

  # ---- inputs: PWM command (zero-order hold); knee kinematics from Leg, extrapolated to second order
  #      within the step (phi + w s + a s^2/2, w + a s)
  - {name: pwm, vr: 40, type: Real, causality: input, variability: continuous, unit: "1", start: 0.0, required: true,
     min: -255.0, max: 255.0,
     description: "Signed PWM command; terminal voltage pwm / pwm_full_scale * V_supply before the current limit (the range is the driver's, seed 001 section 2.2.1)"}
  - {name: knee.phi, vr: 41, type: Real, causality: input, variability: continuous, unit: rad, start: 0.0, required: true,
     description: "Knee angle from Leg, + flexion"}
  - {name: knee.w, vr: 42, type: Real, causality: input, variability: continuous, unit: rad/s, start: 0.0, required: true,
     description: "Knee angular velocity from Leg (derivative of knee.phi)"}
  - {name: knee.a, vr: 43, type: Real, causality: input, variability: continuous, unit: rad/s2, start: 0.0, required: true,
     description: "Knee angular acceleration from Leg (derivative of knee.w): extrapolates the knee within the step and sets the mesh torque that decides the efficiency direction"}

  # ---- outputs
  - {name: knee.tau, vr: 60, type: Real, causality: output, variability: continuous, unit: N.m,
     description: "Torque on the shank, + flexion, averaged over the coming communication step (to Leg.tau_device); tau_instant if average_torque is false",
     depends_on: [pwm, knee.phi, knee.w, knee.a]}
  - {name: tau_instant, vr: 81, type: Real, causality: output, variability: continuous, unit: N.m,
     description: "Instantaneous torque on the shank besides the declared inertia, + flexion: eta^sigma (N (k_t i - friction) - 1/2 J' w^2) plus the nut stops",
     depends_on: [knee.phi, knee.w, knee.a]}
  - {name: J_reflected, vr: 61, type: Real, causality: output, variability: continuous, unit: kg.m2,
     description: "Inertia declared to Leg.J_device: J_instant averaged over the coming communication step like knee.tau (J_instant if average_torque is false)",
     depends_on: [pwm, knee.phi, knee.w, knee.a]}
  - {name: J_instant, vr: 84, type: Real, causality: output, variability: continuous, unit: kg.m2,
     description: "Rotor + gearhead inertia seen at the knee through the mesh, eta^sigma (J_rotor + J_gear) N(theta)^2",
     depends_on: [knee.phi, knee.w, knee.a]}
  - {name: J_rotor_at_knee, vr: 82, type: Real, causality: output, variability: continuous, unit: kg.m2,
     description: "Lossless reflected inertia (J_rotor + J_gear) N(theta)^2 (the rotor's kinetic energy is 1/2 this * w^2)",
     depends_on: [knee.phi]}
  - {name: tau_mesh, vr: 83, type: Real, causality: output, variability: continuous, unit: N.m,
     description: "Torque the rotor hands to the gearbox, k_t i - friction - J_m dw_motor/dt (acceleration from knee.a)",
     depends_on: [knee.phi, knee.w, knee.a]}
  - {name: i_motor, vr: 62, type: Real, causality: output, variability: continuous, unit: A,
     description: "Motor current (the continuous state), + drives flexion"}
  - {name: w_motor, vr: 63, type: Real, causality: output, variability: continuous, unit: rad/s,
     description: "Motor speed N(theta) * knee.w", depends_on: [knee.phi, knee.w]}
  - {name: v_terminal, vr: 64, type: Real, causality: output, variability: continuous, unit: V,
     description: "Terminal voltage the amplifier applies (after its current limit and the supply clamp)",
     depends_on: [pwm, knee.phi, knee.w]}
  - {name: current_limited, vr: 65, type: Real, causality: output, variability: continuous, unit: "1",
     description: "1 while the amplifier's current limit lowers the commanded voltage, else 0",
     depends_on: [pwm, knee.phi, knee.w]}
  - {name: nut.x, vr: 66, type: Real, causality: output, variability: continuous, unit: m,
     description: "Nut position along the screw from its position at the straight knee, + = screw lengthening",
     depends_on: [knee.phi]}
  - {name: nut.v, vr: 67, type: Real, causality: output, variability: continuous, unit: m/s,
     description: "Nut velocity, lever_arm * knee.w", depends_on: [knee.phi, knee.w]}
  - {name: nut.force, vr: 68, type: Real, causality: output, variability: continuous, unit: N,
     description: "Axial force of the nut on the lever (threads, from the mesh torque, + end stops), + pushes toward flexion",
     depends_on: [knee.phi, knee.w, knee.a]}
  - {name: lever_arm, vr: 69, type: Real, causality: output, variability: continuous, unit: m,
     description: "Moment arm r(theta) = d(nut.x)/d(theta) of the screw line about the knee axis",
     depends_on: [knee.phi]}
  - {name: ratio, vr: 70, type: Real, causality: output, variability: continuous, unit: "1",
     description: "Total ratio N(theta) = d(phi_motor)/d(theta) = gear_ratio * 2 pi * r(theta) / lead (rad/rad)",
     depends_on: [knee.phi]}
  - {name: dJ_dphi, vr: 71, type: Real, causality: output, variability: continuous, unit: kg.m2/rad,
     description: "J_rotor_at_knee'(theta), the slope behind the -1/2 J' w^2 term", depends_on: [knee.phi]}
  - {name: knee_echo.phi, vr: 72, type: Real, causality: output, variability: continuous, unit: rad,
     description: "Echo of the knee angle the actuator used (FMI names are unique, so not knee.phi)",
     depends_on: [knee.phi]}
  - {name: knee_echo.w, vr: 73, type: Real, causality: output, variability: continuous, unit: rad/s,
     description: "Echo of the knee angular velocity the actuator used", depends_on: [knee.w]}
  - {name: tau_motor, vr: 74, type: Real, causality: output, variability: continuous, unit: N.m,
     description: "Electromagnetic motor torque k_t * i"}
  - {name: tau_friction, vr: 75, type: Real, causality: output, variability: continuous, unit: N.m,
     description: "Motor friction torque (opposes w_motor)", depends_on: [knee.phi, knee.w]}
  - {name: tau_shank, vr: 85, type: Real, causality: output, variability: continuous, unit: N.m,
     description: "Torque the drivetrain applies to the shank at the acceleration knee.a, N eta^sigma tau_mesh + tau_stop (= tau_instant - J_instant * knee.a): the device moment an inverse-dynamics analysis would see",
     depends_on: [knee.phi, knee.w, knee.a]}
  - {name: tau_stop, vr: 76, type: Real, causality: output, variability: continuous, unit: N.m,
     description: "Part of tau_instant from the nut end stops, + flexion", depends_on: [knee.phi, knee.w]}
  - {name: eta_applied, vr: 77, type: Real, causality: output, variability: continuous, unit: "1",
     description: "Transmission factor eta^sigma on the mesh torque: eta when the motor drives the load, 1/eta when back-driven",
     depends_on: [knee.phi, knee.w, knee.a]}
  - {name: P_elec, vr: 78, type: Real, causality: output, variability: continuous, unit: W,
     description: "Electrical input power v_terminal * i_motor", depends_on: [pwm, knee.phi, knee.w]}
  - {name: P_mech, vr: 79, type: Real, causality: output, variability: continuous, unit: W,
     description: "Mechanical power the drivetrain delivers to the shank, tau_shank * knee.w", depends_on: [knee.phi, knee.w, knee.a]}
  - {name: P_loss, vr: 80, type: Real, causality: output, variability: continuous, unit: W,
     description: "Copper + friction + transmission losses (>= 0)", depends_on: [knee.phi, knee.w, knee.a]}

  # ---- calculated parameters
  - {name: J_rotor_total, vr: 90, type: Real, causality: calculatedParameter, variability: fixed, unit: kg.m2,
     description: "J_rotor + J_gear, the inertia on the motor shaft"}
  - {name: tau_electrical, vr: 91, type: Real, causality: calculatedParameter, variability: fixed, unit: s,
     description: "Electrical time constant L/R"}
  - {name: w_noload, vr: 92, type: Real, causality: calculatedParameter, variability: fixed, unit: rad/s,
     description: "Motor no-load speed at V_supply with the friction above (speed where k_t i = friction)"}
  - {name: eta_total, vr: 93, type: Real, causality: calculatedParameter, variability: fixed, unit: "1",
     description: "eta_gear * eta_screw"}
  - {name: ratio_nominal, vr: 94, type: Real, causality: calculatedParameter, variability: fixed, unit: "1",
     description: "Total ratio N(phi_nominal), rad/rad: the output ratio with the knee at phi_nominal"}
  - {name: pwm_per_knee_speed, vr: 95, type: Real, causality: calculatedParameter, variability: fixed, unit: s/rad,
     description: "PWM per rad/s of knee speed whose terminal voltage equals the back-EMF at phi_nominal, k_t N(phi_nominal) / (V_supply / pwm_full_scale) (k_e = k_t): the velocity feed-forward gain of a knee position controller (KneePidFeedforward's Kv)"}
