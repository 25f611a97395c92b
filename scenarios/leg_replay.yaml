# Default scenario: the human leg replays a recorded treadmill walking trial with no device.
# Leg.fmu (human mode) is driven by the recorded thigh motion and knee reference of Fukuchi 2018
# WBDS01 T05 (1.21 m/s). With zero device torque the reconstructed load makes the recording an
# exact solution, so the simulated knee must follow it; K_h and B_h pull back whatever drifts.
name: leg_replay
description: Fukuchi WBDS01 T05, human knee, no device, 10 strides at 1 kHz
step_s: 0.001
duration: {strides: 10}
seed: 0

components:
  gait:
    kind: gait_reference
    trial: {subject: WBDS01, trial: T05, side: R}
  leg:
    kind: fmu
    fmu: Leg
    parameters:
      mode: human
      body_mass: {from: gait.mass_kg}
      body_height: {from: gait.height_m}
      init_from_reference: true
    inputs:
      # Human knee impedance about the recorded trajectory. Assumption: order of the knee
      # quasi-stiffness in swing (tens of N.m/rad); later scenarios make these phase dependent.
      K_h: 30.0      # N.m/rad
      B_h: 1.0       # N.m.s/rad
      tau_device: 0.0
      J_device: 0.0  # kg.m2: no device

connections:
  - gait.thigh.phi -> leg.thigh.phi
  - gait.thigh.w -> leg.thigh.w
  - gait.thigh.a -> leg.thigh.a
  - gait.thigh.j -> leg.thigh.j
  - gait.knee.phi -> leg.ref.phi
  - gait.knee.w -> leg.ref.w
  - gait.knee.a -> leg.ref.a
  - gait.knee.j -> leg.ref.j
  - gait.knee.tau -> leg.ref.tau

metrics:
  - {kind: rmse, name: knee_rmse_deg, signal: leg.knee.phi, reference: gait.knee.phi, unit: deg, per_stride: true}
  - {kind: rmse, name: knee_rmse_first_stride_deg, signal: leg.knee.phi, reference: gait.knee.phi, unit: deg,
     strides: [0, 1]}

plots:
  - {name: knee_angle, signals: [leg.knee.phi, gait.knee.phi], unit: deg,
     title: "Knee angle: simulated (Leg.fmu) vs recorded (Fukuchi 2018 WBDS01 T05)"}
