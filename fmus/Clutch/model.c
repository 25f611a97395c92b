/* Clutch.fmu: wafer-disc clutch between the rotor barrel and the crank arm of the knee perturbator
 * (seed 003 section III.B, Fig. 5), the crank + pin-slider + four-bar transmission to the tibial link
 * (sections III.A, III.C, Fig. 6a) and the cuff between tibial link and shank.
 * Equations and their derivation: fmus/Clutch/README.md (equation numbers in the comments). */
#include <math.h>

#include "model_api.h"

#define TWO_PI 6.283185307179586

/* The kinematics are evaluated on this tibial-link range and extended linearly outside it, so the
 * crank map stays monotonic and invertible for any state (the brace stops keep theta_t in 0-120 deg). */
#define TH_MIN (-0.6)
#define TH_MAX 2.8
/* Intervals of the Simpson quadrature and of the error scan of the frontal-pin line (even). */
#define PIN_FIT_N 2400

/* ------------------------------------------------------------------------------------------------
 * Transmission (README eq. 1-3): crossed four-bar whose coupler is the tibial link, and a crank arm
 * on the clutch axis whose pin runs in a straight slot of the tibial link. Femoral frame: origin at
 * femoral pivot A, x anterior, y proximal, viewed from the lateral side; knee flexion rotates the
 * tibial link clockwise (its direction angle is pitch_tibial - theta). */

typedef struct {
    double psi;  /* geometric crank direction from the anterior horizontal (rad) */
    double dpsi; /* d psi / d theta */
    double arg;  /* cosine argument of the pin constraint (|arg| < 1 when assemblable) */
    double h2;   /* squared half-chord of the four-bar circle intersection (> 0 when assemblable) */
} CrankGeo;

/* Pivots of the four-bar at a tibial-link angle theta (eq. 1): B femoral (A is the origin), C and D tibial. */
typedef struct {
    double alpha;          /* direction D->C of the tibial link */
    double Bx, By, Cx, Cy; /* the frontal (anterior) pins B and C */
    double Dx, Dy, wx, wy; /* D and w = C - D */
    double h2;             /* squared half-chord of the circle intersection (> 0 when assemblable) */
} FourBar;

static FourBar fourbar_pins(const ModelData *d, double th) {
    FourBar f;
    double L1 = REAL(d, fourbar_L1), L2 = REAL(d, fourbar_L2), L3 = REAL(d, fourbar_L3);
    double L4 = REAL(d, fourbar_L4);
    double pf = REAL(d, fourbar_pitch_femoral);
    f.alpha = REAL(d, fourbar_pitch_tibial) - th;
    f.Bx = L1 * cos(pf);
    f.By = L1 * sin(pf);
    f.wx = L3 * cos(f.alpha);
    f.wy = L3 * sin(f.alpha);
    /* C lies on the circle |C - A| = L2 and D = C - w on |D - B| = L4, i.e. |C - (B + w)| = L4 (eq. 1). */
    double cx = f.Bx + f.wx, cy = f.By + f.wy;
    double dist = sqrt(cx * cx + cy * cy);
    double a = (L2 * L2 - L4 * L4 + dist * dist) / (2.0 * dist);
    f.h2 = L2 * L2 - a * a;
    double h = sqrt(fmax(f.h2, 0.0));
    double ux = cx / dist, uy = cy / dist;
    f.Cx = a * ux + h * uy; /* the crossed branch: a u - h perp(u) */
    f.Cy = a * uy - h * ux;
    f.Dx = f.Cx - f.wx;
    f.Dy = f.Cy - f.wy;
    return f;
}

/* Distance between the frontal pins B and C, the string potentiometer's length (README eq. 13). */
static double pin_distance(const ModelData *d, double th) {
    FourBar f = fourbar_pins(d, th);
    return hypot(f.Cx - f.Bx, f.Cy - f.By);
}

static CrankGeo crank_geometry(const ModelData *d, double th) {
    CrankGeo g;
    double L3 = REAL(d, fourbar_L3);
    FourBar f = fourbar_pins(d, th);
    double alpha = f.alpha, Bx = f.Bx, By = f.By;
    double Cx = f.Cx, Cy = f.Cy, Dx = f.Dx, Dy = f.Dy;
    g.h2 = f.h2;
    /* Velocities per unit knee rotation: C turns about A, D about B, the coupler turns at -1. */
    double wdx = L3 * sin(alpha), wdy = -L3 * cos(alpha); /* d w / d theta */
    double pCx = -Cy, pCy = Cx;                          /* perp(C): direction of dC */
    double rBx = Dx - Bx, rBy = Dy - By;
    double lam = (rBx * wdx + rBy * wdy) / (rBx * pCx + rBy * pCy); /* (D - B).dD = 0 */
    double dDx = lam * pCx - wdx, dDy = lam * pCy - wdy;
    /* Pin P = O + l (cos psi, sin psi) on the slot n.(X - D) = e (eq. 2). */
    double nang = alpha + REAL(d, slot_angle);
    double nx = cos(nang), ny = sin(nang), dnx = sin(nang), dny = -cos(nang);
    double l = REAL(d, crank_length);
    double ox = Dx - REAL(d, crank_pivot_x), oy = Dy - REAL(d, crank_pivot_y); /* D - O */
    g.arg = (nx * ox + ny * oy + REAL(d, slot_offset)) / l;
    double darg = (dnx * ox + dny * oy + nx * dDx + ny * dDy) / l;
    double s = sqrt(fmax(1.0 - g.arg * g.arg, 1e-300));
    g.psi = nang - acos(fmax(-1.0, fmin(1.0, g.arg)));
    g.dpsi = -1.0 + darg / s;
    return g;
}

typedef struct {
    double phi; /* crank.phi: phi_ref - psi, + in the flexion sense, 0 at full extension */
    double r;   /* ratio d crank.phi / d theta_t */
} CrankMap;

/* Knee (tibial-link) angle -> crank angle and ratio, extended linearly outside [TH_MIN, TH_MAX]. */
static CrankMap crank_from_knee(const ModelData *d, double th) {
    double tc = fmin(TH_MAX, fmax(TH_MIN, th));
    CrankGeo g = crank_geometry(d, tc);
    CrankMap c;
    c.r = -g.dpsi;
    c.phi = REAL(d, crank_phi_ref) - g.psi + c.r * (th - tc);
    return c;
}

/* d ratio / d theta by a central difference of the analytic ratio (error ~1e-10). */
static double ratio_slope(const ModelData *d, double th) {
    const double e = 1e-5;
    return (crank_from_knee(d, th + e).r - crank_from_knee(d, th - e).r) / (2.0 * e);
}

/* Crank angle -> knee angle: Newton on the monotonic crank map from a guess (README eq. 3). */
static double knee_from_crank(const ModelData *d, double phi, double guess) {
    double th = guess;
    for (int k = 0; k < 40; ++k) {
        CrankMap c = crank_from_knee(d, th);
        double step = (c.phi - phi) / c.r;
        th -= step;
        if (fabs(step) < 1e-14) {
            break;
        }
    }
    return th;
}

/* ------------------------------------------------------------------------------------------------
 * Flat motor, ball screw and pressure plate (README eq. 4-6). */

/* Current setpoint of the driver: engage times the holding current of tau_limit (eq. 7). */
static double current_target(const ModelData *d) {
    if (!INT(d, power_ok)) {
        return 0.0;
    }
    return fmin(1.0, fmax(0.0, REAL(d, engage))) * REAL(d, i_hold); /* [0, 1]: also the declared range */
}

static double current_tau(const ModelData *d) {
    return INT(d, power_ok) ? REAL(d, motor_tau_current) : REAL(d, t_release_current);
}

/* Axial force of the screw from the motor current, F = 2 pi eta k_t i / pitch (eq. 4). */
static double screw_force(const ModelData *d, double i) {
    return TWO_PI * REAL(d, screw_efficiency) * REAL(d, motor_k_t) * i / REAL(d, screw_pitch);
}

/* One-sided contact of the plate on the stack: pushes, never pulls (eq. 5). */
static double stack_force(const ModelData *d, double x, double v) {
    double pen = x - REAL(d, stack_gap);
    if (pen <= 0.0) {
        return 0.0;
    }
    return fmax(0.0, REAL(d, stack_k) * pen + REAL(d, stack_b) * v);
}

static double back_stop_force(const ModelData *d, double x, double v) {
    if (x >= 0.0) {
        return 0.0;
    }
    double b = 2.0 * REAL(d, stack_zeta) * sqrt(REAL(d, stop_k) * REAL(d, plate_m_eq));
    return fmax(0.0, -REAL(d, stop_k) * x - b * v);
}

static double plate_accel(const ModelData *d, double x, double v, double i) {
    double p = REAL(d, screw_pitch);
    double b = REAL(d, motor_b) * (TWO_PI / p) * (TWO_PI / p);
    double f = screw_force(d, i) - (REAL(d, spring_F0) + REAL(d, spring_k) * x) - stack_force(d, x, v) +
               back_stop_force(d, x, v) - b * v;
    return f / REAL(d, plate_m_eq);
}

/* Static capacity mu_s n r_eff F_n (eq. 7). */
static double capacity(const ModelData *d, double x, double v) {
    return REAL(d, mu_s) * (double)INT(d, n_surfaces) * REAL(d, r_eff) * stack_force(d, x, v);
}

/* ------------------------------------------------------------------------------------------------
 * Crank side: tibial link + crank as one degree of freedom with coordinate theta_t (README eq. 8-11). */

typedef struct {
    double th, w;        /* tibial-link angle and velocity */
    CrankMap c;          /* crank angle and ratio at th */
    double rp;           /* d ratio / d theta */
    double M, Mp;        /* generalized inertia J_t + J_c r^2 and its slope */
    double knee_phi, knee_w, barrel_phi, barrel_w; /* inputs extrapolated to the evaluation time */
    double tau_cuff;     /* cuff torque on the tibial link (+ flexion) */
    double Q_ext;        /* generalized force of cuff, brace stops and bearing friction */
} CrankSide;

static double brace_stop_torque(const ModelData *d, double th, double w) {
    double k = REAL(d, brace_k_stop), b = REAL(d, brace_b_stop);
    double lo = REAL(d, brace_stop_extension), hi = REAL(d, brace_stop_flexion);
    if (th < lo) {
        return fmax(0.0, k * (lo - th) - b * w);
    }
    if (th > hi) {
        return fmin(0.0, k * (hi - th) - b * w);
    }
    return 0.0;
}

static CrankSide crank_side(const ModelData *d, double t, double th, double w) {
    CrankSide cs;
    double s = t - d->step_start;
    cs.th = th;
    cs.w = w;
    /* Knee input extrapolated to second order with the optional knee.a (README "Inputs within a step"). */
    cs.knee_phi = REAL(d, knee_phi) + s * (REAL(d, knee_w) + 0.5 * REAL(d, knee_a) * s);
    cs.knee_w = REAL(d, knee_w) + REAL(d, knee_a) * s;
    cs.barrel_phi = REAL(d, barrel_phi) + REAL(d, barrel_w) * s;
    cs.barrel_w = REAL(d, barrel_w);
    cs.c = crank_from_knee(d, th);
    cs.rp = ratio_slope(d, th);
    double Jc = REAL(d, J_crank);
    cs.M = REAL(d, J_tibial) + Jc * cs.c.r * cs.c.r;
    cs.Mp = 2.0 * Jc * cs.c.r * cs.rp;
    cs.tau_cuff = REAL(d, k_cuff) * (cs.knee_phi - th) + REAL(d, b_cuff) * (cs.knee_w - w);
    double wc = cs.c.r * w;
    double bearing = -REAL(d, tau_bearing) * tanh(wc / REAL(d, w_bearing));
    cs.Q_ext = cs.tau_cuff + brace_stop_torque(d, th, w) + cs.c.r * bearing;
    return cs;
}

/* Crank side locked to the barrel: theta_t from the barrel angle, theta_t' = w_b / r (eq. 10). */
static CrankSide locked_side(const ModelData *d, double t, double guess) {
    double s = t - d->step_start;
    double phi_c = REAL(d, barrel_phi) + REAL(d, barrel_w) * s + d->p.delta;
    double th = knee_from_crank(d, phi_c, guess);
    CrankMap c = crank_from_knee(d, th);
    return crank_side(d, t, th, REAL(d, barrel_w) / c.r);
}

/* Clutch torque on the crank that keeps it locked to a barrel turning at constant speed (eq. 11):
 * M theta'' + M'/2 theta'^2 = Q_ext + r tau with theta'' = -r' theta'^2 / r. */
static double locked_torque(const CrankSide *cs) {
    double acc = -cs->rp * cs->w * cs->w / cs->c.r;
    return (cs->M * acc + 0.5 * cs->Mp * cs->w * cs->w - cs->Q_ext) / cs->c.r;
}

/* Clutch torque on the crank while slipping: kinetic friction against the slip and film drag (eq. 12). */
static double slip_torque(const ModelData *d, const CrankSide *cs, double x, double v) {
    double tau_k = REAL(d, mu_k_ratio) * capacity(d, x, v);
    double w_rel = cs->c.r * cs->w - cs->barrel_w;
    return -(double)d->p.slip_dir * tau_k - REAL(d, b_drag) * w_rel;
}

/* ------------------------------------------------------------------------------------------------
 * Stick/slip switching (README "Stick and slip"): evaluated at every substep end and at the start
 * of every step, with the friction direction frozen over a substep. */

static void set_stuck(ModelInstance *m, double t, int stuck, const char *why) {
    ModelData *d = &m->d;
    if (d->p.stuck != stuck) {
        d->p.switches += 1;
        fmu_log(m, LOG_EVENTS, fmi2OK, "t = %.6f s: clutch %s (%s).", t, stuck ? "sticks" : "slips", why);
    }
    d->p.stuck = stuck;
}

static void update_mode(ModelInstance *m, double t) {
    ModelData *d = &m->d;
    double *x = d->x;
    double tau_s = capacity(d, x[2], x[3]);
    if (d->p.stuck) {
        CrankSide cs = locked_side(d, t, x[0]);
        x[0] = cs.th; /* removes the drift of the integrated locked path */
        x[1] = cs.w;
        double need = locked_torque(&cs);
        if (!(tau_s > 0.0) || fabs(need) > tau_s) {
            d->p.slip_dir = need > 0.0 ? -1 : 1;
            set_stuck(m, t, 0, tau_s > 0.0 ? "break-away" : "released");
        }
        return;
    }
    CrankSide cs = crank_side(d, t, x[0], x[1]);
    double w_rel = cs.c.r * cs.w - cs.barrel_w;
    if ((double)d->p.slip_dir * w_rel > 0.0) {
        return; /* still slipping the same way */
    }
    /* The slip velocity reached zero: stick if the stack can hold the crank on the barrel. */
    CrankSide lock = crank_side(d, t, x[0], cs.barrel_w / cs.c.r);
    double need = locked_torque(&lock);
    if (tau_s > 0.0 && fabs(need) <= tau_s) {
        x[1] = lock.w;
        d->p.delta = lock.c.phi - lock.barrel_phi;
        set_stuck(m, t, 1, "slip velocity reached zero");
    } else if (w_rel != 0.0) {
        d->p.slip_dir = w_rel > 0.0 ? 1 : -1;
    } else if (need != 0.0) {
        d->p.slip_dir = need > 0.0 ? -1 : 1;
    }
}

/* ------------------------------------------------------------------------------------------------
 * Hooks. */

static int geometry_valid(const ModelData *d, double *bad_theta) {
    for (int k = 0; k <= 400; ++k) {
        double th = TH_MIN + (TH_MAX - TH_MIN) * (double)k / 400.0;
        CrankGeo g = crank_geometry(d, th);
        if (!(g.h2 > 0.0) || !(fabs(g.arg) < 1.0) || !(-g.dpsi > 0.05)) {
            *bad_theta = th;
            return 0;
        }
    }
    return 1;
}

/* Static plate position for a current (eq. 6): on the stack, between stop and stack, or on the stop. */
static double plate_equilibrium(const ModelData *d, double i) {
    double f = screw_force(d, i) - REAL(d, spring_F0);
    double ks = REAL(d, spring_k), g = REAL(d, stack_gap);
    if (f > ks * g) {
        return (f + REAL(d, stack_k) * g) / (ks + REAL(d, stack_k));
    }
    if (f >= 0.0) {
        return ks > 0.0 ? f / ks : g;
    }
    return f / (ks + REAL(d, stop_k));
}

fmi2Status model_initialize(ModelInstance *m, int reset_states) {
    ModelData *d = &m->d;
    double p = REAL(d, screw_pitch);
    REAL(d, plate_m_eq) = REAL(d, plate_mass) + REAL(d, motor_J_rotor) * (TWO_PI / p) * (TWO_PI / p);
    REAL(d, stack_b) = 2.0 * REAL(d, stack_zeta) * sqrt(REAL(d, stack_k) * REAL(d, plate_m_eq));
    REAL(d, t_release_current) = REAL(d, motor_L) / REAL(d, motor_R);
    double ks = REAL(d, spring_k), kst = REAL(d, stack_k);
    double f_touch = REAL(d, spring_F0) + ks * REAL(d, stack_gap);
    REAL(d, i_engage) = f_touch / screw_force(d, 1.0);
    /* Stack force at equilibrium: the screw force beyond the spring, shared by spring and stack (eq. 6). */
    REAL(d, F_n_nominal) = kst * (screw_force(d, REAL(d, motor_i_nominal)) - f_touch) / (ks + kst);
    if (!(REAL(d, F_n_nominal) > 0.0)) {
        fmu_log(m, LOG_STATUS_ERROR, fmi2Error,
                "Clutch: at the nominal current %g A the screw force %g N does not overcome the return "
                "spring (%g N at the stack): no holding torque.",
                REAL(d, motor_i_nominal), screw_force(d, REAL(d, motor_i_nominal)), f_touch);
        return fmi2Error;
    }
    /* The one derived friction parameter (README eq. 7): r_eff = tau_hold / (mu_s n F_n,nominal). */
    REAL(d, r_eff) = REAL(d, tau_hold_nominal) / (REAL(d, mu_s) * (double)INT(d, n_surfaces) * REAL(d, F_n_nominal));
    if (REAL(d, r_eff) < 3e-3 || REAL(d, r_eff) > 0.05) {
        fmu_log(m, LOG_STATUS_ERROR, fmi2Error,
                "Clutch: the effective friction radius r_eff = %g m needed for %g N.m is outside 3-50 mm "
                "(a wafer stack inside a brace-mounted housing): check mu_s, n_surfaces and the motor/screw data.",
                REAL(d, r_eff), REAL(d, tau_hold_nominal));
        return fmi2Error;
    }
    /* The driver's holding current (eq. 7 inverted): the stack force for tau_limit, plus what the return
     * spring takes at the stack (eq. 6 equilibrium), divided by the screw force per ampere (eq. 4). */
    double fn_limit = REAL(d, tau_limit) / (REAL(d, mu_s) * (double)INT(d, n_surfaces) * REAL(d, r_eff));
    REAL(d, i_hold) = (f_touch + fn_limit * (ks + kst) / kst) / screw_force(d, 1.0);
    if (REAL(d, i_hold) > REAL(d, motor_i_max)) {
        fmu_log(m, LOG_STATUS_ERROR, fmi2Error,
                "Clutch: tau_limit = %g N.m needs a holding current of %g A, more than the driver's %g A "
                "(motor.i_max).",
                REAL(d, tau_limit), REAL(d, i_hold), REAL(d, motor_i_max));
        return fmi2Error;
    }
    if (REAL(d, brace_stop_flexion) <= REAL(d, brace_stop_extension)) {
        fmu_log(m, LOG_STATUS_ERROR, fmi2Error,
                "Clutch: brace flexion stop %g rad must lie above the extension stop %g rad.",
                REAL(d, brace_stop_flexion), REAL(d, brace_stop_extension));
        return fmi2Error;
    }
    double bad = 0.0;
    REAL(d, crank_phi_ref) = 0.0;
    if (!geometry_valid(d, &bad)) {
        fmu_log(m, LOG_STATUS_ERROR, fmi2Error,
                "Clutch: the four-bar / pin-slider geometry cannot be assembled (or does not turn the crank "
                "with the knee) at a tibial-link angle of %g rad; valid range needed: %g to %g rad.",
                bad, TH_MIN, TH_MAX);
        return fmi2Error;
    }
    REAL(d, crank_phi_ref) = crank_geometry(d, 0.0).psi;
    /* String pot across the frontal pins (README eq. 13-14): its ends at the brace stops, the least-squares
     * line over the brace range (Simpson's rule, error ~1e-15 m) and the error of inverting that line. */
    double th0 = REAL(d, brace_stop_extension), th1 = REAL(d, brace_stop_flexion);
    double span = th1 - th0, mid = 0.5 * (th0 + th1), hq = span / PIN_FIT_N;
    double i0 = 0.0, i1 = 0.0;
    for (int k = 0; k <= PIN_FIT_N; ++k) {
        double th = th0 + k * hq, w = (k == 0 || k == PIN_FIT_N) ? 1.0 : (k % 2 ? 4.0 : 2.0);
        double dist = pin_distance(d, th);
        i0 += w * dist;
        i1 += w * (th - mid) * dist;
    }
    i0 *= hq / 3.0;
    i1 *= hq / 3.0;
    double slope = i1 / (span * span * span / 12.0);
    REAL(d, fourbar_pin_fit_slope) = slope;
    REAL(d, fourbar_pin_fit_offset) = i0 / span - slope * mid;
    REAL(d, fourbar_pin_d_extension) = pin_distance(d, th0);
    REAL(d, fourbar_pin_d_flexion) = pin_distance(d, th1);
    double worst = 0.0;
    for (int k = 0; k <= PIN_FIT_N; ++k) {
        double th = th0 + k * hq;
        worst = fmax(worst, fabs((pin_distance(d, th) - REAL(d, fourbar_pin_fit_offset)) / slope - th));
    }
    REAL(d, fourbar_pin_linearity_error) = worst / span;
    if (reset_states) {
        double *x = d->x;
        x[0] = REAL(d, knee_phi);
        x[1] = REAL(d, knee_w);
        d->p.stuck = 0;
        d->p.slip_dir = 1;
        d->p.switches = 0;
        d->p.delta = 0.0;
        if (INT(d, init_engaged)) {
            x[4] = current_target(d);
            x[2] = plate_equilibrium(d, x[4]);
            x[3] = 0.0;
            CrankMap c = crank_from_knee(d, x[0]);
            if (fabs(c.r * x[1] - REAL(d, barrel_w)) < 1e-12) {
                d->p.delta = c.phi - REAL(d, barrel_phi);
                CrankSide cs = crank_side(d, d->time, x[0], x[1]);
                double tau_s = capacity(d, x[2], x[3]);
                d->p.stuck = tau_s > 0.0 && fabs(locked_torque(&cs)) <= tau_s;
            }
        } else {
            x[4] = 0.0;
            x[2] = plate_equilibrium(d, 0.0);
            x[3] = 0.0;
        }
    }
    return fmi2OK;
}

void model_derivatives(const ModelInstance *m, double t, const double *x, double *dx) {
    const ModelData *d = &m->d;
    /* Motor current: first-order current loop, or L/R decay without power (eq. 4). */
    dx[4] = (current_target(d) - x[4]) / current_tau(d);
    dx[2] = x[3];
    dx[3] = plate_accel(d, x[2], x[3], x[4]);
    if (d->p.stuck) {
        /* Locked to the barrel (constant speed over the step): theta' = w_b / r, theta'' = -r' theta'^2 / r. */
        CrankMap c = crank_from_knee(d, x[0]);
        double w = REAL(d, barrel_w) / c.r;
        dx[0] = w;
        dx[1] = -ratio_slope(d, x[0]) * w * w / c.r;
        return;
    }
    CrankSide cs = crank_side(d, t, x[0], x[1]);
    double tau = slip_torque(d, &cs, x[2], x[3]);
    dx[0] = x[1];
    dx[1] = (cs.Q_ext + cs.c.r * tau - 0.5 * cs.Mp * x[1] * x[1]) / cs.M; /* eq. 9 */
}

void model_outputs(ModelInstance *m) {
    ModelData *d = &m->d;
    const double *x = d->x;
    CrankSide cs = d->p.stuck ? locked_side(d, d->time, x[0]) : crank_side(d, d->time, x[0], x[1]);
    double tau = d->p.stuck ? locked_torque(&cs) : slip_torque(d, &cs, x[2], x[3]);
    double r = cs.c.r;
    REAL(d, knee_tau) = -cs.tau_cuff;
    REAL(d, tau_clutch) = tau;
    REAL(d, barrel_tau_reaction) = -tau;
    REAL(d, slip_w) = d->p.stuck ? 0.0 : r * cs.w - cs.barrel_w;
    REAL(d, stuck) = d->p.stuck ? 1.0 : 0.0;
    REAL(d, plate_x) = x[2];
    REAL(d, hall_v) = fmin(REAL(d, hall_v_supply), fmax(0.0, REAL(d, hall_v0) + REAL(d, hall_gain) * x[2]));
    REAL(d, normal_force) = stack_force(d, x[2], x[3]);
    REAL(d, tau_capacity) = capacity(d, x[2], x[3]);
    REAL(d, ratio) = r;
    REAL(d, crank_phi) = cs.c.phi;
    REAL(d, crank_w) = d->p.stuck ? cs.barrel_w : r * cs.w;
    REAL(d, tibia_phi) = cs.th;
    REAL(d, fourbar_pin_distance) = pin_distance(d, fmin(TH_MAX, fmax(TH_MIN, cs.th)));
    REAL(d, tibia_w) = cs.w;
    REAL(d, motor_i) = x[4];
    REAL(d, barrel_J_attached) = d->p.stuck ? REAL(d, J_crank) + REAL(d, J_tibial) / (r * r) : 0.0;
    INT(d, switch_count) = d->p.switches;
}

fmi2Status model_step_begin(ModelInstance *m, double t, double h) {
    (void)h;
    update_mode(m, t);
    return fmi2OK;
}

fmi2Status model_substep_end(ModelInstance *m, double t) {
    update_mode(m, t);
    return fmi2OK;
}
