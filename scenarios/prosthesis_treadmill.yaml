# Seed 001's prosthesis on the four-bar master-slave rig (section 3.2): the prosthetic shank (Leg.fmu,
# prosthesis mode, 3 kg, 350 mm) hangs from a mechanical thigh driven by the subject's recorded thigh
# motion. The thigh IMU and the 12-bit knee encoder (Sensors.fmu) feed the hip-feature state machine
# (100 Hz) and the speed-limited PID (1 kHz), which drives the BLDC + 1:22.4 + 15 mm ball screw
# (Actuator.fmu). The subject's recorded knee is the reference (seed 001 Table 3, Fig. 18): RMSE overall and
# per phase, raw and with one constant offset removed, over strides 2-10 (the FSM learns the hip features
# in the first stride). The PID keeps KneePid's defaults, the "paper-style" PID (seed 001 gives no gains):
# `kneecosim analyze scenarios/prosthesis_treadmill.yaml` reports its margins and a retuned one.
# Run: kneecosim run scenarios/prosthesis_treadmill.yaml
# Speeds: kneecosim sweep scenarios/sweeps/prosthesis_speeds.yaml
name: prosthesis_treadmill
description: Seed 001 four-bar rig, Fukuchi WBDS01 T01 (0.49 m/s), FSM + PID + actuator, 10 strides
step_s: 0.001
duration: {strides: 10}
algorithm: {kind: jacobi}
seed: 0

components:
  gait:
    kind: gait_reference
    trial: {subject: WBDS01, trial: T01, side: R}
  fsm:
    kind: controller
    class: controllers.prosthesis.state_machine:ProsthesisStateMachine
    period_s: 0.01
    parameters: {pwm_max: {from: act.pwm_full_scale}}   # M_lim never exceeds the driver's full scale
  pid:
    kind: controller
    class: controllers.prosthesis.pid:KneePid
    parameters: {pwm_max: {from: act.pwm_full_scale}}
  act: {kind: fmu, fmu: Actuator}
  leg:
    kind: fmu
    fmu: Leg
    parameters: {mode: prosthesis, init_from_reference: true}
    # ref.tau, K_h, B_h act in human mode only: they keep their start values (0)
  sensors:
    kind: fmu
    fmu: Sensors
    # tilt filter time constant: scenarios/README.md gives its error against the thigh angle for 0.5, 1 and 2 s
    # and the command that measures it; it starts settled, as on a prosthesis switched on before walking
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
  - sensors.imu.tilt -> fsm.thigh.phi
  - sensors.imu.gyro -> fsm.thigh.w
  - fsm.knee_target -> pid.knee_target
  - fsm.speed_limit -> pid.speed_limit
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
  - {kind: saturation, name: pwm_at_limit, signal: pid.pwm, limit: fsm.speed_limit, gait: gait, strides: [2, 10]}

plots:
  - {name: fig18, unit: deg, strides: [7, 10], shade_stance: gait,
     panels: [[gait.thigh.phi, sensors.imu.tilt], [gait.knee.phi, leg.knee.phi, fsm.knee_target]],
     title: "Thigh (hip) angle, subject's knee and prosthetic knee (seed 001 Fig. 18 style)"}
  - {name: fsm_state, signals: [fsm.state], strides: [7, 10], shade_stance: gait,
     title: "FSM state (0 stance, 1 swing flexion, 2 swing extension); grey: subject's stance"}
  - {name: knee_angle, signals: [leg.knee.phi, gait.knee.phi], unit: deg,
     title: "Prosthetic knee vs subject's knee, whole run"}
  - {name: actuator, panels: [[pid.pwm, fsm.speed_limit], [act.i_motor]], strides: [7, 10], shade_stance: gait,
     title: "PWM command, speed limit and motor current"}
