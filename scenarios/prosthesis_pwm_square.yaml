# Seed 001's prosthesis actuator on the prosthetic shank: a PWM square wave drives the BLDC + 1:22.4
# + 15 mm ball screw + knee lever (Actuator.fmu) against the 3 kg, 350 mm prosthesis (Leg.fmu,
# prosthesis mode) hanging from a fixed vertical thigh. The transmission is rigid: the Actuator
# declares its reflected rotor inertia to the Leg (J_device) and returns the knee torque.
# Used by the coupling-accuracy test: the same run at step_s = 1 ms and 0.05 ms.
name: prosthesis_pwm_square
description: Actuator + prosthetic Leg, PWM +-120 square wave (1 s period), thigh fixed, 5 s
step_s: 0.001
duration: {seconds: 5.0}
# Jacobi: at t_k the Actuator sees the knee state the Leg reached and returns its torque averaged over
# the coming step; both then step from those values. (Gauss-Seidel would hand the Leg the Actuator's
# estimate for the step after.) `pytest -s tests/orchestrator/test_couplings.py` prints the knee error against a
# 0.05 ms run (it must stay under 0.2 deg).
algorithm: {kind: jacobi}

components:
  cmd:
    kind: signals
    outputs:
      pwm: {type: square, unit: "1", high: 120.0, low: -120.0, period_s: 1.0}
  act:
    kind: fmu
    fmu: Actuator
  leg:
    kind: fmu
    fmu: Leg
    parameters:
      mode: prosthesis
      init_from_reference: false
      phi_start: 0.5236   # rad (30 deg): start mid-range
      w_start: 0.0
    inputs:
      thigh.phi: 0.0
      thigh.w: 0.0
      thigh.a: 0.0
      thigh.j: 0.0
      ref.phi: 0.0
      ref.w: 0.0
      ref.a: 0.0
      ref.j: 0.0

connections:
  - cmd.pwm -> act.pwm
  - leg.knee.phi -> act.knee.phi
  - leg.knee.w -> act.knee.w
  - leg.knee.a -> act.knee.a
  - act.knee.tau -> leg.tau_device
  - act.J_reflected -> leg.J_device

# leg.knee.a depends on the device torque and the Actuator's torque on knee.a: an algebraic loop.
# Breaking it at knee.a (the Actuator uses the acceleration of the previous evaluation, only to split
# its torque between rotor and gears) lets the Actuator run before the Leg, on the knee state the
# Leg reached at the end of its step.
break_loops_at:
  - leg.knee.a -> act.knee.a

plots:
  - {name: knee_angle, signals: [leg.knee.phi], unit: deg, title: "Prosthetic knee angle under a PWM square wave"}
  - {name: motor_current, signals: [act.i_motor], title: "Motor current [A]"}
