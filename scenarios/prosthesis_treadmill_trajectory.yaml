# Beyond seed 001 (issue 5): the same four-bar rig, sensors and actuator as prosthesis_treadmill.yaml, but
# the knee target is a full trajectory - Winter's normal knee angle at the gait phase estimated from the
# thigh IMU's phase portrait (controllers/prosthesis/trajectory_target.py) - and the PID is retuned by the
# loop analysis (kneecosim analyze) with a velocity feedforward. Compare with prosthesis_treadmill.yaml on
# the same trials: kneecosim sweep scenarios/sweeps/prosthesis_speeds_trajectory.yaml
name: prosthesis_treadmill_trajectory
description: Seed 001 four-bar rig, Fukuchi WBDS01 T01 (0.49 m/s), full-trajectory target + retuned PID, 10 strides
step_s: 0.001
duration: {strides: 10}
algorithm: {kind: jacobi}
seed: 0

components:
  gait:
    kind: gait_reference
    trial: {subject: WBDS01, trial: T01, side: R}
  traj:
    kind: controller
    class: controllers.prosthesis.trajectory_target:TrajectoryKneeTarget
    parameters: {pwm_max: {from: act.pwm_full_scale}}
  pid:
    kind: controller
    class: controllers.prosthesis.pid:KneePidFeedforward
    # retuned by `kneecosim analyze` (PM >= 60 deg, GM >= 10 dB, a 5 deg step within the full-scale PWM, at
    # 30 deg knee, thigh vertical): GM 24.7 dB, PM 75.7 deg, crossover 7.1 Hz, bandwidth 9.2 Hz (KneePid's
    # defaults: 2.1 Hz); Kv = the PWM whose voltage matches the back-EMF of a knee speed, the Actuator's
    # calculated parameter pwm_per_knee_speed = k_e N(phi_nominal) / (V_supply / pwm_full_scale) at its
    # phi_nominal = 30 deg, the number analysis.json reports as model.pwm_per_knee_speed_s_per_rad there.
    # tests/orchestrator/test_prosthesis_treadmill.py checks these against the analysis.
    parameters: {Kp: 2725.35, Ki: 12201.2, Kd: 0.0, Kv: {from: act.pwm_per_knee_speed},
                 pwm_max: {from: act.pwm_full_scale}}
  act: {kind: fmu, fmu: Actuator}
  leg:
    kind: fmu
    fmu: Leg
    parameters: {mode: prosthesis, init_from_reference: true}
    # ref.tau, K_h, B_h act in human mode only: they keep their start values (0)
  sensors:
    kind: fmu
    fmu: Sensors
    # tilt filter: 1 s gives 1.7° rms against the thigh angle in walking, 0.5 s 3.0°, 2 s 2.0° (WBDS01 T01);
    # it starts settled, as on a prosthesis switched on before walking
    # the IMU's thigh and g are the Leg's (anatomy); its mounting above the knee is the Sensors' imu.knee_distance
    parameters: {imu.tilt_tau: 1.0, imu.tilt_start_settled: true, imu.thigh_length: {from: leg.thigh_length},
                 imu.g: {from: leg.g}}
    # crank.tau and the fault inputs keep their start values (0, no fault): scenario.resolved.yaml lists them

connections:
  - gait.thigh.phi -> leg.thigh.phi
  - gait.thigh.w -> leg.thigh.w
  - gait.thigh.a -> leg.thigh.a
  - gait.thigh.j -> leg.thigh.j
  - gait.knee.phi -> leg.ref.phi
  - gait.knee.w -> leg.ref.w
  - gait.knee.a -> leg.ref.a
  - gait.knee.j -> leg.ref.j
  - gait.thigh.phi -> sensors.thigh.phi
  - gait.thigh.w -> sensors.thigh.w
  - gait.thigh.a -> sensors.thigh.a
  - leg.knee.phi -> sensors.knee.phi
  - leg.knee.w -> sensors.knee.w
  - leg.knee.a -> sensors.knee.a
  - sensors.imu.tilt -> traj.thigh.phi
  - sensors.imu.gyro -> traj.thigh.w
  - traj.knee_target -> pid.knee_target
  - traj.knee_target_w -> pid.knee_target_w
  - traj.speed_limit -> pid.speed_limit
  - sensors.encoder.phi -> pid.knee.phi
  - pid.pwm -> act.pwm
  - leg.knee.phi -> act.knee.phi
  - leg.knee.w -> act.knee.w
  - leg.knee.a -> act.knee.a
  - act.knee.tau -> leg.tau_device
  - act.J_reflected -> leg.J_device
break_loops_at:
  - leg.knee.a -> act.knee.a

metrics:
  - {kind: rmse, name: knee_rmse_deg, signal: leg.knee.phi, reference: gait.knee.phi, unit: deg, per_stride: true}
  - {kind: gait_phase_rmse, name: knee_deg, signal: leg.knee.phi, reference: gait.knee.phi, gait: gait,
     unit: deg, strides: [2, 10]}
  - {kind: saturation, name: pwm_at_full_scale, signal: pid.pwm, limit: {from: act.pwm_full_scale}, gait: gait,
     strides: [2, 10]}
  - {kind: saturation, name: pwm_at_limit, signal: pid.pwm, limit: traj.speed_limit, gait: gait, strides: [2, 10]}

plots:
  - {name: fig18, unit: deg, strides: [7, 10], shade_stance: gait,
     panels: [[gait.thigh.phi, sensors.imu.tilt], [gait.knee.phi, leg.knee.phi, traj.knee_target]],
     title: "Thigh (hip) angle, subject's knee and prosthetic knee (seed 001 Fig. 18 style)"}
  - {name: phase, signals: [traj.phase, gait.phase], strides: [7, 10], shade_stance: gait,
     title: "Estimated gait phase vs the trial's phase"}
  - {name: knee_angle, signals: [leg.knee.phi, gait.knee.phi], unit: deg,
     title: "Prosthetic knee vs subject's knee, whole run"}
  - {name: actuator, panels: [[pid.pwm, traj.speed_limit], [act.i_motor]], strides: [7, 10], shade_stance: gait,
     title: "PWM command, speed limit and motor current"}
