# The single variable spec of Sensors.fmu: fmugen.py turns it into modelDescription.xml and model_vars.h.
# Four sampled sensors of the seed devices, each with its own sample rate, a one-sample latency, seeded
# Gaussian noise and fault inputs (README.md: "Faults"). Sign conventions follow Leg: knee angle + = flexion,
# thigh angle from vertical + = thigh swung forward, torque + = flexion direction. SI units throughout.
# MPU6050 = InvenSense MPU-6000/MPU-6050 Product Specification PS-MPU-6000A-00 rev. 3.4 (2013),
# section 6.1 (gyroscope) and 6.2 (accelerometer).
# Noise densities are declared squared (one-sided PSD): FMI 2.0 units have integer base-unit exponents, so
# rad/s/sqrt(Hz) cannot be declared; rad2/s = (rad/s)^2/Hz can. Per-sample standard deviations are the
# calculated parameters *_sigma = sqrt(PSD * rate / 2) (README.md: "Noise bandwidth").
model:
  name: Sensors
  description: >-
    Sampled sensors of the seed devices: 12-bit absolute knee encoder and MPU6050-class thigh IMU with
    a complementary tilt filter (seed 001), string potentiometer across the four-bar's frontal pins and
    strain-gauge bridge on the crank arm (seed 003). Each has its own sample rate, one-sample latency,
    zero-order hold between samples, seeded noise and dropout / stuck / bias fault inputs.
  version: 0.1.0
  default_experiment: {step_size: 0.001, stop_time: 10.0}

variables:
  # ---------------------------------------------------------------- common
  - {name: seed, vr: 1, type: Integer, causality: parameter, variability: fixed, start: 1, min: 0, max: 2147483647,
     description: "Seed of the noise generators (one xoshiro256** stream per sensor, seeded by splitmix64); the noise of a run is a function of the seed and the sample index only",
     source: "assumption: any value; equal seeds give identical runs"}

  # ---------------------------------------------------------------- 1. absolute knee encoder (seed 001)
  - {name: encoder.rate, vr: 10, type: Real, causality: parameter, variability: fixed, unit: Hz, start: 1000.0,
     min: 1.0, max: 100000.0, description: "Sample rate of the knee encoder",
     source: "seed 001 section 2.2.2, Fig. 9: the 1 kHz subroutine collects the encoder and IMU data"}
  - {name: encoder.bits, vr: 11, type: Integer, causality: parameter, variability: fixed, start: 12, min: 8, max: 20,
     description: "Resolution of the absolute encoder: 2^bits codes per turn",
     source: "seed 001 section 2.2.3 (12-bit data output resolution)"}
  - {name: encoder.noise, vr: 12, type: Real, causality: parameter, variability: fixed, unit: rad, start: 0.0,
     min: 0.0, max: 0.1, description: "Std of a Gaussian angle jitter added before quantization (code flicker at transitions)",
     source: "assumption: an absolute encoder returns the same code for the same shaft angle, so its error is the quantization alone"}

  # ---------------------------------------------------------------- 2. thigh IMU, MPU6050 class (seed 001)
  - {name: imu.rate, vr: 20, type: Real, causality: parameter, variability: fixed, unit: Hz, start: 1000.0,
     min: 1.0, max: 8000.0, description: "Sample rate of the IMU (gyroscope, accelerometer and tilt filter)",
     source: "seed 001 section 2.2.2, Fig. 9 (1 kHz data collection); MPU6050 section 6.2: accelerometer output rate up to 1 kHz"}
  - {name: imu.thigh_length, vr: 31, type: Real, causality: parameter, variability: fixed, unit: m, start: 0.422625,
     min: 0.1, max: 1.0, description: "Hip-to-knee length of the thigh that carries the IMU (anatomy: the Leg's value)",
     source: "Leg.thigh_length: scenarios bind it {from: <leg>.thigh_length}; the start value is the Leg's at its defaults (0.245 x 1.725 m, Winter Fig. 4.1) for a Sensors FMU used alone"}
  - {name: imu.knee_distance, vr: 32, type: Real, causality: parameter, variability: fixed, unit: m, start: 0.072625,
     min: 0.0, max: 1.0, description: "Mounting position of the IMU: distance above the knee axis along the thigh (placement); the IMU sits imu.r_imu = imu.thigh_length - imu.knee_distance from the hip",
     source: "seed 001 section 2.2.3: the MPU6050 is mounted on top of the prosthesis's knee part; assumption: 72.6 mm above the knee axis (keeps the former 0.35 m from the hip at the default thigh)"}
  - {name: imu.g, vr: 22, type: Real, causality: parameter, variability: fixed, unit: m/s2, start: 9.80665,
     min: 0.0, max: 20.0, description: "Gravitational acceleration acting on the IMU (the Leg's g)",
     source: "Leg.g: scenarios bind it {from: <leg>.g}; the start value is the Leg's default (standard gravity) for a Sensors FMU used alone"}
  - {name: imu.gyro_fs_sel, vr: 23, type: Integer, causality: parameter, variability: fixed, start: 1, min: 0, max: 3,
     description: "Gyroscope full-scale code FS_SEL: range +-250*2^FS_SEL deg/s, sensitivity 131 / 65.5 / 32.8 / 16.4 LSB/(deg/s)",
     source: "MPU6050 section 6.1; default +-500 deg/s is an assumption: thigh angular velocity in walking peaks near 200-250 deg/s"}
  - {name: imu.acc_afs_sel, vr: 24, type: Integer, causality: parameter, variability: fixed, start: 1, min: 0, max: 3,
     description: "Accelerometer full-scale code AFS_SEL: range +-2*2^AFS_SEL g, sensitivity 16384 / 2^AFS_SEL LSB/g",
     source: "MPU6050 section 6.2; default +-4 g is an assumption: heel-strike transients on the thigh exceed 2 g"}
  - {name: imu.gyro_noise_psd, vr: 25, type: Real, causality: parameter, variability: fixed, unit: rad2/s,
     start: 7.615435e-09, min: 0.0, max: 1.0e-3,
     description: "One-sided PSD of the gyroscope's white rate noise, (rad/s)^2/Hz; the density is its square root",
     source: "MPU6050 section 6.1: rate noise spectral density 0.005 deg/s/sqrt(Hz) at 10 Hz (FS_SEL=0; assumed the same on every range), squared"}
  - {name: imu.acc_noise_psd, vr: 26, type: Real, causality: parameter, variability: fixed, unit: m2/s3,
     start: 1.538726e-05, min: 0.0, max: 1.0,
     description: "One-sided PSD of the accelerometer's white noise on each axis, (m/s2)^2/Hz",
     source: "MPU6050 section 6.2: noise power spectral density 400 ug/sqrt(Hz) at 10 Hz, 1 g = 9.80665 m/s2, squared"}
  - {name: imu.gyro_bias, vr: 27, type: Real, causality: parameter, variability: fixed, unit: rad/s, start: 0.0,
     min: -1.0, max: 1.0, description: "Gyroscope zero-rate offset at the start of the run",
     source: "MPU6050 section 6.1: initial ZRO tolerance +-20 deg/s (0.35 rad/s); assumption: 0 after the usual start-up calibration at rest"}
  - {name: imu.gyro_bias_rw_psd, vr: 28, type: Real, causality: parameter, variability: fixed, unit: rad2/s3,
     start: 3.046174e-12, min: 0.0, max: 1.0,
     description: "Rate random walk of the gyroscope bias: K^2, the bias variance grows by K^2 per second",
     source: "assumption: K = 1e-4 deg/s/sqrt(s), so the bias wanders ~0.001 deg/s in 100 s, the bias instability measured on an MPU6050 (0.0012 deg/s, robotics.stackexchange.com question 8860); the datasheet gives no figure"}
  - {name: imu.tilt_tau, vr: 29, type: Real, causality: parameter, variability: fixed, unit: s, start: 0.5,
     min: 0.001, max: 100.0,
     description: "Time constant of the complementary tilt filter: gyro above 1/(2 pi tau), accelerometer below",
     source: "assumption: the common alpha = 0.98 at 100 Hz (seed 001's knee-angle loop rate, section 2.2.3) is tau = alpha T/(1 - alpha) = 0.49 s"}
  - {name: imu.tilt_start_settled, vr: 30, type: Boolean, causality: parameter, variability: fixed, start: false,
     description: "true: the tilt filter starts at the thigh angle, as a filter that has run while the wearer stood still before t = 0; false: at the first sample's accelerometer tilt",
     source: "design: a run that starts mid-stride (gait replays start at heel strike) would otherwise start the filter from an accelerometer tilt corrupted by the heel-strike thigh acceleration (35° at r_imu = 0.35 m on WBDS01 T01)"}

  # ---------------------------------------------------------------- 3. string potentiometer on the frontal pins (seed 003)
  - {name: stringpot.rate, vr: 40, type: Real, causality: parameter, variability: fixed, unit: Hz, start: 1000.0,
     min: 1.0, max: 100000.0, description: "Sample rate of the string potentiometer ADC",
     source: "assumption: seed 003 section II.B asks for 10 deg perturbations in under 30 ms; 1 kHz gives 30 samples per perturbation"}
  - {name: stringpot.bits, vr: 41, type: Integer, causality: parameter, variability: fixed, start: 12, min: 4, max: 24,
     description: "ADC resolution over the full string stroke (codes 0 .. 2^bits - 1)",
     source: "assumption: a 12-bit microcontroller ADC (the 84 MHz 32-bit Arduino class controller of seed 001 section 2.2.3 has one); seed 003 III.D: the spool uses the pot's full range"}
  - {name: stringpot.noise, vr: 42, type: Real, causality: parameter, variability: fixed, unit: m, start: 2.0e-05,
     min: 0.0, max: 0.01, description: "Std of the electrical noise of the pot reading per sample, as a string displacement",
     source: "assumption: ~1 mV rms wiper and ADC noise on a 3.3 V span (3e-4 of full scale) times the 56 mm stroke of the brace (17 um), rounded up"}
  # The curve is the brace four-bar's (Clutch.fmu, README "String potentiometer"): the Clutch publishes the pin
  # distance as an output and its ends and least-squares line as calculated parameters; a scenario binds the
  # four parameters below {from: <clutch>.fourbar.pin_...}. Start values: the Clutch's at its defaults.
  - {name: stringpot.d_min, vr: 47, type: Real, causality: parameter, variability: fixed, unit: m, start: 0.02202450500661656,
     min: 0.0, max: 1.0, description: "Pin distance at the bottom ADC code (the spool maps [d_min, d_max] onto the full pot range)",
     source: "Clutch.fourbar.pin_d_extension (the brace's extension stop); seed 003 III.D: the spool uses the pot's full range"}
  - {name: stringpot.d_max, vr: 48, type: Real, causality: parameter, variability: fixed, unit: m, start: 0.0783166808679222,
     min: 0.0, max: 1.0, description: "Pin distance at the top ADC code",
     source: "Clutch.fourbar.pin_d_flexion (the brace's 120 deg flexion stop); seed 003 III.D"}
  - {name: stringpot.fit_offset, vr: 49, type: Real, causality: parameter, variability: fixed, unit: m, start: 0.020162906161622616,
     min: -1.0, max: 1.0, description: "Offset a of the calibration line d = a + b theta that the reading is inverted with",
     source: "Clutch.fourbar.pin_fit_offset: the first-order least-squares fit of the analytic pin distance over the brace range (seed 003 III.D, Fig. 6b)"}
  - {name: stringpot.fit_slope, vr: 50, type: Real, causality: parameter, variability: fixed, unit: m/rad, start: 0.028330877321545597,
     min: -1.0, max: 1.0, description: "Slope b of the calibration line (nonzero)",
     source: "Clutch.fourbar.pin_fit_slope (seed 003 III.D, Fig. 6b)"}

  # ---------------------------------------------------------------- 4. strain-gauge full bridge on the crank arm (seed 003)
  - {name: bridge.rate, vr: 60, type: Real, causality: parameter, variability: fixed, unit: Hz, start: 1000.0,
     min: 1.0, max: 100000.0, description: "Sample rate of the torque ADC",
     source: "assumption: as stringpot.rate (30 samples per 30 ms perturbation, seed 003 section II.B)"}
  - {name: bridge.excitation, vr: 61, type: Real, causality: parameter, variability: fixed, unit: V, start: 6.0,
     min: 0.1, max: 24.0, description: "Bridge excitation voltage", source: "seed 003 section III.D (6.0 V)"}
  - {name: bridge.gain, vr: 62, type: Real, causality: parameter, variability: fixed, unit: "1", start: 1000.0,
     min: 1.0, max: 100000.0, description: "Instrumentation amplifier gain", source: "seed 003 section III.D (1000)"}
  - {name: bridge.full_scale_torque, vr: 63, type: Real, causality: parameter, variability: fixed, unit: N.m, start: 80.0,
     min: 1.0, max: 1000.0, description: "Torque at which the amplifier output is the full-scale voltage",
     source: "seed 003 section III.D (80 N.m, the mechanical torque limit of section II.B)"}
  - {name: bridge.full_scale_voltage, vr: 64, type: Real, causality: parameter, variability: fixed, unit: V, start: 5.0,
     min: 0.1, max: 24.0, description: "Amplifier output at the full-scale torque",
     source: "seed 003 section III.D (+-5 V at +-80 N.m)"}
  - {name: bridge.v_supply, vr: 65, type: Real, causality: parameter, variability: fixed, unit: V, start: 6.0,
     min: 0.1, max: 24.0, description: "Amplifier supply: its output saturates at +-v_supply (rail to rail)",
     source: "assumption: the amplifier runs from the +-6 V rail that excites the bridge; rail-to-rail output"}
  - {name: bridge.adc_bits, vr: 66, type: Integer, causality: parameter, variability: fixed, start: 16, min: 4, max: 24,
     description: "Resolution of the bipolar torque ADC (codes -2^(bits-1) .. 2^(bits-1) - 1)",
     source: "assumption: a 16-bit data-acquisition input; seed 003 does not name the converter"}
  - {name: bridge.adc_range, vr: 67, type: Real, causality: parameter, variability: fixed, unit: V, start: 5.0,
     min: 0.1, max: 24.0, description: "ADC input range +-adc_range; inputs beyond clip to the end codes",
     source: "assumption: matched to the +-5 V full-scale output of seed 003 section III.D"}
  - {name: bridge.noise_psd, vr: 68, type: Real, causality: parameter, variability: fixed, unit: V2.s, start: 4.0e-16,
     min: 0.0, max: 1.0e-6,
     description: "One-sided PSD of the input-referred bridge + amplifier noise, V^2/Hz (amplified by the gain)",
     source: "assumption: (20 nV/sqrt(Hz))^2: 8-10 nV/sqrt(Hz) of an INA128-class amplifier at G = 1000 plus 2.4 nV/sqrt(Hz) Johnson noise of a 350 Ohm bridge, doubled for lead pickup"}

  # ---------------------------------------------------------------- inputs: true quantities (Leg port names)
  - {name: knee.phi, vr: 100, type: Real, causality: input, variability: continuous, unit: rad, start: 0.0, required: true,
     description: "True knee angle, + = flexion (read by the encoder and the string pot)"}
  - {name: knee.w, vr: 101, type: Real, causality: input, variability: continuous, unit: rad/s, start: 0.0, required: true,
     description: "True knee angular velocity (extrapolates knee.phi to sample instants inside a step)"}
  - {name: knee.a, vr: 102, type: Real, causality: input, variability: continuous, unit: rad/s2, start: 0.0,
     description: "True knee angular acceleration (extrapolates knee.phi inside a step)"}
  - {name: thigh.phi, vr: 103, type: Real, causality: input, variability: continuous, unit: rad, start: 0.0, required: true,
     description: "True thigh angle from vertical, + = thigh swung forward"}
  - {name: thigh.w, vr: 104, type: Real, causality: input, variability: continuous, unit: rad/s, start: 0.0, required: true,
     description: "True thigh angular velocity"}
  - {name: thigh.a, vr: 105, type: Real, causality: input, variability: continuous, unit: rad/s2, start: 0.0, required: true,
     description: "True thigh angular acceleration (hip fixed)"}
  - {name: stringpot.length, vr: 107, type: Real, causality: input, variability: continuous, unit: m, start: 0.0,
     description: "True distance between the brace four-bar's frontal pins (Clutch.fourbar.pin_distance), held over a step; 0 without a brace (reads the bottom code)"}
  - {name: crank.tau, vr: 106, type: Real, causality: input, variability: continuous, unit: N.m, start: 0.0,
     description: "True torque in the crank arm, + = flexion direction on the shank"}

  # ---------------------------------------------------------------- inputs: faults (sampled at the sample instants)
  - {name: encoder.fault_dropout, vr: 110, type: Boolean, causality: input, variability: discrete, start: false,
     description: "Samples are lost: the output holds its last value and encoder.valid is false"}
  - {name: encoder.fault_stuck, vr: 111, type: Boolean, causality: input, variability: discrete, start: false,
     description: "The encoder repeats its last reading (frozen output, still flagged valid)"}
  - {name: encoder.fault_bias, vr: 112, type: Real, causality: input, variability: discrete, unit: rad, start: 0.0,
     min: -3.2, max: 3.2, description: "Offset added to the shaft angle before quantization (e.g. a slipped magnet)"}
  - {name: imu.fault_dropout, vr: 113, type: Boolean, causality: input, variability: discrete, start: false,
     description: "IMU samples are lost on the link: all IMU outputs hold, imu.valid is false; the sensor-side filter keeps running"}
  - {name: imu.fault_stuck, vr: 114, type: Boolean, causality: input, variability: discrete, start: false,
     description: "The IMU module repeats its last packet: gyro, acc and tilt frozen (filter frozen too), still flagged valid"}
  - {name: imu.fault_bias, vr: 115, type: Real, causality: input, variability: discrete, unit: rad/s, start: 0.0,
     min: -10.0, max: 10.0, description: "Gyroscope offset step added before quantization and saturation"}
  - {name: imu.fault_bias_acc_x, vr: 116, type: Real, causality: input, variability: discrete, unit: m/s2, start: 0.0,
     min: -100.0, max: 100.0, description: "Accelerometer x-axis offset step"}
  - {name: imu.fault_bias_acc_y, vr: 117, type: Real, causality: input, variability: discrete, unit: m/s2, start: 0.0,
     min: -100.0, max: 100.0, description: "Accelerometer y-axis offset step"}
  - {name: stringpot.fault_dropout, vr: 118, type: Boolean, causality: input, variability: discrete, start: false,
     description: "Samples are lost: outputs hold their last value and stringpot.valid is false"}
  - {name: stringpot.fault_stuck, vr: 119, type: Boolean, causality: input, variability: discrete, start: false,
     description: "The pot reading is frozen (e.g. a jammed spool), still flagged valid"}
  - {name: stringpot.fault_bias, vr: 120, type: Real, causality: input, variability: discrete, unit: m, start: 0.0,
     min: -0.1, max: 0.1, description: "Offset of the string displacement (e.g. the string slipped on the spool)"}
  - {name: bridge.fault_dropout, vr: 121, type: Boolean, causality: input, variability: discrete, start: false,
     description: "Samples are lost: outputs hold their last value and bridge.valid is false"}
  - {name: bridge.fault_stuck, vr: 122, type: Boolean, causality: input, variability: discrete, start: false,
     description: "The torque reading is frozen, still flagged valid"}
  - {name: bridge.fault_bias, vr: 123, type: Real, causality: input, variability: discrete, unit: N.m, start: 0.0,
     min: -200.0, max: 200.0, description: "Bridge zero shift as an equivalent torque, added at the bridge (before the gain and the saturations)"}

  # ---------------------------------------------------------------- outputs (held between samples; none has direct feedthrough)
  - {name: encoder.phi, vr: 200, type: Real, causality: output, variability: discrete, unit: rad,
     description: "Measured knee angle: signed code times 2 pi / 2^bits, in [-pi, pi) (floor quantization)"}
  - {name: encoder.count, vr: 201, type: Integer, causality: output, variability: discrete,
     description: "Raw encoder code 0 .. 2^bits - 1 (0 at the straight knee)"}
  - {name: encoder.valid, vr: 202, type: Boolean, causality: output, variability: discrete,
     description: "The published encoder sample arrived (false during dropout)"}
  - {name: imu.gyro, vr: 210, type: Real, causality: output, variability: discrete, unit: rad/s,
     description: "Measured thigh angular velocity about the sagittal-plane normal, + = forward swing"}
  - {name: imu.acc_x, vr: 211, type: Real, causality: output, variability: discrete, unit: m/s2,
     description: "Specific force along the thigh, x from the knee toward the hip (+g standing still)"}
  - {name: imu.acc_y, vr: 212, type: Real, causality: output, variability: discrete, unit: m/s2,
     description: "Specific force across the thigh in the sagittal plane, y forward at a vertical thigh"}
  - {name: imu.tilt, vr: 213, type: Real, causality: output, variability: discrete, unit: rad,
     description: "Complementary-filter estimate of the thigh angle from vertical"}
  - {name: imu.valid, vr: 214, type: Boolean, causality: output, variability: discrete,
     description: "The published IMU sample arrived (false during dropout)"}
  - {name: imu.gyro_bias_true, vr: 215, type: Real, causality: output, variability: discrete, unit: rad/s,
     description: "Ground truth: gyroscope bias (initial + random walk) at the sample the IMU outputs come from"}
  - {name: stringpot.phi, vr: 220, type: Real, causality: output, variability: discrete, unit: rad,
     description: "Knee angle estimate by the linear least-squares inversion of the pin distance"}
  - {name: stringpot.d, vr: 221, type: Real, causality: output, variability: discrete, unit: m,
     description: "Measured frontal pin distance (from the ADC code)"}
  - {name: stringpot.count, vr: 222, type: Integer, causality: output, variability: discrete,
     description: "Raw pot ADC code 0 .. 2^bits - 1"}
  - {name: stringpot.valid, vr: 223, type: Boolean, causality: output, variability: discrete,
     description: "The published pot sample arrived (false during dropout)"}
  - {name: bridge.v, vr: 230, type: Real, causality: output, variability: discrete, unit: V,
     description: "Amplifier output voltage at the sample instant (saturated at +-v_supply)"}
  - {name: bridge.tau, vr: 231, type: Real, causality: output, variability: discrete, unit: N.m,
     description: "Crank-arm torque estimate from the ADC code"}
  - {name: bridge.count, vr: 232, type: Integer, causality: output, variability: discrete,
     description: "Raw bipolar ADC code"}
  - {name: bridge.valid, vr: 233, type: Boolean, causality: output, variability: discrete,
     description: "The published torque sample arrived (false during dropout)"}

  # ---------------------------------------------------------------- calculated parameters
  - {name: encoder.resolution, vr: 300, type: Real, causality: calculatedParameter, variability: fixed, unit: rad,
     description: "Quantization step 2 pi / 2^bits"}
  - {name: imu.gyro_sigma, vr: 301, type: Real, causality: calculatedParameter, variability: fixed, unit: rad/s,
     description: "Std of the gyroscope noise per sample, sqrt(PSD rate/2)"}
  - {name: imu.acc_sigma, vr: 302, type: Real, causality: calculatedParameter, variability: fixed, unit: m/s2,
     description: "Std of the accelerometer noise per sample and axis, sqrt(PSD rate/2)"}
  - {name: imu.gyro_lsb, vr: 303, type: Real, causality: calculatedParameter, variability: fixed, unit: rad/s,
     description: "Gyroscope quantization step"}
  - {name: imu.acc_lsb, vr: 304, type: Real, causality: calculatedParameter, variability: fixed, unit: m/s2,
     description: "Accelerometer quantization step"}
  - {name: imu.gyro_max, vr: 305, type: Real, causality: calculatedParameter, variability: fixed, unit: rad/s,
     description: "Largest gyroscope reading, 32767 LSB"}
  - {name: imu.acc_max, vr: 306, type: Real, causality: calculatedParameter, variability: fixed, unit: m/s2,
     description: "Largest accelerometer reading, 32767 LSB"}
  - {name: imu.alpha, vr: 307, type: Real, causality: calculatedParameter, variability: fixed, unit: "1",
     description: "Complementary filter weight tau / (tau + T)"}
  - {name: imu.tilt_sigma, vr: 308, type: Real, causality: calculatedParameter, variability: fixed, unit: rad,
     description: "Predicted std of the tilt error at rest from white noise and quantization (README eq. 9)"}
  - {name: imu.r_imu, vr: 309, type: Real, causality: calculatedParameter, variability: fixed, unit: m,
     description: "Distance of the IMU from the hip along the thigh, imu.thigh_length - imu.knee_distance (README eq. 3)"}
  - {name: stringpot.lsb, vr: 313, type: Real, causality: calculatedParameter, variability: fixed, unit: m,
     description: "Pin-distance quantization step (d_max - d_min) / (2^bits - 1)"}
  - {name: bridge.sensitivity, vr: 320, type: Real, causality: calculatedParameter, variability: fixed, unit: V/V.N.m,
     description: "Bridge output per excitation volt and N.m: full_scale_voltage / (gain excitation full_scale_torque)"}
  - {name: bridge.scale, vr: 321, type: Real, causality: calculatedParameter, variability: fixed, unit: V/N.m,
     description: "Amplifier output per N.m"}
  - {name: bridge.sigma_v, vr: 322, type: Real, causality: calculatedParameter, variability: fixed, unit: V,
     description: "Std of the noise at the amplifier output per sample, gain sqrt(PSD rate/2)"}
  - {name: bridge.lsb, vr: 323, type: Real, causality: calculatedParameter, variability: fixed, unit: V,
     description: "ADC quantization step 2 adc_range / 2^bits"}
