# The single variable spec of Leg.fmu: fmugen.py turns it into modelDescription.xml and model_vars.h.
# Sign convention of every port: knee angle + = flexion, torque + = flexion direction,
# thigh angle from vertical + = thigh swung forward (hip flexion sense). SI units throughout.
# Winter = D.A. Winter, Biomechanics and Motor Control of Human Movement, 4th ed., Wiley 2009, Table 4.1
# (segment mass, CoM and radius-of-gyration fractions) and Fig. 4.1 (segment lengths as fractions of height).
model:
  name: Leg
  description: >-
    Sagittal shank+foot rigid body about the knee, hanging from a thigh whose motion is an input.
    Human mode adds a muscle moment (recorded moment plus impedance about the recorded trajectory)
    and the external load reconstructed from the reference; prosthesis mode is a driven-thigh rig.
  version: 0.1.0
  h_max: 2.5e-4
  default_experiment: {step_size: 0.001, stop_time: 10.0}

types:
  Mode:
    description: What acts at the knee besides gravity, inertia, passive damping, stops and the device
    items:
      - {name: human, value: 1, description: "muscle moment + reconstructed external load; Winter anthropometry"}
      - {name: prosthesis, value: 2, description: "no muscle, no ground load; prosthesis mass properties"}

variables:
  # ---- structural parameters
  - {name: mode, vr: 1, type: Enumeration, declared_type: Mode, causality: parameter, variability: fixed,
     start: 1, min: 1, max: 2, description: "Knee model: 1 = human, 2 = prosthesis",
     source: "kneecosim issue 2; seed 001 section 3.2 four-bar master-slave rig for prosthesis"}
  - {name: body_mass, vr: 2, type: Real, causality: parameter, variability: fixed, unit: kg, start: 74.3,
     min: 20.0, max: 250.0, description: "Body mass of the subject",
     source: "Fukuchi 2018 WBDS01 subject table (default subject)"}
  - {name: body_height, vr: 3, type: Real, causality: parameter, variability: fixed, unit: m, start: 1.725,
     min: 1.0, max: 2.3, description: "Body height of the subject",
     source: "Fukuchi 2018 WBDS01 subject table (default subject)"}
  - {name: thigh_length_fraction, vr: 4, type: Real, causality: parameter, variability: fixed, unit: "1",
     start: 0.245, min: 0.15, max: 0.35, description: "Hip-to-knee length / body height",
     source: "Winter Fig. 4.1"}
  - {name: shank_length_fraction, vr: 5, type: Real, causality: parameter, variability: fixed, unit: "1",
     start: 0.246, min: 0.15, max: 0.35, description: "Knee-to-ankle length / body height",
     source: "Winter Fig. 4.1"}
  - {name: shank_mass_fraction, vr: 6, type: Real, causality: parameter, variability: fixed, unit: "1",
     start: 0.0465, min: 0.01, max: 0.1, description: "Shank mass / body mass",
     source: "Winter Table 4.1; seed 000 section 2.2.2"}
  - {name: shank_com_fraction, vr: 7, type: Real, causality: parameter, variability: fixed, unit: "1",
     start: 0.433, min: 0.2, max: 0.8, description: "Knee-to-shank-CoM distance / shank length",
     source: "Winter Table 4.1 (proximal)"}
  - {name: shank_rog_knee_fraction, vr: 8, type: Real, causality: parameter, variability: fixed, unit: "1",
     start: 0.528, min: 0.2, max: 0.9, description: "Shank radius of gyration about the knee / shank length",
     source: "Winter Table 4.1 (proximal); seed 000 section 2.2.2"}
  - {name: foot_mass_fraction, vr: 9, type: Real, causality: parameter, variability: fixed, unit: "1",
     start: 0.0145, min: 0.0, max: 0.05, description: "Foot mass / body mass",
     source: "Winter Table 4.1; seed 000 section 2.2.2"}
  - {name: foot_length_fraction, vr: 10, type: Real, causality: parameter, variability: fixed, unit: "1",
     start: 0.152, min: 0.05, max: 0.3, description: "Foot length / body height", source: "Winter Fig. 4.1"}
  - {name: foot_rog_com_fraction, vr: 11, type: Real, causality: parameter, variability: fixed, unit: "1",
     start: 0.475, min: 0.1, max: 0.9, description: "Foot radius of gyration about its CoM / foot length",
     source: "Winter Table 4.1"}
  - {name: ankle_height_fraction, vr: 12, type: Real, causality: parameter, variability: fixed, unit: "1",
     start: 0.039, min: 0.0, max: 0.1,
     description: "Ankle-joint height above the sole / body height; the foot CoM is placed on the shank axis half this far below the ankle",
     source: "Winter Fig. 4.1; CoM placement on the shank axis is an assumption (neutral ankle, rigid foot)"}
  - {name: prosthesis_mass, vr: 13, type: Real, causality: parameter, variability: fixed, unit: kg,
     start: 3.0, min: 0.1, max: 20.0, description: "Mass of the prosthetic shank module (prosthesis mode)",
     source: "seed 001 section 2.2.3 (3 kg)"}
  - {name: prosthesis_length, vr: 14, type: Real, causality: parameter, variability: fixed, unit: m,
     start: 0.35, min: 0.05, max: 1.0, description: "Length of the prosthetic shank module (prosthesis mode)",
     source: "seed 001 section 2.2.3 (350 mm)"}
  - {name: prosthesis_com_fraction, vr: 15, type: Real, causality: parameter, variability: fixed, unit: "1",
     start: 0.4, min: 0.05, max: 1.0, description: "Knee-to-CoM distance / prosthesis length",
     source: "assumption: motor and screw sit near the knee, so the CoM is above mid-length"}
  - {name: prosthesis_rog_knee_fraction, vr: 16, type: Real, causality: parameter, variability: fixed,
     unit: "1", start: 0.5, min: 0.05, max: 1.0,
     description: "Prosthesis radius of gyration about the knee / prosthesis length",
     source: "assumption: between a point mass at the CoM (0.4) and a uniform rod (0.577)"}
  - {name: b_passive, vr: 17, type: Real, causality: parameter, variability: fixed, unit: N.m.s/rad,
     start: 0.1, min: 0.0, max: 50.0, description: "Passive viscous damping of the knee joint",
     source: "assumption: order of the passive knee damping of relaxed subjects (0.05-0.5 N.m.s/rad)"}
  - {name: stop_extension, vr: 18, type: Real, causality: parameter, variability: fixed, unit: rad,
     start: 0.0, min: -0.5, max: 0.5, description: "Hyperextension stop: knee angle below which the stop pushes back",
     source: "kneecosim issue 2 (hyperextension at 0 deg)"}
  - {name: stop_flexion, vr: 19, type: Real, causality: parameter, variability: fixed, unit: rad,
     start: 2.443, min: 0.5, max: 3.0, description: "Flexion stop of the human knee (140 deg)",
     source: "assumption: passive knee flexion range of about 140 deg"}
  - {name: prosthesis_stop_flexion, vr: 20, type: Real, causality: parameter, variability: fixed, unit: rad,
     start: 1.5708, min: 0.5, max: 3.0, description: "Flexion stop of the prosthetic knee (90 deg)",
     source: "seed 001 section 2.2.3 (knee range 0-90 deg)"}
  - {name: k_stop, vr: 21, type: Real, causality: parameter, variability: fixed, unit: N.m/rad,
     start: 1000.0, min: 0.0, max: 1.0e5, description: "Stiffness of both hard stops",
     source: "assumption: 50 N.m of moment penetrates 0.05 rad (2.9 deg)"}
  - {name: b_stop, vr: 22, type: Real, causality: parameter, variability: fixed, unit: N.m.s/rad,
     start: 10.0, min: 0.0, max: 1.0e3,
     description: "Damping of both hard stops (only while in contact, never pulling)",
     source: "assumption: damping ratio about 0.25 with the human shank inertia"}
  - {name: g, vr: 23, type: Real, causality: parameter, variability: fixed, unit: m/s2, start: 9.80665,
     min: 0.0, max: 30.0, description: "Gravitational acceleration", source: "standard gravity (CGPM 1901)"}
  - {name: init_from_reference, vr: 24, type: Boolean, causality: parameter, variability: fixed, start: true,
     description: "Start the knee at ref.phi and ref.w (given at initialization) instead of phi_start, w_start",
     source: "kneecosim convention: replay starts on the recorded trajectory"}
  - {name: phi_start, vr: 25, type: Real, causality: parameter, variability: fixed, unit: rad, start: 0.0,
     min: -0.5, max: 3.0, description: "Initial knee angle when init_from_reference is false",
     source: "user choice"}
  - {name: w_start, vr: 26, type: Real, causality: parameter, variability: fixed, unit: rad/s, start: 0.0,
     min: -50.0, max: 50.0, description: "Initial knee angular velocity when init_from_reference is false",
     source: "user choice"}

  # ---- inputs (held over a communication step; angle, velocity, acceleration and jerk are extrapolated
  #      inside it to third order, so the substeps see kinematics consistent with their derivatives)
  - {name: thigh.phi, vr: 40, type: Real, causality: input, variability: continuous, unit: rad, start: 0.0, required: true,
     description: "Thigh angle from vertical, + forward"}
  - {name: thigh.w, vr: 41, type: Real, causality: input, variability: continuous, unit: rad/s, start: 0.0, required: true,
     description: "Thigh angular velocity (derivative of thigh.phi)"}
  - {name: thigh.a, vr: 42, type: Real, causality: input, variability: continuous, unit: rad/s2, start: 0.0, required: true,
     description: "Thigh angular acceleration (derivative of thigh.w)"}
  - {name: thigh.j, vr: 50, type: Real, causality: input, variability: continuous, unit: rad/s3, start: 0.0,
     description: "Thigh angular jerk (derivative of thigh.a); 0 if unknown (second-order extrapolation)"}
  - {name: ref.phi, vr: 43, type: Real, causality: input, variability: continuous, unit: rad, start: 0.0, required: true,
     description: "Recorded (reference) knee angle, + flexion"}
  - {name: ref.w, vr: 44, type: Real, causality: input, variability: continuous, unit: rad/s, start: 0.0, required: true,
     description: "Reference knee angular velocity (derivative of ref.phi)"}
  - {name: ref.a, vr: 45, type: Real, causality: input, variability: continuous, unit: rad/s2, start: 0.0, required: true,
     description: "Reference knee angular acceleration (derivative of ref.w)"}
  - {name: ref.j, vr: 51, type: Real, causality: input, variability: continuous, unit: rad/s3, start: 0.0,
     description: "Reference knee angular jerk (derivative of ref.a); 0 if unknown (second-order extrapolation)"}
  - {name: ref.tau, vr: 46, type: Real, causality: input, variability: continuous, unit: N.m, start: 0.0,
     description: "Recorded inverse-dynamics knee moment, + flexion (human mode)"}
  - {name: K_h, vr: 47, type: Real, causality: input, variability: continuous, unit: N.m/rad, start: 0.0,
     min: 0.0, max: 1.0e4, description: "Human knee stiffness about the reference trajectory (human mode)"}
  - {name: B_h, vr: 48, type: Real, causality: input, variability: continuous, unit: N.m.s/rad, start: 0.0,
     min: 0.0, max: 500.0, description: "Human knee damping about the reference velocity (human mode)"}
  - {name: J_device, vr: 52, type: Real, causality: input, variability: continuous, unit: kg.m2, start: 0.0,
     min: 0.0, max: 100.0,
     description: "Inertia a device declares at the knee (e.g. a geared rotor, J_rotor*N^2), accelerated by the knee's relative motion"}
  - {name: tau_device, vr: 49, type: Real, causality: input, variability: continuous, unit: N.m, start: 0.0,
     description: "Torque of the assistive device on the shank, + flexion (zero-order hold)"}

  # ---- outputs
  - {name: knee.phi, vr: 60, type: Real, causality: output, variability: continuous, unit: rad,
     description: "Knee angle, + flexion"}
  - {name: knee.w, vr: 61, type: Real, causality: output, variability: continuous, unit: rad/s,
     description: "Knee angular velocity"}
  - {name: knee.a, vr: 62, type: Real, causality: output, variability: continuous, unit: rad/s2,
     description: "Knee angular acceleration", depends_on: [thigh.phi, thigh.w, thigh.a, thigh.j, ref.phi, ref.w,
     ref.a, ref.j, ref.tau, K_h, B_h, J_device, tau_device]}
  - {name: tau_muscle, vr: 63, type: Real, causality: output, variability: continuous, unit: N.m,
     description: "Muscle moment on the shank, + flexion (0 in prosthesis mode)",
     depends_on: [ref.phi, ref.w, ref.a, ref.j, ref.tau, K_h, B_h]}
  - {name: tau_device_applied, vr: 64, type: Real, causality: output, variability: continuous, unit: N.m,
     description: "Device torque acting on the shank over the last step, + flexion", depends_on: [tau_device]}
  - {name: tau_load, vr: 65, type: Real, causality: output, variability: continuous, unit: N.m,
     description: "External load reconstructed from the reference (ground reaction, unmodelled segments), + flexion",
     depends_on: [thigh.phi, thigh.w, thigh.a, thigh.j, ref.phi, ref.w, ref.a, ref.j,
     ref.tau]}
  - {name: tau_passive, vr: 66, type: Real, causality: output, variability: continuous, unit: N.m,
     description: "Passive joint moment: damping and hard stops, + flexion"}
  - {name: shank.phi, vr: 67, type: Real, causality: output, variability: continuous, unit: rad,
     description: "Shank angle from vertical (thigh.phi - knee.phi), + ankle forward of the knee",
     depends_on: [thigh.phi, thigh.w, thigh.a, thigh.j]}
  - {name: E_mech, vr: 68, type: Real, causality: output, variability: continuous, unit: J,
     description: "Kinetic + potential energy of the shank and the declared device inertia (zero hanging at rest under a vertical thigh)",
     depends_on: [thigh.phi, thigh.w, thigh.a, thigh.j, J_device]}

  # ---- calculated parameters (mass properties the equations use)
  - {name: segment.mass, vr: 80, type: Real, causality: calculatedParameter, variability: fixed, unit: kg,
     description: "Mass of the body rotating about the knee"}
  - {name: segment.com, vr: 81, type: Real, causality: calculatedParameter, variability: fixed, unit: m,
     description: "Knee-to-CoM distance along the shank axis"}
  - {name: segment.J_knee, vr: 82, type: Real, causality: calculatedParameter, variability: fixed, unit: kg.m2,
     description: "Moment of inertia about the knee axis"}
  - {name: thigh_length, vr: 83, type: Real, causality: calculatedParameter, variability: fixed, unit: m,
     description: "Hip-to-knee distance (the knee moves on a circle of this radius)"}
