# Frequency-response validation of the knee drive's linear model (plants/knee_drive_linear.py): seed 001's
# prosthesis (Actuator.fmu + Leg.fmu in prosthesis mode, thigh fixed vertical) held at 30 deg by the knee
# PID (KneePid on the encoder, 1 kHz, wired as in prosthesis_treadmill.yaml), with a random-phase odd
# multisine added to the PWM at the plant input (controllers.excitation:PlantInputInjection).
#
# Why closed loop: open loop, the shank hangs on gravity (3.1 N.m/rad net of the lever's ratio change)
# against the back-EMF damping (~330 N.m.s/rad), a 106 s time constant: a held bias PWM cannot keep an operating point and the start-up
# transient leaks into the 0.1 Hz lines for minutes. The PID holds theta0 and damps every transient within a
# period. The plant pwm -> knee angle is estimated from the excitation as instrument,
# P = S_d,theta / S_d,pwm (indirect method), which disturbances entering at the sensor do not bias.
#
# Two choices keep the plant in its linear range (measured, see README "Loop analysis"):
# - the encoder reads 20 bits instead of 12: at 12 bits every count moves the PID's derivative term by
#   Kd q / H = 15 PWM, and with no excitation at all the loop limit-cycles with the current at the
#   amplifier's 10 A limit (README "Loop analysis" gives how often, and the command); the one-sample
#   latency, which the loop model must include, is the same at any resolution;
# - 0.3 PWM per line (25 lines) keeps the motor speed near or below the w_eps = 50 rad/s of the friction and
#   efficiency smoothing, so the plant stays the linear model's.
#
# `kneecosim analyze scenarios/prosthesis_freqresp.yaml` runs it and compares with the model;
# tests/analyses/test_freqresp.py asserts 1 dB / 5 deg / coherence 0.95 from 0.1 Hz to 100 Hz.
name: prosthesis_freqresp
description: Knee drive frequency response, multisine at the PWM, PID-held at 30 deg, thigh vertical
step_s: 0.001
# 2 realizations x 2 periods of 10 s: the first period of each realization is its transient
duration: {seconds: 40.0}
algorithm: {kind: jacobi}
seed: 5

components:
  excitation:
    kind: signals
    outputs:
      d: {type: multisine, unit: "1", period_s: 10.0, f_min_hz: 0.1, f_max_hz: 100.0, lines_per_decade: 10,
          odd_only: true, amplitude: 0.3, slope_db_per_decade: 0.0, realizations: 2, periods_per_realization: 2}
  pid:
    kind: controller
    class: controllers.prosthesis.pid:KneePid
    parameters: {pwm_max: {from: act.pwm_full_scale}}
    # held where the Leg starts (30 deg), with no speed limit below the driver's full scale
    inputs: {knee_target: {from: leg.phi_start}, speed_limit: {from: act.pwm_full_scale}}
  inject:
    kind: controller
    class: controllers.excitation:PlantInputInjection
    parameters: {limit: {from: act.pwm_full_scale}}
  act: {kind: fmu, fmu: Actuator}
  leg:
    kind: fmu
    fmu: Leg
    parameters: {mode: prosthesis, init_from_reference: false, phi_start: 0.5235987755982988, w_start: 0.0}
    inputs: {thigh.phi: 0.0, thigh.w: 0.0, thigh.a: 0.0, thigh.j: 0.0, ref.phi: 0.0, ref.w: 0.0, ref.a: 0.0,
             ref.j: 0.0}
  sensors:
    kind: fmu
    fmu: Sensors
    # the IMU's thigh and g are the Leg's (anatomy); its mounting above the knee is the Sensors' imu.knee_distance
    parameters: {encoder.bits: 20, imu.thigh_length: {from: leg.thigh_length}, imu.g: {from: leg.g}}
    inputs: {thigh.phi: 0.0, thigh.w: 0.0, thigh.a: 0.0}
    # crank.tau and the fault inputs keep their start values (0, no fault): scenario.resolved.yaml lists them

connections:
  - sensors.encoder.phi -> pid.knee.phi
  - pid.pwm -> inject.u
  - excitation.d -> inject.d
  - inject.pwm -> act.pwm
  - leg.knee.phi -> act.knee.phi
  - leg.knee.w -> act.knee.w
  - leg.knee.a -> act.knee.a
  - act.knee.tau -> leg.tau_device
  - act.J_reflected -> leg.J_device
  - leg.knee.phi -> sensors.knee.phi
  - leg.knee.w -> sensors.knee.w
  - leg.knee.a -> sensors.knee.a
break_loops_at:
  - leg.knee.a -> act.knee.a

recording:
  select: [excitation, pid, inject, leg.knee.phi, act.i_motor, act.w_motor]
