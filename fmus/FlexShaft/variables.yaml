# The single variable spec of FlexShaft.fmu: fmugen.py turns it into modelDescription.xml and model_vars.h.
# Remote drive of the knee perturbator (seed 003 section III.C): a speed-commanded servo motor, a 3.0 m x 10 mm
# wire-wound flexible shaft (Haspa GmbH) and a 60:1 worm gear whose wheel sits on the clutch's rotor barrel
# (section III.B). The barrel inertia is integrated here; the clutch returns its torque on the barrel.
# Signs: every angle and torque of the drive train is + in the direction that turns the barrel +; the worm turns
# + when the barrel turns + (ratio taken positive). SI units throughout; equations in README.md.
model:
  name: FlexShaft
  description: >-
    Speed-controlled servo motor, lumped torsional model of a 3 m flexible shaft (4 segments), and a 60:1 worm
    gear with direction-dependent efficiency and physical self-locking (a stuck mode) driving the clutch's rotor
    barrel, whose inertia is integrated here. Input: speed command and the clutch torque on the barrel.
  version: 0.1.0
  h_max: 1.0e-4
  default_experiment: {step_size: 0.001, stop_time: 2.0}

variables:
  # ---- worm gear
  - {name: gear.ratio, vr: 1, type: Real, causality: parameter, variability: fixed, unit: "1", start: 60.0,
     min: 1.0, max: 200.0, description: "Worm gear speed ratio worm/wheel (single-start worm, 60 wheel teeth)",
     source: "seed 003 section III.C (60:1 worm gear set at the perturbator end of the shaft)"}
  - {name: gear.lead_angle, vr: 2, type: Real, causality: parameter, variability: fixed, unit: rad,
     start: 0.05236, min: 0.005, max: 0.8,
     description: "Worm lead angle lambda (3.0 deg); the gear is self-locking when lambda <= atan(mu)",
     source: "assumption: single-start worm, module 1 mm, pitch diameter 19 mm, tan(lambda) = m/d = 1/19 (3.0 deg); Mott, Machine Elements in Mechanical Design 4th ed., section 8-10: lead angles below about 5 deg for self-locking sets"}
  - {name: gear.mu, vr: 3, type: Real, causality: parameter, variability: fixed, unit: "1", start: 0.06,
     min: 0.0, max: 0.5, description: "Coefficient of friction of the worm/wheel flanks (friction angle rho = atan(mu))",
     source: "Carvill, Mechanical Engineer's Data Handbook (1993), section 2.10: hardened steel worm on phosphor-bronze wheel, lubricated, 0.06 at 0.5 m/s sliding speed (0.035 at 2 m/s); held constant here (README, limits)"}
  # ---- flexible shaft
  - {name: shaft.length, vr: 4, type: Real, causality: parameter, variability: fixed, unit: m, start: 3.0,
     min: 0.1, max: 20.0, description: "Length of the flexible shaft",
     source: "seed 003 section III.C (3.0 m x 10 mm bidirectional flexible drive shaft, Haspa GmbH)"}
  - {name: shaft.diameter, vr: 5, type: Real, causality: parameter, variability: fixed, unit: m, start: 0.010,
     min: 0.001, max: 0.05, description: "Diameter of the rotating wound core",
     source: "seed 003 section III.C (10 mm)"}
  - {name: shaft.G, vr: 6, type: Real, causality: parameter, variability: fixed, unit: N/m2, start: 79.3e9,
     min: 1.0e9, max: 100.0e9, description: "Shear modulus of the spring-steel wire",
     source: "Shigley's Mechanical Engineering Design, Table A-5: carbon steel G = 79.3 GPa"}
  - {name: shaft.stiffness_factor, vr: 7, type: Real, causality: parameter, variability: fixed, unit: "1",
     start: 0.1, min: 1.0e-3, max: 1.0,
     description: "Torsional rigidity of the wound core / that of a solid steel rod of the same diameter",
     source: "assumption: no Haspa datasheet found; layers of helically wound wire carry torque through their interference, an order of magnitude softer than a solid rod (k_total = 2.6 N.m/rad, about 20 deg of twist at the 0.9 N.m design torque of seed 003)"}
  - {name: shaft.mass_per_length, vr: 8, type: Real, causality: parameter, variability: fixed, unit: kg/m,
     start: 0.46, min: 0.01, max: 5.0, description: "Mass per length of the rotating core (the casing does not turn)",
     source: "assumption: solid 10 mm steel rod is 0.617 kg/m (rho = 7850 kg/m3); wound wire fills about 75 % of the section"}
  - {name: shaft.b_internal, vr: 9, type: Real, causality: parameter, variability: fixed, unit: N.m.s/rad,
     start: 5.0e-4, min: 0.0, max: 1.0,
     description: "Internal (inter-layer) damping of the whole shaft as one damper; each of the n segments has n times this",
     source: "assumption: about 5 % of critical damping in the first (87 Hz) torsional mode, zeta_1 = b*omega_1/(2*k_total)"}
  - {name: shaft.b_casing, vr: 10, type: Real, causality: parameter, variability: fixed, unit: N.m.s/rad,
     start: 2.9e-4, min: 0.0, max: 1.0,
     description: "Viscous drag of the core in its casing, whole shaft; spread over the nodes in proportion to their length",
     source: "assumption: 10 % loss at the design point 0.9 N.m, 3000 rpm (b = 0.1*0.9/314 rad/s); Machine Design, 'Flexible rotary shaft operation, uses, and advances' (2013): flexible shafts are 85-95 % efficient"}
  # ---- remote drive motor (servo drive)
  - {name: motor.J, vr: 11, type: Real, causality: parameter, variability: fixed, unit: kg.m2, start: 0.486e-4,
     min: 1.0e-7, max: 1.0e-2, description: "Rotor inertia of the drive motor",
     source: "Yaskawa Sigma-7 rotary servomotor product manual, section 4.2.2, SGM7J-04A (400 W, 1.27 N.m rated at 3000 rpm >= the 0.9 N.m at 3000 rpm of seed 003 section III.C): 0.486e-4 kg.m2"}
  - {name: motor.tau_peak, vr: 12, type: Real, causality: parameter, variability: fixed, unit: N.m, start: 4.46,
     min: 0.01, max: 100.0, description: "Peak (instantaneous maximum) torque of the drive",
     source: "Yaskawa Sigma-7 product manual, section 4.2.2, SGM7J-04A: instantaneous maximum torque 4.46 N.m"}
  - {name: motor.P_max, vr: 13, type: Real, causality: parameter, variability: fixed, unit: W, start: 1400.0,
     min: 1.0, max: 1.0e5,
     description: "Peak mechanical power: above P_max/tau_peak the torque limit falls as P_max/|w| (voltage limit)",
     source: "assumption: peak torque available up to the 3000 rpm rated speed (4.46 N.m * 314 rad/s), constant power above; the datasheet's intermittent zone is not reproduced in detail"}
  - {name: motor.w_max, vr: 14, type: Real, causality: parameter, variability: fixed, unit: rad/s, start: 628.3,
     min: 1.0, max: 2000.0, description: "Speed limit of the drive: the command is clipped to +-w_max",
     source: "Yaskawa Sigma-7 product manual, section 4.2.2, SGM7J-04A: maximum speed 6000 rpm"}
  - {name: motor.K_p, vr: 15, type: Real, causality: parameter, variability: fixed, unit: N.m.s/rad, start: 0.03,
     min: 0.0, max: 10.0, description: "Proportional gain of the drive's speed loop",
     source: "assumption: speed-loop crossover about K_p/J_motor = 600 rad/s (~100 Hz) on the motor's own inertia, a typical tuning of a small AC servo drive"}
  - {name: motor.K_i, vr: 16, type: Real, causality: parameter, variability: fixed, unit: N.m/rad, start: 3.0,
     min: 0.0, max: 1000.0, description: "Integral gain of the speed loop (acts as a holding stiffness to the commanded angle)",
     source: "assumption: PI zero at K_i/K_p = 100 rad/s, a decade below the crossover"}
  # ---- worm and barrel
  - {name: worm.J, vr: 17, type: Real, causality: parameter, variability: fixed, unit: kg.m2, start: 5.0e-6,
     min: 1.0e-8, max: 1.0e-2, description: "Inertia of the worm with its shaft coupling",
     source: "assumption: steel worm 19 mm x 30 mm (3.0e-6 kg.m2) plus a coupling hub at the shaft end"}
  - {name: barrel.J, vr: 18, type: Real, causality: parameter, variability: fixed, unit: kg.m2, start: 2.0e-4,
     min: 1.0e-7, max: 1.0,
     description: "Inertia of the worm wheel, the clutch's rotor barrel and the rotor-keyed wafer discs about the barrel axis",
     source: "assumption: bronze wheel 60 mm pitch diameter x 10 mm (1.1e-4), aluminium rotor tube 60 x 2 x 40 mm (0.34e-4), five steel wafer discs 60/30 mm x 0.5 mm (0.23e-4), rounded up for hub and keys; seed 003 section III.B (worm gear on the rotor tube)"}
  - {name: barrel.phi_start, vr: 19, type: Real, causality: parameter, variability: fixed, unit: rad, start: 0.0,
     min: -1000.0, max: 1000.0, description: "Initial barrel angle (the drive starts at rest, untwisted)",
     source: "user choice"}

  # ---- inputs (zero-order hold over a communication step)
  - {name: motor.w_cmd, vr: 30, type: Real, causality: input, variability: continuous, unit: rad/s, start: 0.0, required: true,
     description: "Speed command to the servo drive (clipped to +-motor.w_max)"}
  - {name: barrel.tau_load, vr: 31, type: Real, causality: input, variability: continuous, unit: N.m, start: 0.0,
     description: "Torque the clutch exerts on the barrel (Clutch.fmu's reaction output), + turns the barrel +"}

  # ---- outputs
  - {name: barrel.phi, vr: 40, type: Real, causality: output, variability: continuous, unit: rad,
     description: "Angle of the worm wheel / rotor barrel"}
  - {name: barrel.w, vr: 41, type: Real, causality: output, variability: continuous, unit: rad/s,
     description: "Angular velocity of the barrel (worm.w / gear.ratio)"}
  - {name: barrel.a, vr: 42, type: Real, causality: output, variability: continuous, unit: rad/s2,
     description: "Angular acceleration of the barrel (0 while the gear is locked)", depends_on: [barrel.tau_load]}
  - {name: barrel.tau, vr: 43, type: Real, causality: output, variability: continuous, unit: N.m,
     description: "Torque the worm gear exerts on the barrel (= -barrel.tau_load while locked: the housing holds the load)",
     depends_on: [barrel.tau_load]}
  - {name: barrel.P, vr: 44, type: Real, causality: output, variability: continuous, unit: W,
     description: "Power the worm gear delivers to the barrel (barrel.tau * barrel.w)", depends_on: [barrel.tau_load]}
  - {name: motor.phi, vr: 45, type: Real, causality: output, variability: continuous, unit: rad,
     description: "Motor rotor angle"}
  - {name: motor.w, vr: 46, type: Real, causality: output, variability: continuous, unit: rad/s,
     description: "Motor speed"}
  - {name: motor.tau, vr: 47, type: Real, causality: output, variability: continuous, unit: N.m,
     description: "Motor torque (speed-loop output after the torque/power limit)", depends_on: [motor.w_cmd]}
  - {name: motor.P, vr: 48, type: Real, causality: output, variability: continuous, unit: W,
     description: "Mechanical power of the motor (motor.tau * motor.w)", depends_on: [motor.w_cmd]}
  - {name: shaft.twist, vr: 49, type: Real, causality: output, variability: continuous, unit: rad,
     description: "Twist of the shaft: worm-end angle minus motor-end angle"}
  - {name: shaft.tau, vr: 50, type: Real, causality: output, variability: continuous, unit: N.m,
     description: "Torque in the last shaft segment, delivered to the worm"}
  - {name: worm.phi, vr: 51, type: Real, causality: output, variability: continuous, unit: rad,
     description: "Worm angle (gear.ratio * barrel.phi)"}
  - {name: worm.w, vr: 52, type: Real, causality: output, variability: continuous, unit: rad/s,
     description: "Worm speed"}
  - {name: worm.tau, vr: 53, type: Real, causality: output, variability: continuous, unit: N.m,
     description: "Torque the worm puts into the mesh", depends_on: [barrel.tau_load]}
  - {name: gear.locked, vr: 54, type: Real, causality: output, variability: discrete, unit: "1",
     description: "1 while the gear is at rest held by friction (stuck mode; for a self-locking gear any barrel load without enough worm torque), else 0"}
  - {name: gear.eta, vr: 55, type: Real, causality: output, variability: continuous, unit: "1",
     description: "Efficiency in use: gear.eta_forward when the worm drives, gear.eta_back when the wheel drives (negative for a self-locking gear moved by both sides), 0 while locked",
     depends_on: [barrel.tau_load]}
  - {name: gear.P_loss, vr: 56, type: Real, causality: output, variability: continuous, unit: W,
     description: "Friction power of the mesh (worm.tau * worm.w - barrel.P >= 0)", depends_on: [barrel.tau_load]}
  - {name: gear.switches, vr: 57, type: Integer, causality: output, variability: discrete,
     description: "Number of stuck/moving mode switches since initialization"}
  - {name: energy.E_mech, vr: 58, type: Real, causality: output, variability: continuous, unit: J,
     description: "Kinetic energy of motor, shaft nodes, worm and barrel plus the elastic energy of the shaft"}
  - {name: energy.W_in, vr: 59, type: Real, causality: output, variability: continuous, unit: J,
     description: "Work done on the drive since initialization by the motor and by the barrel load"}
  - {name: energy.E_loss, vr: 60, type: Real, causality: output, variability: continuous, unit: J,
     description: "Energy dissipated since initialization: shaft damping, casing drag, mesh friction, stuck-mode impacts"}

  # ---- calculated parameters
  - {name: shaft.n_segments, vr: 80, type: Integer, causality: calculatedParameter, variability: fixed,
     description: "Number of lumped shaft segments (compile-time N_SEG in config.h)"}
  - {name: shaft.k_total, vr: 81, type: Real, causality: calculatedParameter, variability: fixed, unit: N.m/rad,
     description: "Torsional stiffness of the whole shaft, stiffness_factor * G * pi * d^4 / (32 L)"}
  - {name: shaft.k_segment, vr: 82, type: Real, causality: calculatedParameter, variability: fixed, unit: N.m/rad,
     description: "Stiffness of one segment, n * k_total"}
  - {name: shaft.b_segment, vr: 83, type: Real, causality: calculatedParameter, variability: fixed, unit: N.m.s/rad,
     description: "Internal damping of one segment, n * b_internal"}
  - {name: shaft.J_total, vr: 84, type: Real, causality: calculatedParameter, variability: fixed, unit: kg.m2,
     description: "Rotating inertia of the whole shaft core, mass_per_length * L * d^2 / 8"}
  - {name: shaft.J_node, vr: 85, type: Real, causality: calculatedParameter, variability: fixed, unit: kg.m2,
     description: "Inertia of an interior shaft node, J_total / n (each end node carries J_total / (2 n))"}
  - {name: motor.J_node, vr: 86, type: Real, causality: calculatedParameter, variability: fixed, unit: kg.m2,
     description: "Motor-end node: motor.J + J_total / (2 n)"}
  - {name: worm.J_node, vr: 87, type: Real, causality: calculatedParameter, variability: fixed, unit: kg.m2,
     description: "Worm-end node: worm.J + J_total / (2 n) (the barrel is added through the gear)"}
  - {name: gear.friction_angle, vr: 88, type: Real, causality: calculatedParameter, variability: fixed, unit: rad,
     description: "Friction angle rho = atan(mu)"}
  - {name: gear.eta_forward, vr: 89, type: Real, causality: calculatedParameter, variability: fixed, unit: "1",
     description: "Efficiency worm driving wheel, tan(lambda) / tan(lambda + rho)"}
  - {name: gear.eta_back, vr: 90, type: Real, causality: calculatedParameter, variability: fixed, unit: "1",
     description: "Efficiency wheel driving worm, tan(lambda - rho) / tan(lambda) (<= 0: self-locking)"}
  - {name: gear.self_locking, vr: 91, type: Boolean, causality: calculatedParameter, variability: fixed,
     description: "lambda <= rho: a barrel load cannot turn the worm"}
  - {name: barrel.J_worm_reflected, vr: 92, type: Real, causality: calculatedParameter, variability: fixed,
     unit: kg.m2,
     description: "Worm-end node reflected to the barrel, ratio^2 * worm.J_node: what the barrel feels on time scales shorter than the shaft's first mode (ideal gear)"}
  - {name: barrel.J_drive_reflected, vr: 93, type: Real, causality: calculatedParameter, variability: fixed,
     unit: kg.m2,
     description: "Motor, shaft and worm reflected to the barrel, ratio^2 * (motor.J + J_total + worm.J): the barrel's load at low frequency with a free motor (ideal gear)"}
  - {name: shaft.omega_bound, vr: 94, type: Real, causality: calculatedParameter, variability: fixed, unit: rad/s,
     description: "Gershgorin bound of the drive's fastest eigenvalue |lambda| (stiffness, damping, servo gain): RK4 is stable for solver.h_max * omega_bound < 2.78, accurate below 1"}
