# Seed 003's knee perturbator on a walking leg. The human leg (Leg.fmu, human mode) replays Fukuchi
# WBDS01 T05; the brace's wafer-disc clutch (Clutch.fmu) couples it through the crank, pin-slider,
# four-bar and cuff to the rotor barrel, which the remote drive turns through the 3 m flexible shaft
# and the 60:1 worm gear (FlexShaft.fmu). The clutch engages in stance (its 80 N.m torque limit), the
# drive then imposes a 10 deg flexion perturbation at ~360 deg/s at the knee (3000 rpm at the worm),
# and the clutch releases 70 ms later: engaged only around the perturbation, transparent otherwise
# (seed 003 section III.B).
name: perturbator_walk
description: FlexShaft + Clutch + human Leg, one stance-phase perturbation, 2 strides
step_s: 0.001
duration: {strides: 2}
algorithm: {kind: jacobi}

components:
  gait:
    kind: gait_reference
    trial: {subject: WBDS01, trial: T05, side: R}
  cmd:
    kind: signals
    outputs:
      # clutch engagement: 1 holds Clutch.tau_limit (80 N.m, seed 003); engaged 1.22 .. 1.32 s, in stance
      clutch_engage: {type: pulse, unit: "1", value: 1.0, start_s: 1.22, width_s: 0.10}
      # drive speed: 3000 rpm at the motor for 28 ms, ~10 deg at the knee through ~50:1
      w_drive: {type: pulse, unit: rad/s, value: 314.16, start_s: 1.25, width_s: 0.028}
  flex:
    kind: fmu
    fmu: FlexShaft
  clutch:
    kind: fmu
    fmu: Clutch
  leg:
    kind: fmu
    fmu: Leg
    parameters:
      mode: human
      body_mass: {from: gait.mass_kg}
      body_height: {from: gait.height_m}
      init_from_reference: true
    inputs: {K_h: 30.0, B_h: 1.0}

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
  - cmd.w_drive -> flex.motor.w_cmd
  - cmd.clutch_engage -> clutch.engage
  - flex.barrel.phi -> clutch.barrel.phi
  - flex.barrel.w -> clutch.barrel.w
  - leg.knee.phi -> clutch.knee.phi
  - leg.knee.w -> clutch.knee.w
  - leg.knee.a -> clutch.knee.a
  - clutch.barrel.tau_reaction -> flex.barrel.tau_load
  - clutch.knee.tau -> leg.tau_device

# leg.knee.a depends on the clutch torque; the clutch reads knee.a only to extrapolate the knee inside
# its step (its knee.tau does not depend on it), so the loop is broken there.
break_loops_at:
  - leg.knee.a -> clutch.knee.a

metrics:
  - {kind: rmse, name: knee_deviation_deg, signal: leg.knee.phi, reference: gait.knee.phi, unit: deg}

plots:
  - {name: knee_angle, signals: [leg.knee.phi, gait.knee.phi], unit: deg, title: "Knee angle with one perturbation"}
  - {name: clutch_torque, signals: [clutch.knee.tau, clutch.tau_capacity], title: "Clutch torque at the knee [N.m]"}
