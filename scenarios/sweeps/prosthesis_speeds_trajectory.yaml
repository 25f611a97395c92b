# The full-trajectory configuration (prosthesis_treadmill_trajectory.yaml) on every shipped Fukuchi trial:
# the same table as prosthesis_speeds.yaml (Table 3-style RMSE per phase against speed, PWM saturation),
# for comparison with seed 001's scheme trial by trial. The template is Winter's normal walking (not a
# Fukuchi subject), so all four subjects are held out.
# Run: kneecosim sweep scenarios/sweeps/prosthesis_speeds_trajectory.yaml [--workers N]
# Writes results/prosthesis_speeds_trajectory/: one folder per point, sweep.csv (with speed_m_s), sweep.png.
name: prosthesis_speeds_trajectory
description: prosthesis_treadmill_trajectory on 4 subjects x 4 speeds
base: ../prosthesis_treadmill_trajectory.yaml
grid:
  gait.trial.trial: [T01, T03, T05, T07]
  gait.trial.subject: [WBDS01, WBDS02, WBDS03, WBDS04]
columns:
  speed_m_s: gait.gait.speed_m_s
  stride_s: gait.gait.stride_s
x: speed_m_s
metrics: [knee_deg_overall, knee_deg_overall_compensated, knee_deg_stance, knee_deg_swing_flexion,
          knee_deg_swing_extension, knee_deg_swing_extension_compensated, pwm_at_limit,
          pwm_at_limit_swing_extension, pwm_at_full_scale]
