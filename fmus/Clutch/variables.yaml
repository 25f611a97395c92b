# The single variable spec of Clutch.fmu: fmugen.py turns it into modelDescription.xml and model_vars.h.
# Wafer-disc clutch of the knee perturbator (seed 003 section III.B, Fig. 5) between the rotor barrel
# (driven by the worm gear of FlexShaft.fmu) and the crank arm, and the crank + pin-slider + four-bar
# transmission to the tibial link (seed 003 sections III.A and III.C, Fig. 6a), which is strapped to the
# shank through a cuff compliance. Sign convention of every port: angle + = knee flexion sense,
# torque + = flexion sense on the body named by the port. SI units throughout.
# Maxon = maxon motor catalogue page "EC 45 flat 42.9 mm, brushless, 30 Watt", part 339282 (36 V winding
# with Hall sensors; motor data lines 1-8 as read from the catalogue page).
model:
  name: Clutch
  description: >-
    Wafer-disc friction clutch with a flat-motor ball-screw pressure plate, stick/slip with static and
    kinetic friction, automatic release on power loss, and the crank / pin-slider / four-bar
    transmission (about 50:1 from the flexible shaft) to a tibial link strapped to the shank by a
    cuff spring-damper.
  version: 0.1.0
  h_max: 1.0e-4
  default_experiment: {step_size: 0.001, stop_time: 2.0}

variables:
  # ---- flat motor (current driven) and ball screw
  - {name: motor.k_t, vr: 1, type: Real, causality: parameter, variability: fixed, unit: N.m/A, start: 0.0706,
     min: 0.001, max: 1.0, description: "Torque constant of the flat motor",
     source: "Maxon 339282: stall torque 380 mN.m / starting current 5.38 A = 70.6 mN.m/A (the no-load speed 4760 rpm at 36 V gives 71.5 mN.m/A)"}
  - {name: motor.i_nominal, vr: 2, type: Real, causality: parameter, variability: fixed, unit: A, start: 0.849,
     min: 0.01, max: 10.0, description: "Nominal (max. continuous) current of the flat motor; the 115 N.m holding torque refers to it",
     source: "Maxon 339282 line 6 (0.849 A); seed 003 section III.B (115 N.m at the rated nominal current)"}
  - {name: motor.i_max, vr: 3, type: Real, causality: parameter, variability: fixed, unit: A, start: 5.38,
     min: 0.01, max: 20.0, description: "Largest current the driver delivers; initialization refuses a tau_limit whose holding current i_hold exceeds it",
     source: "Maxon 339282 line 8 (starting current 5.38 A at 36 V)"}
  - {name: motor.R, vr: 4, type: Real, causality: parameter, variability: fixed, unit: Ohm, start: 6.69,
     min: 0.01, max: 1000.0, description: "Terminal resistance phase to phase",
     source: "Maxon 339282: nominal voltage 36 V / starting current 5.38 A"}
  - {name: motor.L, vr: 5, type: Real, causality: parameter, variability: fixed, unit: H, start: 1.4e-3,
     min: 1.0e-6, max: 1.0, description: "Terminal inductance phase to phase; with R it sets the current decay L/R after a power loss",
     source: "assumption: the maxon EC 45 flat 50 W 36 V winding has 0.868 mH at 55.7 mN.m/A; inductance scales with k_t^2 -> 1.4 mH"}
  - {name: motor.J_rotor, vr: 6, type: Real, causality: parameter, variability: fixed, unit: kg.m2, start: 9.25e-6,
     min: 1.0e-8, max: 1.0e-3, description: "Rotor inertia of the flat motor (it spins the ball screw)",
     source: "assumption: 92.5 g.cm2, the catalogue value as recalled (line 16 not in the catalogue excerpt available; 50 W model 135 g.cm2)"}
  - {name: motor.b, vr: 7, type: Real, causality: parameter, variability: fixed, unit: N.m.s/rad, start: 7.9e-6,
     min: 0.0, max: 1.0e-2, description: "Viscous friction of motor and screw at the rotor",
     source: "Maxon 339282: no-load current 55.4 mA x k_t = 3.9 mN.m at the no-load speed 4760 rpm (498 rad/s), taken as viscous"}
  - {name: motor.tau_current, vr: 8, type: Real, causality: parameter, variability: fixed, unit: s, start: 2.0e-4,
     min: 1.0e-5, max: 0.1, description: "Time constant of the driver's current loop (i follows the setpoint engage x i_hold) while the power is on",
     source: "assumption: digital servo amplifier current loop of about 800 Hz bandwidth (1 / (2 pi 800 Hz) = 0.2 ms)"}
  - {name: screw.pitch, vr: 9, type: Real, causality: parameter, variability: fixed, unit: m, start: 1.5e-3,
     min: 1.0e-4, max: 0.02, description: "Lead of the ball screw that moves the pressure plate",
     source: "seed 003 section III.B (pitch increased from 1.25 to 1.5 mm)"}
  - {name: screw.efficiency, vr: 10, type: Real, causality: parameter, variability: fixed, unit: "1", start: 0.9,
     min: 0.1, max: 1.0, description: "Forward efficiency of the ball screw (motor torque to axial force)",
     source: "assumption: ball screws convert torque to thrust at 0.9-0.95 efficiency (manufacturers' catalogues); lower end taken"}
  - {name: plate.mass, vr: 11, type: Real, causality: parameter, variability: fixed, unit: kg, start: 0.02,
     min: 0.0, max: 1.0, description: "Mass of the pressure plate and screw nut",
     source: "assumption: 20 g of steel; negligible next to the reflected rotor inertia (162 kg)"}

  # ---- return spring, wafer stack, back stop
  - {name: spring.F0, vr: 12, type: Real, causality: parameter, variability: fixed, unit: N, start: 10.0,
     min: 0.0, max: 500.0, description: "Preload of the return spring at the retracted plate (x = 0); back-drives the screw on power loss",
     source: "assumption: wave spring a few percent of the 226 N screw force at nominal current; keeps the open plate off the stack"}
  - {name: spring.k, vr: 13, type: Real, causality: parameter, variability: fixed, unit: N/m, start: 2.0e4,
     min: 0.0, max: 1.0e7, description: "Stiffness of the return spring",
     source: "assumption: adds 2 N over the 0.1 mm running clearance"}
  - {name: stack.gap, vr: 14, type: Real, causality: parameter, variability: fixed, unit: m, start: 1.0e-4,
     min: 0.0, max: 5.0e-3, description: "Plate travel from the retracted stop to first contact with the wafer stack (running clearance)",
     source: "assumption: about 1 um per interface for 90 interfaces"}
  - {name: stack.k, vr: 15, type: Real, causality: parameter, variability: fixed, unit: N/m, start: 2.0e6,
     min: 1.0e3, max: 1.0e9, description: "Axial stiffness of the wafer stack in contact (interfaces in series, screw, housing)",
     source: "assumption: 90 interfaces of about 2e8 N/m each in series (flat ground wafers at 0.2 MPa): 0.1 mm compression at 213 N"}
  - {name: stack.zeta, vr: 16, type: Real, causality: parameter, variability: fixed, unit: "1", start: 0.7,
     min: 0.0, max: 5.0, description: "Damping ratio of the plate on the stack (and on the back stop); sets b = 2 zeta sqrt(k m_eq)",
     source: "assumption: well-damped squeeze of the stack (lubricant film, wafer hysteresis)"}
  - {name: stop.k, vr: 17, type: Real, causality: parameter, variability: fixed, unit: N/m, start: 1.0e7,
     min: 1.0e3, max: 1.0e9, description: "Stiffness of the back stop that limits the retracted plate at x = 0",
     source: "assumption: stiff housing shoulder (1 um for 10 N)"}

  # ---- friction of the disc stack
  - {name: mu_s, vr: 18, type: Real, causality: parameter, variability: fixed, unit: "1", start: 0.3,
     min: 0.01, max: 1.5, description: "Static friction coefficient of the wafer interfaces",
     source: "assumption: dry hardened steel wafers with surface films (handbook dry steel-on-steel 0.5-0.8 clean, 0.1-0.2 lubricated)"}
  - {name: mu_k_ratio, vr: 19, type: Real, causality: parameter, variability: fixed, unit: "1", start: 0.8,
     min: 0.1, max: 1.0, description: "Kinetic over static friction coefficient mu_k / mu_s",
     source: "assumption: handbook pair for dry steel on steel 0.57 / 0.74 = 0.77, rounded to 0.8"}
  - {name: n_surfaces, vr: 20, type: Integer, causality: parameter, variability: fixed, start: 90, min: 2, max: 400,
     description: "Number of friction interfaces of the wafer stack (46 stator and 45 rotor wafers)",
     source: "assumption: thin wafers (0.15 mm) in a 14 mm stack; the paper gives no count (seed 003 III.B)"}
  - {name: tau_hold_nominal, vr: 21, type: Real, causality: parameter, variability: fixed, unit: N.m, start: 115.0,
     min: 1.0, max: 1000.0,
     description: "Static holding torque of the clutch at the motor's nominal current; the effective friction radius r_eff is derived from it",
     source: "seed 003 section III.B (115 N.m predicted at the rated nominal current)"}
  - {name: b_drag, vr: 22, type: Real, causality: parameter, variability: fixed, unit: N.m.s/rad, start: 1.0e-3,
     min: 0.0, max: 1.0, description: "Viscous drag of the open wafer stack between barrel and crank while slipping",
     source: "assumption: residual film drag; 6 mN.m at 360 deg/s of slip"}
  - {name: tau_bearing, vr: 23, type: Real, causality: parameter, variability: fixed, unit: N.m, start: 0.05,
     min: 0.0, max: 5.0, description: "Coulomb friction of the dry friction bearings on which the clutch floats (crank side vs femoral link)",
     source: "assumption: seed 003 Fig. 5 (D); plain bearing mu 0.15 x 20 N radial load x 15 mm radius"}
  - {name: w_bearing, vr: 24, type: Real, causality: parameter, variability: fixed, unit: rad/s, start: 0.05,
     min: 1.0e-4, max: 10.0, description: "Velocity scale of the bearing friction tanh(w / w_bearing) (regularization)",
     source: "assumption: well below gait velocities (1-6 rad/s); stiffness it adds stays far below the cuff's"}

  # ---- transmission: crossed four-bar (polycentric hinge) + crank + pin-slider
  - {name: fourbar.L1, vr: 25, type: Real, causality: parameter, variability: fixed, unit: m, start: 44.5e-3,
     min: 1.0e-3, max: 0.3, description: "Femoral link: distance between the two femoral pivots A and B",
     source: "seed 003 Table II (L1); reading of Fig. 3: femoral link"}
  - {name: fourbar.L2, vr: 26, type: Real, causality: parameter, variability: fixed, unit: m, start: 51.6e-3,
     min: 1.0e-3, max: 0.3, description: "Crossed link from femoral pivot A to tibial pivot C",
     source: "seed 003 Table II (L2); reading of Fig. 3: crossed link"}
  - {name: fourbar.L3, vr: 27, type: Real, causality: parameter, variability: fixed, unit: m, start: 40.9e-3,
     min: 1.0e-3, max: 0.3, description: "Tibial link: distance between the tibial pivots D and C",
     source: "seed 003 Table II (L3); reading of Fig. 3: tibial link"}
  - {name: fourbar.L4, vr: 28, type: Real, causality: parameter, variability: fixed, unit: m, start: 47.2e-3,
     min: 1.0e-3, max: 0.3, description: "Crossed link from femoral pivot B to tibial pivot D",
     source: "seed 003 Table II (L4); reading of Fig. 3: crossed link"}
  - {name: fourbar.pitch_femoral, vr: 29, type: Real, causality: parameter, variability: fixed, unit: rad,
     start: -0.47996554429844063, min: -3.1416, max: 3.1416,
     description: "Direction of A->B from the anterior horizontal of the femoral frame",
     source: "seed 003 Table II (-27.5 deg); angle reference is an assumption (Fig. 3 not in the text)"}
  - {name: fourbar.pitch_tibial, vr: 30, type: Real, causality: parameter, variability: fixed, unit: rad,
     start: -0.3403392041388943, min: -3.1416, max: 3.1416,
     description: "Direction of D->C from the anterior horizontal at full extension",
     source: "seed 003 Table II (-19.5 deg, printed as a second Psi_femoral); angle reference is an assumption"}
  - {name: crank.pivot_x, vr: 31, type: Real, causality: parameter, variability: fixed, unit: m, start: 12.1e-3,
     min: -0.2, max: 0.2, description: "Clutch (crank) axis, anterior coordinate in the femoral frame from pivot A",
     source: "assumption: fitted with the other crank/slot values to Fig. 6a (50:1, < 3 % variation over 0-120 deg); README 'Transmission'"}
  - {name: crank.pivot_y, vr: 32, type: Real, causality: parameter, variability: fixed, unit: m, start: -6.1e-3,
     min: -0.2, max: 0.2, description: "Clutch (crank) axis, proximal coordinate in the femoral frame from pivot A",
     source: "assumption: fitted to Fig. 6a; the clutch sits on the four-bar (seed 003 Fig. 5)"}
  - {name: crank.length, vr: 33, type: Real, causality: parameter, variability: fixed, unit: m, start: 75.0e-3,
     min: 1.0e-3, max: 0.5, description: "Crank arm length from the clutch axis to its slider pin",
     source: "assumption: fitted to Fig. 6a; the pin sits 49 mm below the instantaneous centre at extension"}
  - {name: slot.angle, vr: 34, type: Real, causality: parameter, variability: fixed, unit: rad, start: -0.06457718232379019,
     min: -3.1416, max: 3.1416, description: "Normal of the slot on the tibial link, from the tibial D->C direction (-3.7 deg)",
     source: "assumption: fitted to Fig. 6a"}
  - {name: slot.offset, vr: 35, type: Real, causality: parameter, variability: fixed, unit: m, start: 4.45e-3,
     min: -0.2, max: 0.2, description: "Offset of the slot line from tibial pivot D along its normal",
     source: "assumption: fitted to Fig. 6a"}

  # ---- inertia of the crank side, brace stops, cuff
  - {name: J_tibial, vr: 36, type: Real, causality: parameter, variability: fixed, unit: kg.m2, start: 4.0e-3,
     min: 1.0e-6, max: 0.5, description: "Inertia of the tibial link (with its cuff shell) about the knee",
     source: "assumption: 0.25 kg at 0.12 m below the knee (0.0036) plus its own 0.0004 kg.m2"}
  - {name: J_crank, vr: 37, type: Real, causality: parameter, variability: fixed, unit: kg.m2, start: 1.5e-4,
     min: 1.0e-7, max: 0.1, description: "Inertia about the clutch axis of crank arm, stator tube and wafers, housing and flat motor",
     source: "assumption: 0.25 kg at 20 mm radius of gyration plus a 30 g crank arm at 30 mm"}
  - {name: brace.stop_extension, vr: 38, type: Real, causality: parameter, variability: fixed, unit: rad, start: 0.0,
     min: -0.5, max: 0.5, description: "Safety stop of the brace in extension (tibial link angle)",
     source: "seed 003 Fig. 2 (D): safety stops limit flexion to 0-120 deg"}
  - {name: brace.stop_flexion, vr: 39, type: Real, causality: parameter, variability: fixed, unit: rad, start: 2.0943951023931953,
     min: 1.0, max: 2.7, description: "Safety stop of the brace in flexion (120 deg)",
     source: "seed 003 Fig. 2 (D) and Table I (0-120 deg)"}
  - {name: brace.k_stop, vr: 40, type: Real, causality: parameter, variability: fixed, unit: N.m/rad, start: 5000.0,
     min: 0.0, max: 1.0e6, description: "Stiffness of the brace safety stops (one-sided, push only)",
     source: "assumption: aluminium stop with rubber pad, 80 N.m in 1 deg"}
  - {name: brace.b_stop, vr: 41, type: Real, causality: parameter, variability: fixed, unit: N.m.s/rad, start: 5.0,
     min: 0.0, max: 1.0e3, description: "Damping of the brace stops while in contact (never pulling)",
     source: "assumption: damping ratio about 0.5 of the tibial link on the stop"}
  - {name: k_cuff, vr: 42, type: Real, causality: parameter, variability: fixed, unit: N.m/rad, start: 1000.0,
     min: 1.0, max: 1.0e5, description: "Rotational stiffness of cuff, strap and soft tissue between tibial link and shank",
     source: "assumption: brace interface stiffness of a few hundred to a few thousand N.m/rad; 1000 gives 4.6 deg at 80 N.m; README 'Cuff'"}
  - {name: b_cuff, vr: 43, type: Real, causality: parameter, variability: fixed, unit: N.m.s/rad, start: 5.0,
     min: 0.0, max: 1.0e3, description: "Damping of cuff, strap and soft tissue",
     source: "assumption: soft tissue is strongly damped; overdamps the light tibial link (zeta 1.2) and gives the 0.4 kg.m2 shank zeta 0.12"}

  # ---- Hall sensor of the plate magnet
  - {name: hall.v0, vr: 44, type: Real, causality: parameter, variability: fixed, unit: V, start: 1.0,
     min: 0.0, max: 10.0, description: "Hall-sensor output with the plate retracted (x = 0)",
     source: "assumption: ratiometric linear Hall IC on 5 V, offset so that the full travel stays in range"}
  - {name: hall.gain, vr: 45, type: Real, causality: parameter, variability: fixed, unit: V/m, start: 5000.0,
     min: -1.0e6, max: 1.0e6, description: "Hall-sensor sensitivity to the plate position",
     source: "assumption: 5 mV/G sensor (A1324 class) in a 100 mT/mm gradient of a small NdFeB magnet: 5 V/mm"}
  - {name: hall.v_supply, vr: 46, type: Real, causality: parameter, variability: fixed, unit: V, start: 5.0,
     min: 0.1, max: 24.0, description: "Supply of the Hall sensor; the output saturates at 0 and at this value",
     source: "assumption: 5 V sensor supply"}

  # ---- torque limit (the driver's current setpoint follows from it, README eq. 7)
  - {name: tau_limit, vr: 48, type: Real, causality: parameter, variability: fixed, unit: N.m, start: 80.0,
     min: 1.0, max: 500.0,
     description: "Static (break-away) torque of the disc stack at full engagement (engage = 1); the driver's holding current i_hold is computed from it",
     source: "seed 003 sections II.B and III.B: torque limited to 80 N.m by the clutch (the strain-gauge full scale of III.D)"}

  # ---- initial state
  - {name: init_engaged, vr: 47, type: Boolean, causality: parameter, variability: fixed, start: false,
     description: "Start with the plate and the current at the static equilibrium of the start engage (and stuck if the cuff is relaxed) instead of retracted and idle",
     source: "user choice"}

  # ---- inputs
  - {name: barrel.phi, vr: 100, type: Real, causality: input, variability: continuous, unit: rad, start: 0.0, required: true,
     description: "Rotor-barrel angle (worm wheel), + in the sense that flexes the knee through a stuck clutch"}
  - {name: barrel.w, vr: 101, type: Real, causality: input, variability: continuous, unit: rad/s, start: 0.0, required: true,
     description: "Rotor-barrel angular velocity (derivative of barrel.phi); barrel.phi is extrapolated with it inside a step"}
  - {name: knee.phi, vr: 102, type: Real, causality: input, variability: continuous, unit: rad, start: 0.0, required: true,
     description: "Knee angle of the shank (Leg.knee.phi), + flexion"}
  - {name: knee.w, vr: 103, type: Real, causality: input, variability: continuous, unit: rad/s, start: 0.0, required: true,
     description: "Knee angular velocity (Leg.knee.w); knee.phi is extrapolated with it inside a step"}
  - {name: knee.a, vr: 106, type: Real, causality: input, variability: continuous, unit: rad/s2, start: 0.0,
     description: "Knee angular acceleration (Leg.knee.a), optional: with it knee.phi and knee.w are extrapolated to second order inside a step; 0 = first order"}
  - {name: engage, vr: 107, type: Real, causality: input, variability: continuous, unit: "1", start: 0.0, required: true,
     min: 0.0, max: 1.0, description: "Engagement command: the driver sets the flat-motor current to engage x i_hold (1 = hold tau_limit, 0 = open); clipped to [0, 1], so the stack never holds more than tau_limit at rest"}
  - {name: power_ok, vr: 105, type: Boolean, causality: input, variability: discrete, start: true,
     description: "Controller and power alive; false: the current decays with L/R and the return spring opens the clutch"}

  # ---- outputs
  - {name: knee.tau, vr: 120, type: Real, causality: output, variability: continuous, unit: N.m,
     description: "Cuff torque on the shank, + flexion (to Leg.tau_device)",
     depends_on: [knee.phi, knee.w, barrel.phi, barrel.w]}
  - {name: barrel.tau_reaction, vr: 121, type: Real, causality: output, variability: continuous, unit: N.m,
     description: "Torque the clutch exerts on the rotor barrel, + flexion sense (to FlexShaft barrel.tau_load)",
     depends_on: [knee.phi, knee.w, barrel.phi, barrel.w]}
  - {name: tau_clutch, vr: 122, type: Real, causality: output, variability: continuous, unit: N.m,
     description: "Torque transmitted through the disc stack: exerted by the barrel on the crank, + flexion sense",
     depends_on: [knee.phi, knee.w, barrel.phi, barrel.w]}
  - {name: slip.w, vr: 123, type: Real, causality: output, variability: continuous, unit: rad/s,
     description: "Slip velocity, crank minus barrel (0 while stuck)", depends_on: [barrel.w]}
  - {name: stuck, vr: 124, type: Real, causality: output, variability: continuous, unit: "1",
     description: "1 while the disc stack sticks, 0 while it slips"}
  - {name: plate.x, vr: 125, type: Real, causality: output, variability: continuous, unit: m,
     description: "Pressure-plate position from the retracted stop, + toward the stack"}
  - {name: hall.v, vr: 126, type: Real, causality: output, variability: continuous, unit: V,
     description: "Hall-sensor voltage of the plate magnet: hall.v0 + hall.gain * plate.x, clipped to [0, hall.v_supply]"}
  - {name: normal_force, vr: 127, type: Real, causality: output, variability: continuous, unit: N,
     description: "Normal force on the wafer stack"}
  - {name: tau_capacity, vr: 128, type: Real, causality: output, variability: continuous, unit: N.m,
     description: "Static (break-away) torque capacity mu_s n r_eff F_n; slipping transmits mu_k_ratio times it"}
  - {name: ratio, vr: 129, type: Real, causality: output, variability: continuous, unit: "1",
     description: "Transmission d(crank angle)/d(tibial-link angle) = barrel rad per knee rad when stuck (x 60 worm = shaft-to-knee ratio)",
     depends_on: [barrel.phi]}
  - {name: crank.phi, vr: 130, type: Real, causality: output, variability: continuous, unit: rad,
     description: "Crank (stator) angle in the femoral frame, 0 at full extension of the tibial link, + flexion sense",
     depends_on: [barrel.phi]}
  - {name: crank.w, vr: 131, type: Real, causality: output, variability: continuous, unit: rad/s,
     description: "Crank angular velocity", depends_on: [barrel.w]}
  - {name: tibia.phi, vr: 132, type: Real, causality: output, variability: continuous, unit: rad,
     description: "Tibial-link (brace) angle, + flexion", depends_on: [barrel.phi]}
  - {name: tibia.w, vr: 133, type: Real, causality: output, variability: continuous, unit: rad/s,
     description: "Tibial-link angular velocity", depends_on: [barrel.phi, barrel.w]}
  - {name: motor.i, vr: 134, type: Real, causality: output, variability: continuous, unit: A,
     description: "Flat-motor current"}
  - {name: barrel.J_attached, vr: 135, type: Real, causality: output, variability: continuous, unit: kg.m2,
     description: "Crank-side inertia referred to the barrel while stuck (J_crank + J_tibial / ratio^2), 0 while slipping: for the barrel's integrator",
     depends_on: [barrel.phi]}
  - {name: fourbar.pin_distance, vr: 137, type: Real, causality: output, variability: continuous, unit: m,
     description: "Distance between the four-bar's frontal pins B (femoral) and C (tibial) at the tibial-link angle: the length the knee-angle string potentiometer measures (seed 003 III.D, Fig. 6b; to Sensors.stringpot.length)",
     depends_on: [barrel.phi]}
  - {name: switch_count, vr: 136, type: Integer, causality: output, variability: discrete,
     description: "Number of stick/slip transitions since initialization (counts substep-level switches too)"}

  # ---- calculated parameters
  - {name: r_eff, vr: 160, type: Real, causality: calculatedParameter, variability: fixed, unit: m,
     description: "Effective friction radius derived so that the static capacity at motor.i_nominal equals tau_hold_nominal"}
  - {name: F_n_nominal, vr: 161, type: Real, causality: calculatedParameter, variability: fixed, unit: N,
     description: "Static normal force at motor.i_nominal (screw force minus return spring, stack equilibrium)"}
  - {name: i_engage, vr: 162, type: Real, causality: calculatedParameter, variability: fixed, unit: A,
     description: "Current at which the plate just reaches the stack (no normal force below it)"}
  - {name: plate.m_eq, vr: 163, type: Real, causality: calculatedParameter, variability: fixed, unit: kg,
     description: "Plate mass plus the rotor inertia reflected through the screw, J_rotor (2 pi / pitch)^2"}
  - {name: stack.b, vr: 164, type: Real, causality: calculatedParameter, variability: fixed, unit: N.s/m,
     description: "Contact damping of the stack, 2 zeta sqrt(stack.k m_eq)"}
  - {name: t_release_current, vr: 165, type: Real, causality: calculatedParameter, variability: fixed, unit: s,
     description: "Current decay time constant after a power loss, motor.L / motor.R"}
  - {name: crank.phi_ref, vr: 166, type: Real, causality: calculatedParameter, variability: fixed, unit: rad,
     description: "Geometric crank-arm direction at full extension (the zero of crank.phi), from the anterior horizontal"}
  - {name: i_hold, vr: 167, type: Real, causality: calculatedParameter, variability: fixed, unit: A,
     description: "Motor current whose static plate equilibrium gives the capacity tau_limit (eq. 7 inverted in closed form); the driver's setpoint at engage = 1"}
  - {name: fourbar.pin_d_extension, vr: 168, type: Real, causality: calculatedParameter, variability: fixed, unit: m,
     description: "Frontal pin distance at the extension stop (brace.stop_extension): the string pot's zero (README eq. 13)"}
  - {name: fourbar.pin_d_flexion, vr: 169, type: Real, causality: calculatedParameter, variability: fixed, unit: m,
     description: "Frontal pin distance at the flexion stop (brace.stop_flexion): the string pot's full scale"}
  - {name: fourbar.pin_fit_offset, vr: 170, type: Real, causality: calculatedParameter, variability: fixed, unit: m,
     description: "Least-squares line d = offset + slope x theta of the frontal pin distance over the brace range (uniform weight): its value at theta = 0"}
  - {name: fourbar.pin_fit_slope, vr: 171, type: Real, causality: calculatedParameter, variability: fixed, unit: m/rad,
     description: "Slope of that least-squares line"}
  - {name: fourbar.pin_linearity_error, vr: 172, type: Real, causality: calculatedParameter, variability: fixed, unit: "1",
     description: "Largest knee-angle error of inverting that line, (d - offset) / slope - theta, over the brace range, as a fraction of the range (seed 003 III.D reports 3.3 %)"}
