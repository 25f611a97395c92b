/* Actuator.fmu: brushless motor on a PWM amplifier with current limit, gearbox + timing pulley, ball
 * screw and a knee lever (slider-crank) - the drivetrain of seed 001 section 2.2.3. Equations and their
 * derivation: fmus/Actuator/README.md (equation numbers below refer to it).
 *
 * The transmission is rigid, so the knee angle fixes the motor angle: the knee motion is an input
 * (from Leg.fmu), the rotor inertia is declared to Leg as J_reflected (J_m N(theta)^2 seen through
 * the mesh efficiency), and the only continuous state is the motor current x[0] = i. */
#include <math.h>

#include "model_api.h"

#define TWO_PI 6.283185307179586

/* ---------------------------------------------------------------- knee kinematics */

typedef struct {
    double phi, w, a;
} Knee;

/* Knee angle and velocity at s seconds into the step, from the inputs given at its start
 * (second-order extrapolation with the acceleration input, as Leg does with its inputs). */
static Knee knee_at(const ModelData *d, double s) {
    double a = REAL(d, knee_a);
    Knee k = {REAL(d, knee_phi) + s * (REAL(d, knee_w) + 0.5 * a * s), REAL(d, knee_w) + a * s, a};
    return k;
}

/* ---------------------------------------------------------------- slider-crank geometry (eq. 1) */

typedef struct {
    double s;  /* screw length, pivot to nut joint, m */
    double r;  /* moment arm ds/dtheta, m */
    double dr; /* dr/dtheta, m/rad */
} Lever;

/* The nut joint sits on a lever of length l fixed to the thigh side, at angle alpha = alpha0 + theta
 * from the normal to the shank axis; the screw pivots on the shank axis at distance p below the knee.
 * s^2 = l^2 + p^2 + 2 l p sin(alpha), and the moment arm of the screw line about the knee is
 * r = ds/dtheta = l p cos(alpha) / s (perpendicular distance of the knee axis from the screw line). */
static Lever lever_at(const ModelData *d, double theta) {
    double l = REAL(d, lever_length), p = REAL(d, pivot_distance);
    double alpha = REAL(d, lever_angle_straight) + theta;
    double sa = sin(alpha), ca = cos(alpha);
    Lever g;
    g.s = sqrt(l * l + p * p + 2.0 * l * p * sa);
    g.r = l * p * ca / g.s;
    g.dr = -(l * p * sa + g.r * g.r) / g.s;
    return g;
}

static double screw_length_straight(const ModelData *d) { return lever_at(d, 0.0).s; }

/* Motor radians per metre of nut travel: gear_ratio turns of the motor per screw turn, one lead of
 * nut travel per screw turn. N(theta) = screw_factor * r(theta) (eq. 2). */
static double screw_factor(const ModelData *d) {
    return REAL(d, gear_ratio) * TWO_PI / REAL(d, lead);
}

/* ---------------------------------------------------------------- drive (eqs. 3-9) */

typedef struct {
    double N, dN;        /* total ratio and its slope, rad/rad and 1/rad */
    double x, x_dot, r;  /* nut position, nut velocity, moment arm */
    double w_m;          /* motor speed, rad/s */
    double v_cmd, v;     /* commanded and applied terminal voltage, V */
    int limited;         /* current limit active */
    double di;           /* di/dt, A/s */
    double friction;     /* motor friction torque, N.m */
    double tau_net;      /* k_t i - friction, the motor's torque on its own rotor and the gearbox, N.m */
    double tau_mesh;     /* torque the rotor hands to the gearbox, tau_net - J_m dw_m/dt, N.m */
    double eta_sigma;    /* transmission factor eta^sigma */
    double F_stop;       /* nut end-stop force, N */
    double J_geo, dJ;    /* lossless reflected inertia J_m N^2 and its slope */
    double J_decl;       /* inertia declared to Leg, eta^sigma J_geo */
    double tau_knee;     /* torque sent to Leg's tau_device (besides the declared inertia), N.m */
    double P_trans;      /* transmission loss, W */
} Drive;

/* Amplifier (eq. 4): the commanded voltage, lowered while |i| is at the limit. At the limit the
 * voltage is the one that holds i there, e + R I_max, plus a correction R (I_max - i) that pulls i
 * back with time constant L/(2R): a current loop as fast as the motor's own electrical pole, which
 * adds no stiffness beyond it. Never beyond the supply. */
static double amplifier(const ModelData *d, double i, double e, double v_cmd, int *limited) {
    double R = REAL(d, R), I_max = REAL(d, I_max), V_s = REAL(d, V_supply);
    double v_hi = e + R * (2.0 * I_max - i);
    double v_lo = e - R * (2.0 * I_max + i);
    double v = v_cmd;
    *limited = 0;
    if (v > v_hi) {
        v = v_hi;
        *limited = 1;
    } else if (v < v_lo) {
        v = v_lo;
        *limited = 1;
    }
    return fmin(V_s, fmax(-V_s, v));
}

static Drive drive_at(const ModelData *d, double i, Knee k) {
    Drive o;
    Lever g = lever_at(d, k.phi);
    double K = screw_factor(d), eps = REAL(d, w_eps);
    o.r = g.r;
    o.N = K * g.r;
    o.dN = K * g.dr;
    o.x = g.s - screw_length_straight(d);
    o.x_dot = g.r * k.w;
    o.w_m = o.N * k.w;

    /* Motor (eq. 3): L di/dt = v - R i - k_e w_m with k_e = k_t in SI. */
    double e = REAL(d, k_t) * o.w_m;
    o.v_cmd = REAL(d, pwm) / REAL(d, pwm_full_scale) * REAL(d, V_supply);
    o.v = amplifier(d, i, e, o.v_cmd, &o.limited);
    o.di = (o.v - REAL(d, R) * i - e) / REAL(d, L);

    /* Friction (eq. 5): Coulomb regularized by tanh over w_eps, plus viscous. */
    double sw = tanh(o.w_m / eps);
    o.friction = REAL(d, tau_coulomb) * sw + REAL(d, b_viscous) * o.w_m;
    o.tau_net = REAL(d, k_t) * i - o.friction;

    /* Rotor inertia (eq. 6): the rotor turns at N(theta) w, so its kinetic energy is 1/2 J_geo w^2
     * with J_geo = J_m N^2 and J_geo' = 2 J_m N N'. */
    double Jm = REAL(d, J_rotor_total);
    o.J_geo = Jm * o.N * o.N;
    o.dJ = 2.0 * Jm * o.N * o.dN;

    /* Efficiency on the mesh torque (eq. 7). The gearbox carries what the motor torque leaves after
     * accelerating its own rotor, tau_mesh = tau_net - J_m (N a + N' w^2), with the knee acceleration
     * a from Leg (knee.a). With sigma the sign of the mesh power (+1: the motor drives the load, -1:
     * the load back-drives the rotor) the shank equation J_leg a = F + N eta^sigma tau_mesh reads
     * (J_leg + eta^sigma J_geo) a = F + eta^sigma (N tau_net - 1/2 J_geo' w^2): Leg gets the
     * inertia J_decl and the torque tau_knee. tanh over w_eps and tau_eps keeps sigma smooth. */
    o.tau_mesh = o.tau_net - Jm * (o.N * k.a + o.dN * k.w * k.w);
    double sigma = sw * tanh(o.tau_mesh / REAL(d, tau_eps));
    o.eta_sigma = exp(sigma * log(REAL(d, eta_gear) * REAL(d, eta_screw)));
    o.J_decl = o.eta_sigma * o.J_geo;
    o.P_trans = (1.0 - o.eta_sigma) * o.tau_mesh * o.w_m;

    /* Nut end stops (eq. 8): one-sided spring-dampers that push and never pull. They act between
     * nut and screw housing, not through the threads, so no efficiency applies. */
    double kn = REAL(d, k_nut), bn = REAL(d, b_nut);
    o.F_stop = 0.0;
    if (o.x < REAL(d, nut_x_min)) {
        o.F_stop = fmax(0.0, kn * (REAL(d, nut_x_min) - o.x) - bn * o.x_dot);
    } else if (o.x > REAL(d, nut_x_max)) {
        o.F_stop = fmin(0.0, kn * (REAL(d, nut_x_max) - o.x) - bn * o.x_dot);
    }
    o.tau_knee = o.eta_sigma * (o.N * o.tau_net - 0.5 * o.dJ * k.w * k.w) + o.F_stop * g.r;
    return o;
}

/* ---------------------------------------------------------------- hooks */

/* Motor no-load speed at V_supply: k_t (V - k_t w)/R = friction(w), by Newton from V/k_t. */
static double no_load_speed(const ModelData *d) {
    double kt = REAL(d, k_t), R = REAL(d, R), V = REAL(d, V_supply), eps = REAL(d, w_eps);
    double w = V / kt;
    for (int it = 0; it < 50; ++it) {
        double th = tanh(w / eps);
        double f = kt * (V - kt * w) / R - REAL(d, tau_coulomb) * th - REAL(d, b_viscous) * w;
        double df = -kt * kt / R - REAL(d, tau_coulomb) * (1.0 - th * th) / eps - REAL(d, b_viscous);
        double step = f / df;
        w -= step;
        if (fabs(step) < 1e-12 * (1.0 + fabs(w))) {
            break;
        }
    }
    return w;
}

fmi2Status model_initialize(ModelInstance *m, int reset_states) {
    ModelData *d = &m->d;
    double alpha0 = REAL(d, lever_angle_straight);
    /* The moment arm r = l p cos(alpha)/s must keep its sign over the knee range 0-90 deg, i.e. the
     * lever must not pass its dead point (alpha = +-90 deg). */
    if (!(cos(alpha0) > 0.0 && cos(alpha0 + 0.25 * TWO_PI) > 0.0)) {
        fmu_log(m, LOG_STATUS_ERROR, fmi2Error,
                "Actuator: lever_angle_straight = %g rad puts the lever through its dead point within "
                "0-90 deg of knee flexion (need -pi/2 < alpha0 < 0).",
                alpha0);
        return fmi2Error;
    }
    if (!(REAL(d, nut_x_min) < REAL(d, nut_x_max))) {
        fmu_log(m, LOG_STATUS_ERROR, fmi2Error,
                "Actuator: nut end stops crossed: nut_x_min = %g m must lie below nut_x_max = %g m.",
                REAL(d, nut_x_min), REAL(d, nut_x_max));
        return fmi2Error;
    }
    REAL(d, J_rotor_total) = REAL(d, J_rotor) + REAL(d, J_gear);
    REAL(d, tau_electrical) = REAL(d, L) / REAL(d, R);
    REAL(d, eta_total) = REAL(d, eta_gear) * REAL(d, eta_screw);
    REAL(d, w_noload) = no_load_speed(d);
    /* Reported at the nominal knee angle; the same arithmetic as the output ratio and as
     * plants/knee_drive_linear.py's pwm_per_knee_speed, so the numbers agree to the last bit. */
    REAL(d, ratio_nominal) = screw_factor(d) * lever_at(d, REAL(d, phi_nominal)).r;
    REAL(d, pwm_per_knee_speed) = REAL(d, k_t) * REAL(d, ratio_nominal) / (REAL(d, V_supply) / REAL(d, pwm_full_scale));
    if (reset_states) {
        d->x[0] = REAL(d, i_start);
        d->p.limited = 0;
        d->p.nut_contact = 0;
        d->p.h_last = 0.0;
    }
    return fmi2OK;
}

void model_derivatives(const ModelInstance *m, double t, const double *x, double *dx) {
    const ModelData *d = &m->d;
    Drive o = drive_at(d, x[0], knee_at(d, t - d->step_start));
    dx[0] = o.di;
}

/* Mean knee torque and declared inertia over the coming communication step (README, "Coupling").
 * The current and the integrals q, qJ are integrated ahead with classic RK4 from the present state,
 * with the PWM held and the knee moving as the inputs say. s0 is how far the present time lies past
 * the point where the inputs were given: 0 when the master set them at this communication point,
 * the last step when it reads the outputs first (a Jacobi master). Only with fresh inputs is the
 * velocity extrapolated with knee.a; otherwise knee.a is a step older still, and feeding it forward
 * through the electrical damping k_t k_e N^2 / R makes the torque ring at 1 ms (measured, README).
 * State and inputs are left untouched. */
typedef struct {
    double tau, J;
} Ahead;

static Ahead mean_ahead(const ModelData *d, double i0, double s0, double horizon) {
    long n = (long)ceil(horizon / REAL(d, solver_h_max) - 1e-9);
    if (n < 1) {
        n = 1;
    }
    double A = s0 > 0.0 ? 0.0 : REAL(d, knee_a); /* acceleration used to extrapolate the velocity */
    double phi0 = REAL(d, knee_phi) + REAL(d, knee_w) * s0, w0 = REAL(d, knee_w), a_in = REAL(d, knee_a);
    double h = horizon / (double)n, i = i0, q = 0.0, qJ = 0.0;
    for (long j = 0; j < n; ++j) {
        double sa = h * (double)j, sb = sa + 0.5 * h, sc = sa + h;
        Knee ka = {phi0 + sa * (w0 + 0.5 * A * sa), w0 + A * sa, a_in};
        Knee kb = {phi0 + sb * (w0 + 0.5 * A * sb), w0 + A * sb, a_in};
        Knee kc = {phi0 + sc * (w0 + 0.5 * A * sc), w0 + A * sc, a_in};
        Drive o1 = drive_at(d, i, ka);
        Drive o2 = drive_at(d, i + 0.5 * h * o1.di, kb);
        Drive o3 = drive_at(d, i + 0.5 * h * o2.di, kb);
        Drive o4 = drive_at(d, i + h * o3.di, kc);
        i += h / 6.0 * (o1.di + 2.0 * o2.di + 2.0 * o3.di + o4.di);
        q += h / 6.0 * (o1.tau_knee + 2.0 * o2.tau_knee + 2.0 * o3.tau_knee + o4.tau_knee);
        qJ += h / 6.0 * (o1.J_decl + 2.0 * o2.J_decl + 2.0 * o3.J_decl + o4.J_decl);
    }
    Ahead out = {q / horizon, qJ / horizon};
    return out;
}

void model_outputs(ModelInstance *m) {
    ModelData *d = &m->d;
    double i = d->x[0];
    Knee k = knee_at(d, d->time - d->step_start);
    Drive o = drive_at(d, i, k);
    double horizon = d->p.h_last > 0.0 ? d->p.h_last : REAL(d, H_first);
    if (INT(d, average_torque) && horizon > 0.0) {
        Ahead mean = mean_ahead(d, i, d->time - d->step_start, horizon);
        REAL(d, knee_tau) = mean.tau;
        REAL(d, J_reflected) = mean.J;
    } else {
        REAL(d, knee_tau) = o.tau_knee;
        REAL(d, J_reflected) = o.J_decl;
    }
    REAL(d, tau_instant) = o.tau_knee;
    REAL(d, J_instant) = o.J_decl;
    REAL(d, J_rotor_at_knee) = o.J_geo;
    REAL(d, dJ_dphi) = o.dJ;
    REAL(d, i_motor) = i;
    REAL(d, w_motor) = o.w_m;
    REAL(d, v_terminal) = o.v;
    REAL(d, current_limited) = o.limited ? 1.0 : 0.0;
    REAL(d, nut_x) = o.x;
    REAL(d, nut_v) = o.x_dot;
    REAL(d, nut_force) = o.eta_sigma * o.N * o.tau_mesh / o.r + o.F_stop;
    REAL(d, lever_arm) = o.r;
    REAL(d, ratio) = o.N;
    REAL(d, knee_echo_phi) = k.phi;
    REAL(d, knee_echo_w) = k.w;
    REAL(d, tau_motor) = REAL(d, k_t) * i;
    REAL(d, tau_friction) = o.friction;
    REAL(d, tau_mesh) = o.tau_mesh;
    REAL(d, tau_stop) = o.F_stop * o.r;
    REAL(d, tau_shank) = o.eta_sigma * o.N * o.tau_mesh + o.F_stop * o.r;
    REAL(d, eta_applied) = o.eta_sigma;
    /* Power balance (eq. 9): P_elec = d/dt(L i^2/2) + P_loss + d/dt(J_geo w^2/2)
     * + (tau_shank - tau_stop) w. */
    REAL(d, P_elec) = o.v * i;
    REAL(d, P_mech) = REAL(d, tau_shank) * k.w;
    REAL(d, P_loss) = REAL(d, R) * i * i + o.friction * o.w_m + o.P_trans;
}

fmi2Status model_step_end(ModelInstance *m, double t) {
    ModelData *d = &m->d;
    d->p.h_last = t - d->step_start;
    Drive o = drive_at(d, d->x[0], knee_at(d, t - d->step_start));
    if (o.limited != d->p.limited) {
        fmu_log(m, LOG_EVENTS, fmi2OK, "t = %.6f s: amplifier current limit %s (i = %.3f A).", t,
                o.limited ? "engaged" : "released", d->x[0]);
        d->p.limited = o.limited;
    }
    int contact = o.x < REAL(d, nut_x_min) ? -1 : (o.x > REAL(d, nut_x_max) ? 1 : 0);
    if (contact != d->p.nut_contact) {
        fmu_log(m, LOG_EVENTS, fmi2OK, "t = %.6f s: nut %s (x = %.5f m).", t,
                contact == 0 ? "left its end stop" : (contact < 0 ? "hit the retracted end stop" : "hit the extended end stop"),
                o.x);
        d->p.nut_contact = contact;
    }
    return fmi2OK;
}
