/* Sensors.fmu: four sampled sensors with a one-sample latency (README.md). Nothing here is
 * continuous: each sensor is a channel with an integer sample clock, a noise stream, the last
 * reading taken and the reading on the outputs. */
#include <math.h>
#include <stdint.h>

#include "model_api.h"

/* A sample instant k / rate closer than this (in sample periods) to a step boundary counts as on
 * it, so that communication points such as 0.1 + 0.1 + 0.1 land on their instants. */
#define SAMPLE_TOL 1e-6
#define STANDARD_GRAVITY 9.80665 /* the "g" of the MPU6050's LSB/g */
#define DEG 0.017453292519943295 /* rad per degree */
#define TWO_PI 6.283185307179586

/* ---------------------------------------------------------------- noise: splitmix64 + xoshiro256** */

/* splitmix64 step: spreads a seed over 64 bits, used only to fill the xoshiro state. */
static uint64_t splitmix64(uint64_t *x) {
    uint64_t z = (*x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static uint64_t rotl64(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

/* xoshiro256** (Blackman and Vigna 2018): 256 bits of state, period 2^256 - 1. */
static uint64_t rng_next(Rng *r) {
    uint64_t *s = r->s;
    uint64_t out = rotl64(s[1] * 5u, 7) * 9u;
    uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl64(s[3], 45);
    return out;
}

/* One stream per sensor: the seed mixed with the channel number, so that the noise of one sensor
 * does not depend on the rates or settings of the others. */
static void rng_seed(Rng *r, uint64_t seed, int stream) {
    uint64_t x = seed ^ ((uint64_t)(stream + 1) * 0xD1B54A32D192ED03ull);
    for (int k = 0; k < 4; ++k) {
        r->s[k] = splitmix64(&x);
    }
    if ((r->s[0] | r->s[1] | r->s[2] | r->s[3]) == 0u) {
        r->s[0] = 1u; /* the all-zero state is the one fixed point */
    }
    r->spare = 0.0;
    r->has_spare = 0;
}

/* Uniform on [0, 1) from the top 53 bits. */
static double rng_uniform(Rng *r) { return (double)(rng_next(r) >> 11) * 0x1.0p-53; }

/* Standard normal deviate by Box-Muller; the second of each pair is kept for the next call. */
static double rng_normal(Rng *r) {
    if (r->has_spare) {
        r->has_spare = 0;
        return r->spare;
    }
    double u1 = 1.0 - rng_uniform(r); /* (0, 1]: the logarithm stays finite */
    double u2 = rng_uniform(r);
    double radius = sqrt(-2.0 * log(u1));
    r->spare = radius * sin(TWO_PI * u2);
    r->has_spare = 1;
    return radius * cos(TWO_PI * u2);
}

/* ---------------------------------------------------------------- converters */

/* Mid-tread ADC: nearest code, clipped to [lo, hi]; returns the code. */
static double adc_code(double x, double lsb, double lo, double hi) {
    double c = floor(x / lsb + 0.5);
    return c < lo ? lo : (c > hi ? hi : c);
}

static double clamp(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }

/* ---------------------------------------------------------------- parameters of each channel */

static double rate_of(const ModelData *d, int c) {
    switch (c) {
    case CH_ENCODER:
        return REAL(d, encoder_rate);
    case CH_IMU:
        return REAL(d, imu_rate);
    case CH_STRINGPOT:
        return REAL(d, stringpot_rate);
    default:
        return REAL(d, bridge_rate);
    }
}

static const double GYRO_LSB_PER_DPS[4] = {131.0, 65.5, 32.8, 16.4}; /* MPU6050 section 6.1 */

/* ---------------------------------------------------------------- one reading per sensor */
/* s: time of the sample instant after the step start; the kinematic inputs are extrapolated over
 * it with their derivative inputs (the other inputs are held). first: the reading that stands for
 * the instant before the start (at initialization), where stuck has nothing to repeat. Every
 * reading draws the same number of normal deviates whatever the faults and noise levels, so the
 * noise sequence depends on the seed and the sample index only. */

static void measure_encoder(ModelData *d, Channel *ch, double s, int first) {
    double n = rng_normal(&ch->rng);
    ch->meas.lost = INT(d, encoder_fault_dropout);
    if (!first && INT(d, encoder_fault_stuck)) {
        return;
    }
    double phi = REAL(d, knee_phi) + s * (REAL(d, knee_w) + 0.5 * s * REAL(d, knee_a));
    phi += REAL(d, encoder_noise) * n + REAL(d, encoder_fault_bias);
    double codes = ldexp(1.0, INT(d, encoder_bits));
    double q = REAL(d, encoder_resolution);
    /* Floor: the code of the sector the shaft is in, wrapped to one turn (README eq. 1). */
    double c = floor(phi / q);
    double code = c - codes * floor(c / codes);
    double signed_code = code >= 0.5 * codes ? code - codes : code;
    ch->meas.count = (int)code;
    ch->meas.v[0] = signed_code * q;
}

static void measure_imu(ModelData *d, Channel *ch, double s, int first) {
    ModelPrivate *p = &d->p;
    double n_gyro = rng_normal(&ch->rng), n_x = rng_normal(&ch->rng);
    double n_y = rng_normal(&ch->rng), n_walk = rng_normal(&ch->rng);
    double T = 1.0 / REAL(d, imu_rate);
    /* Bias at this sample, then one step of the rate random walk: variance K^2 T per sample. */
    double bias = REAL(d, imu_gyro_bias) + p->gyro_walk;
    p->gyro_walk += sqrt(REAL(d, imu_gyro_bias_rw_psd) * T) * n_walk;
    ch->meas.lost = INT(d, imu_fault_dropout);
    if (!first && INT(d, imu_fault_stuck)) {
        return; /* the module repeats its last packet; its filter state is that packet's tilt */
    }
    double a = REAL(d, thigh_a);
    double w = REAL(d, thigh_w) + a * s;
    double phi = REAL(d, thigh_phi) + s * (REAL(d, thigh_w) + 0.5 * a * s);
    double r = REAL(d, imu_r_imu), g = REAL(d, imu_g);
    double lsb_g = REAL(d, imu_gyro_lsb), lsb_a = REAL(d, imu_acc_lsb);
    /* README eq. 3-4: specific force at r on a thigh rotating about a fixed hip, sensor axes x up
     * the thigh (toward the hip) and y forward-normal; the gyro reads +thigh.w. */
    double omega = w + bias + REAL(d, imu_gyro_sigma) * n_gyro + REAL(d, imu_fault_bias);
    double fx = g * cos(phi) + r * w * w + REAL(d, imu_acc_sigma) * n_x + REAL(d, imu_fault_bias_acc_x);
    double fy = g * sin(phi) + r * a + REAL(d, imu_acc_sigma) * n_y + REAL(d, imu_fault_bias_acc_y);
    /* 16-bit two's-complement registers: nearest code, saturating at -32768 .. 32767 LSB. */
    double gyro = adc_code(omega, lsb_g, -32768.0, 32767.0) * lsb_g;
    double ax = adc_code(fx, lsb_a, -32768.0, 32767.0) * lsb_a;
    double ay = adc_code(fy, lsb_a, -32768.0, 32767.0) * lsb_a;
    /* Complementary filter (README eq. 5): gyro integrated, pulled toward the accelerometer tilt. */
    double tilt_acc = atan2(ay, ax);
    double alpha = REAL(d, imu_alpha);
    double tilt_first = INT(d, imu_tilt_start_settled) ? phi : tilt_acc;
    double tilt = first ? tilt_first : alpha * (ch->meas.v[3] + T * gyro) + (1.0 - alpha) * tilt_acc;
    ch->meas.v[0] = gyro;
    ch->meas.v[1] = ax;
    ch->meas.v[2] = ay;
    ch->meas.v[3] = tilt;
    ch->meas.v[4] = bias;
    ch->meas.count = 0;
}

static void measure_stringpot(ModelData *d, Channel *ch, double s, int first) {
    double n = rng_normal(&ch->rng);
    ch->meas.lost = INT(d, stringpot_fault_dropout);
    if (!first && INT(d, stringpot_fault_stuck)) {
        return;
    }
    (void)s; /* the pin distance (Clutch.fourbar.pin_distance) has no derivative input: held over the step */
    double dist = REAL(d, stringpot_length) + REAL(d, stringpot_noise) * n + REAL(d, stringpot_fault_bias);
    /* The spool maps [d_min, d_max] onto the full pot range (seed 003 III.D): codes 0 .. 2^N - 1. */
    double lsb = REAL(d, stringpot_lsb);
    double code = adc_code(dist - REAL(d, stringpot_d_min), lsb, 0.0, ldexp(1.0, INT(d, stringpot_bits)) - 1.0);
    double d_meas = REAL(d, stringpot_d_min) + code * lsb;
    ch->meas.count = (int)code;
    ch->meas.v[1] = d_meas;
    /* Linear inversion with the least-squares line (README eq. 7). */
    ch->meas.v[0] = (d_meas - REAL(d, stringpot_fit_offset)) / REAL(d, stringpot_fit_slope);
}

static void measure_bridge(ModelData *d, Channel *ch, double s, int first) {
    (void)s; /* the torque has no derivative input: held over the step */
    double n = rng_normal(&ch->rng);
    ch->meas.lost = INT(d, bridge_fault_dropout);
    if (!first && INT(d, bridge_fault_stuck)) {
        return;
    }
    double sens = REAL(d, bridge_sensitivity), G = REAL(d, bridge_gain), vex = REAL(d, bridge_excitation);
    /* README eq. 8: bridge output plus input-referred noise, amplified, clipped at the rails. */
    double sigma_in = REAL(d, bridge_sigma_v) / G;
    double v_bridge = vex * sens * (REAL(d, crank_tau) + REAL(d, bridge_fault_bias)) + sigma_in * n;
    double v = clamp(G * v_bridge, -REAL(d, bridge_v_supply), REAL(d, bridge_v_supply));
    double half = ldexp(1.0, INT(d, bridge_adc_bits) - 1);
    double lsb = REAL(d, bridge_lsb);
    double code = adc_code(v, lsb, -half, half - 1.0);
    ch->meas.count = (int)code;
    ch->meas.v[0] = v;
    ch->meas.v[1] = code * lsb / REAL(d, bridge_scale);
}

static void measure(ModelData *d, int c, double s, int first) {
    Channel *ch = &d->p.ch[c];
    switch (c) {
    case CH_ENCODER:
        measure_encoder(d, ch, s, first);
        break;
    case CH_IMU:
        measure_imu(d, ch, s, first);
        break;
    case CH_STRINGPOT:
        measure_stringpot(d, ch, s, first);
        break;
    default:
        measure_bridge(d, ch, s, first);
        break;
    }
}

/* The reading taken at the previous instant reaches the outputs; a lost one leaves them as they are. */
static void publish(Channel *ch) {
    if (ch->meas.lost) {
        ch->valid = 0;
    } else {
        ch->pub = ch->meas;
        ch->valid = 1;
    }
}

/* ---------------------------------------------------------------- hooks */

fmi2Status model_initialize(ModelInstance *m, int reset_states) {
    ModelData *d = &m->d;
    REAL(d, encoder_resolution) = TWO_PI / ldexp(1.0, INT(d, encoder_bits));

    /* IMU scale factors (MPU6050 sections 6.1, 6.2) and noise per sample (README eq. 2). */
    double rate = REAL(d, imu_rate), T = 1.0 / rate;
    int fs = INT(d, imu_gyro_fs_sel), afs = INT(d, imu_acc_afs_sel);
    REAL(d, imu_gyro_lsb) = DEG / GYRO_LSB_PER_DPS[fs];
    REAL(d, imu_acc_lsb) = STANDARD_GRAVITY / ldexp(16384.0, -afs);
    REAL(d, imu_gyro_max) = 32767.0 * REAL(d, imu_gyro_lsb);
    REAL(d, imu_acc_max) = 32767.0 * REAL(d, imu_acc_lsb);
    REAL(d, imu_gyro_sigma) = sqrt(REAL(d, imu_gyro_noise_psd) * 0.5 * rate);
    REAL(d, imu_acc_sigma) = sqrt(REAL(d, imu_acc_noise_psd) * 0.5 * rate);
    double tau = REAL(d, imu_tilt_tau), alpha = tau / (tau + T);
    REAL(d, imu_alpha) = alpha;
    /* README eq. 3: the IMU's distance from the hip, anatomy (the Leg's thigh) minus placement. */
    REAL(d, imu_r_imu) = REAL(d, imu_thigh_length) - REAL(d, imu_knee_distance);
    /* README eq. 9: stationary tilt error of the filter driven by white gyro and accelerometer
     * noise (quantization as uniform noise of variance lsb^2/12). */
    double lg = REAL(d, imu_gyro_lsb), la = REAL(d, imu_acc_lsb), g = REAL(d, imu_g);
    double var_g = pow(REAL(d, imu_gyro_sigma), 2) + lg * lg / 12.0;
    double var_tilt_acc = g > 0.0 ? (pow(REAL(d, imu_acc_sigma), 2) + la * la / 12.0) / (g * g) : 0.0;
    REAL(d, imu_tilt_sigma) =
        sqrt((alpha * alpha * T * T * var_g + (1.0 - alpha) * (1.0 - alpha) * var_tilt_acc) / (1.0 - alpha * alpha));

    /* String pot: ADC step over the spool's range (README eq. 6); the curve is the Clutch's four-bar. */
    double pot_span = REAL(d, stringpot_d_max) - REAL(d, stringpot_d_min);
    REAL(d, stringpot_lsb) = pot_span / (ldexp(1.0, INT(d, stringpot_bits)) - 1.0);
    if (!(REAL(d, stringpot_d_max) > REAL(d, stringpot_d_min)) || REAL(d, stringpot_fit_slope) == 0.0) {
        fmu_log(m, LOG_STATUS_ERROR, fmi2Error,
                "Sensors: the string pot needs stringpot.d_max > stringpot.d_min (%g, %g m) and a nonzero "
                "stringpot.fit_slope (%g m/rad).",
                REAL(d, stringpot_d_max), REAL(d, stringpot_d_min), REAL(d, stringpot_fit_slope));
        return fmi2Error;
    }

    /* Bridge: sensitivity from the full-scale design point of seed 003 III.D. */
    double G = REAL(d, bridge_gain), vex = REAL(d, bridge_excitation);
    REAL(d, bridge_sensitivity) = REAL(d, bridge_full_scale_voltage) / (G * vex * REAL(d, bridge_full_scale_torque));
    REAL(d, bridge_scale) = G * vex * REAL(d, bridge_sensitivity);
    REAL(d, bridge_sigma_v) = G * sqrt(REAL(d, bridge_noise_psd) * 0.5 * REAL(d, bridge_rate));
    REAL(d, bridge_lsb) = 2.0 * REAL(d, bridge_adc_range) / ldexp(1.0, INT(d, bridge_adc_bits));

    if (REAL(d, imu_r_imu) < 0.0) {
        fmu_log(m, LOG_STATUS_ERROR, fmi2Error,
                "Sensors: imu.knee_distance %g m puts the IMU above the hip of a %g m thigh (imu.thigh_length).",
                REAL(d, imu_knee_distance), REAL(d, imu_thigh_length));
        return fmi2Error;
    }
    if (REAL(d, bridge_full_scale_voltage) > REAL(d, bridge_v_supply)) {
        fmu_log(m, LOG_STATUS_WARNING, fmi2Warning,
                "Sensors: bridge.full_scale_voltage %g V exceeds bridge.v_supply %g V: the amplifier "
                "saturates below the full-scale torque.",
                REAL(d, bridge_full_scale_voltage), REAL(d, bridge_v_supply));
    }

    if (reset_states) {
        ModelPrivate *p = &d->p;
        p->gyro_walk = 0.0;
        for (int c = 0; c < N_CHANNELS; ++c) {
            Channel *ch = &p->ch[c];
            rng_seed(&ch->rng, (uint64_t)(uint32_t)INT(d, seed), c);
            ch->next_k = (long long)ceil(d->time * rate_of(d, c) - SAMPLE_TOL);
            ch->meas.count = 0;
            for (int j = 0; j < 5; ++j) {
                ch->meas.v[j] = 0.0;
            }
            /* The sensor has been reading the initial inputs: that reading is on the outputs at the
             * start and is what the first sample instant publishes. */
            measure(d, c, 0.0, 1);
            ch->pub = ch->meas;
            ch->valid = !ch->meas.lost;
        }
    }
    return fmi2OK;
}

void model_derivatives(const ModelInstance *m, double t, const double *x, double *dx) {
    (void)m;
    (void)t;
    (void)x;
    (void)dx; /* no continuous state */
}

/* Take every sample whose instant k / rate lies in [t, t + h): publish the previous reading, then
 * read the inputs extrapolated to the instant. The index is an integer, so no time accumulates. */
fmi2Status model_step_begin(ModelInstance *m, double t, double h) {
    ModelData *d = &m->d;
    for (int c = 0; c < N_CHANNELS; ++c) {
        Channel *ch = &d->p.ch[c];
        double rate = rate_of(d, c);
        double last = (t + h) * rate - SAMPLE_TOL;
        while ((double)ch->next_k < last) {
            publish(ch);
            double s = (double)ch->next_k / rate - t;
            measure(d, c, s > 0.0 ? s : 0.0, 0);
            ch->next_k += 1;
        }
    }
    return fmi2OK;
}

/* A sample instant exactly at the step end publishes now (its reading was taken one instant
 * earlier, inside this or an earlier step); the reading of that instant is taken by the next step,
 * from the inputs the master sets there. Publishing again then is idempotent. */
fmi2Status model_step_end(ModelInstance *m, double t) {
    ModelData *d = &m->d;
    for (int c = 0; c < N_CHANNELS; ++c) {
        Channel *ch = &d->p.ch[c];
        if (fabs(t * rate_of(d, c) - (double)ch->next_k) < SAMPLE_TOL) {
            publish(ch);
        }
    }
    return fmi2OK;
}

void model_outputs(ModelInstance *m) {
    ModelData *d = &m->d;
    const Channel *ch = d->p.ch;
    const Reading *enc = &ch[CH_ENCODER].pub, *imu = &ch[CH_IMU].pub;
    const Reading *pot = &ch[CH_STRINGPOT].pub, *br = &ch[CH_BRIDGE].pub;
    REAL(d, encoder_phi) = enc->v[0];
    INT(d, encoder_count) = enc->count;
    INT(d, encoder_valid) = ch[CH_ENCODER].valid;
    REAL(d, imu_gyro) = imu->v[0];
    REAL(d, imu_acc_x) = imu->v[1];
    REAL(d, imu_acc_y) = imu->v[2];
    REAL(d, imu_tilt) = imu->v[3];
    REAL(d, imu_gyro_bias_true) = imu->v[4];
    INT(d, imu_valid) = ch[CH_IMU].valid;
    REAL(d, stringpot_phi) = pot->v[0];
    REAL(d, stringpot_d) = pot->v[1];
    INT(d, stringpot_count) = pot->count;
    INT(d, stringpot_valid) = ch[CH_STRINGPOT].valid;
    REAL(d, bridge_v) = br->v[0];
    REAL(d, bridge_tau) = br->v[1];
    INT(d, bridge_count) = br->count;
    INT(d, bridge_valid) = ch[CH_BRIDGE].valid;
}
