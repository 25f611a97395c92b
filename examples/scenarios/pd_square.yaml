# A lab's scenario: its own PD controller (../lab_controllers/pd.py, found with --controllers) moves a
# 0.05 kg·m² inertia (kneecosim's Inertia FMU) through a 0.2 rad square reference. The disturbance torque
# is a seeded multisine, off (amplitude 0) unless a test or `--set dist.outputs.tau.amplitude=...` turns it on.
#
#   kneecosim run examples/scenarios/pd_square.yaml --controllers examples/lab_controllers --out /tmp/pd_square
name: pd_square
step_s: 0.001
duration: {seconds: 1.0}
seed: 7
components:
  ref:
    kind: signals
    outputs:
      phi: {type: square, unit: rad, period_s: 0.5, high: 0.2, low: 0.0}
  dist:
    kind: signals
    outputs:
      tau: {type: multisine, unit: N.m, period_s: 1.0, f_min_hz: 1.0, f_max_hz: 40.0, amplitude: 0.0}
  pd:
    kind: controller
    class: pd:PdPosition
    parameters: {kp: 20.0, kd: 1.5, tau_max: 3.0}
    period_s: 0.001
  body:
    kind: fmu
    fmu: Inertia
    parameters: {J: 0.05}
connections:
  - ref.phi -> pd.ref.phi
  - body.phi -> pd.phi
  - body.w -> pd.w
  - dist.tau -> pd.d
  - pd.tau -> body.tau
metrics:
  - {kind: rmse, name: tracking_rmse, signal: body.phi, reference: ref.phi}
  - {kind: saturation, name: tau_at_limit, signal: pd.tau, limit: 3.0}
