# Seed 001's scheme on every shipped Fukuchi trial: four subjects, four treadmill speeds each (0.39-1.69 m/s).
# Table 3-style RMSE per phase against speed, with the fraction of time the PWM command sits at its limit
# (the speed limit M_lim, or the driver's full scale) - seed 001 section 4.2's explanation for the growth of the
# swing-extension error with speed. WBDS01 is the subject the FSM threshold ratio was chosen on; the
# other three are held out.
# Run: kneecosim sweep scenarios/sweeps/prosthesis_speeds.yaml [--workers N]
# Writes results/prosthesis_speeds/: one folder per point, sweep.csv (with speed_m_s), sweep.png.
name: prosthesis_speeds
description: prosthesis_treadmill on 4 subjects x 4 speeds
base: ../prosthesis_treadmill.yaml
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
