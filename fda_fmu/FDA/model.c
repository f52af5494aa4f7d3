/*
 * FDA (Fluid Dynamic Absorber) model: the equations of ngt_fullcar/fda.py in C99.
 *
 * Geometry: A = pi R^2, a = A / alpha, l = S / (1 + 2 beta), m_F = rho a l,
 * sum_zeta = 0.44 + (1 - 1/alpha)^2, C_q = 1/2 rho alpha^2 sum_zeta A.
 * Mass matrix over [z_c, z_pi] (fluid plus plunger):
 *   m11 = m_F (1-alpha)^2, m12 = m_F (alpha - alpha^2), m22 = m_F (alpha^2 + 2 alpha beta) + m_pi.
 * Plunger:  m22 a_pi = -m12 a_c - F_d(v_pi - v_c) - k_pi (z_pi - z_b)
 * Forces:   F_car = -(m11 a_c + m12 a_pi) + F_d,  F_bogie = k_pi (z_pi - z_b)
 * Damping:  F_d = C_q v^2 s(v), s = sign(v) (sign_mode 0) or (2/pi) atan(atf v) (1).
 *
 * Variants (FDA/readme.md, "Variants"):
 *   orifice (orifice_d > 0): K_o = (a / (c_d a_o) - 1)^2 joins sum_zeta in C_q, and
 *     m_F = rho a (l + t_o (a / a_o - 1));
 *   controlled cross-section (controller > 0): alpha(t), M(alpha) = rho A l
 *     [[(1-alpha)^2/alpha, 1-alpha], [1-alpha, alpha + 2 beta]], C_q(alpha); Lagrange
 *     adds -alpha' dM/dalpha z' with dM/dalpha = rho A l [[1 - 1/alpha^2, -1], [-1, 1]].
 *     The controller and the actuator are sampled at the start of each doStep; over
 *     the step M and C_q are those of alpha at its end, with the rate term alpha' dM/dalpha.
 *
 * Part of ngt_fullcar (BSD-3-Clause). No global state: all functions work on the
 * ModelData passed in.
 */
#include <math.h>
#include <stdio.h>

#include "config.h"
#include "model.h"

#define FDA_PI 3.14159265358979323846

typedef struct {
    unsigned vr;
    VarKind kind;
    const char *name;
} VarInfo;

static const VarInfo VARS[] = {
    {vr_alpha, VK_PARAMETER, "alpha"},
    {vr_R, VK_PARAMETER, "R"},
    {vr_stroke, VK_PARAMETER, "stroke"},
    {vr_beta, VK_PARAMETER, "beta"},
    {vr_rho, VK_PARAMETER, "rho"},
    {vr_m_pi, VK_PARAMETER, "m_pi"},
    {vr_k_pi, VK_PARAMETER, "k_pi"},
    {vr_atf, VK_PARAMETER, "atf"},
    {vr_internal_step, VK_PARAMETER, "internal_step"},
    {vr_sign_mode, VK_INT_PARAMETER, "sign_mode"},
    {vr_car_pos_in, VK_INPUT, "car_pos_in"},
    {vr_carvel_in, VK_INPUT, "carvel_in"},
    {vr_caracc_in, VK_INPUT, "caracc_in"},
    {vr_frame_pos_in, VK_INPUT, "frame_pos_in"},
    {vr_framevel_in, VK_INPUT, "framevel_in"},
    {vr_alpha_cmd_in, VK_INPUT, "alpha_cmd_in"},
    {vr_carforce_out, VK_OUTPUT, "carforce_out"},
    {vr_frameforce_out, VK_OUTPUT, "frameforce_out"},
    {vr_plunger_pos_out, VK_OUTPUT, "plunger_pos_out"},
    {vr_s_rel_out, VK_OUTPUT, "s_rel_out"},
    {vr_dp_out, VK_OUTPUT, "dp_out"},
    {vr_alpha_out, VK_OUTPUT, "alpha_out"},
    {vr_actuator_power_out, VK_OUTPUT, "actuator_power_out"},
    {vr_z_pi, VK_STATE, "z_pi"},
    {vr_der_z_pi, VK_DERIVATIVE, "der(z_pi)"},
    {vr_v_pi, VK_STATE, "v_pi"},
    {vr_der_v_pi, VK_DERIVATIVE, "der(v_pi)"},
    {vr_m_F, VK_CALCULATED, "m_F"},
    {vr_C_q, VK_CALCULATED, "C_q"},
    {vr_m_eff, VK_CALCULATED, "m_eff"},
    {vr_orifice_d, VK_PARAMETER, "orifice_d"},
    {vr_orifice_t, VK_PARAMETER, "orifice_t"},
    {vr_c_d, VK_PARAMETER, "c_d"},
    {vr_alpha_min, VK_PARAMETER, "alpha_min"},
    {vr_alpha_max, VK_PARAMETER, "alpha_max"},
    {vr_actuator_hz, VK_PARAMETER, "actuator_hz"},
    {vr_alpha_rate, VK_PARAMETER, "alpha_rate"},
    {vr_adaptive_tau, VK_PARAMETER, "adaptive_tau"},
    {vr_adaptive_x0, VK_PARAMETER, "adaptive_x0"},
    {vr_adaptive_gain, VK_PARAMETER, "adaptive_gain"},
    {vr_controller, VK_INT_PARAMETER, "controller"},
    {vr_sched_window, VK_PARAMETER, "sched_window"},
    {vr_sched_split_hz, VK_PARAMETER, "sched_split_hz"},
    {vr_sched_threshold, VK_PARAMETER, "sched_threshold"},
    {vr_sched_hysteresis, VK_PARAMETER, "sched_hysteresis"},
    {vr_alpha_low, VK_PARAMETER, "alpha_low"},
    {vr_alpha_high, VK_PARAMETER, "alpha_high"},
    {vr_low_share_out, VK_OUTPUT, "low_share_out"},
};

#define N_VARS (sizeof(VARS) / sizeof(VARS[0]))

static const VarInfo *find_var(unsigned vr) {
    size_t i;
    for (i = 0; i < N_VARS; i++) {
        if (VARS[i].vr == vr) return &VARS[i];
    }
    return NULL;
}

VarKind model_kind(unsigned vr) {
    const VarInfo *v = find_var(vr);
    return v ? v->kind : VK_UNKNOWN;
}

const char *model_name(unsigned vr) {
    const VarInfo *v = find_var(vr);
    return v ? v->name : "(unknown)";
}

void model_update_derived(ModelData *m) {
    double al = m->alpha;
    double l = m->stroke / (1.0 + 2.0 * m->beta);
    double sum_zeta = 0.44 + (1.0 - 1.0 / al) * (1.0 - 1.0 / al);
    double l_inertia = l;
    m->A = FDA_PI * m->R * m->R;
    m->K_o = 0.0;
    if (m->orifice_d > 0.0) {
        double a = m->A / al, a_o = FDA_PI * m->orifice_d * m->orifice_d / 4.0;
        double r = a / (m->c_d * a_o) - 1.0;
        m->K_o = r * r;
        l_inertia = l + m->orifice_t * (a / a_o - 1.0);
    }
    m->rAl = m->rho * m->A * l;
    m->m_F = m->rho * (m->A / al) * l_inertia;
    m->C_q = 0.5 * m->rho * al * al * (sum_zeta + m->K_o) * m->A;
    m->m11 = m->m_F * ((1.0 - al) * (1.0 - al));
    m->m12 = m->m_F * (al - al * al);
    m->m22 = m->m_F * (al * al + 2.0 * al * m->beta) + m->m_pi;
}

void model_set_defaults(ModelData *m) {
    m->alpha = DEF_ALPHA;
    m->R = DEF_R;
    m->stroke = DEF_STROKE;
    m->beta = DEF_BETA;
    m->rho = DEF_RHO;
    m->m_pi = DEF_M_PI;
    m->k_pi = DEF_K_PI;
    m->atf = DEF_ATF;
    m->internal_step = DEF_INTERNAL_STEP;
    m->sign_mode = DEF_SIGN_MODE;
    m->orifice_d = DEF_ORIFICE_D;
    m->orifice_t = DEF_ORIFICE_T;
    m->c_d = DEF_C_D;
    m->alpha_min = DEF_ALPHA_MIN;
    m->alpha_max = DEF_ALPHA_MAX;
    m->actuator_hz = DEF_ACTUATOR_HZ;
    m->alpha_rate = DEF_ALPHA_RATE;
    m->adaptive_tau = DEF_ADAPTIVE_TAU;
    m->adaptive_x0 = DEF_ADAPTIVE_X0;
    m->adaptive_gain = DEF_ADAPTIVE_GAIN;
    m->controller = DEF_CONTROLLER;
    m->sched_window = DEF_SCHED_WINDOW;
    m->sched_split_hz = DEF_SCHED_SPLIT_HZ;
    m->sched_threshold = DEF_SCHED_THRESHOLD;
    m->sched_hysteresis = DEF_SCHED_HYSTERESIS;
    m->alpha_low = DEF_ALPHA_LOW;
    m->alpha_high = DEF_ALPHA_HIGH;
    m->z_c = m->v_c = m->a_c = m->z_b = m->v_b = 0.0;
    m->alpha_cmd = DEF_ALPHA;
    m->da_c = m->dv_b = 0.0;
    m->z_pi = m->v_pi = 0.0;
    model_update_derived(m);
    model_start(m);
}

void model_start(ModelData *m) {
    m->alpha_now = m->alpha;
    m->alpha_dot = 0.0;
    m->ms = 0.5 * m->adaptive_x0 * m->adaptive_x0;
    m->lp = m->e_low = m->e_high = 0.0;
    m->high = 0;
}

/* the scheduled estimate: e_low / (e_low + e_high), 0 before any energy */
static double low_share(const ModelData *m) {
    double tot = m->e_low + m->e_high;
    return tot > 0.0 ? m->e_low / tot : 0.0;
}

int model_check_me(const ModelData *m, char *msg, size_t n) {
    if (m->controller != 0) {
        snprintf(msg, n, "controller = %d is not allowed in model exchange: the controllers are "
                 "sampled once per doStep, use co-simulation (or controller = 0)", m->controller);
        return 1;
    }
    return 0;
}

int model_check_value(unsigned vr, double value, char *msg, size_t n) {
    const char *name = model_name(vr);
    if (!isfinite(value)) {
        snprintf(msg, n, "%s = %g is not allowed: must be finite", name, value);
        return 1;
    }
    switch (vr) {
    case vr_alpha:
        if (!(value > 1.0)) {
            snprintf(msg, n, "alpha = %g is not allowed: must be > 1 (area ratio A/a)", value);
            return 1;
        }
        break;
    case vr_R: case vr_stroke: case vr_beta: case vr_rho: case vr_k_pi: case vr_atf:
    case vr_internal_step:
        if (!(value > 0.0)) {
            snprintf(msg, n, "%s = %g is not allowed: must be > 0", name, value);
            return 1;
        }
        break;
    case vr_m_pi:
        if (!(value >= 0.0)) {
            snprintf(msg, n, "m_pi = %g is not allowed: must be >= 0", value);
            return 1;
        }
        break;
    case vr_sign_mode:
        if (!(value == 0.0 || value == 1.0)) {
            snprintf(msg, n, "sign_mode = %g is not allowed: must be 0 (exact) or 1 (atan)", value);
            return 1;
        }
        break;
    case vr_controller:
        if (!(value == 0.0 || value == 1.0 || value == 2.0 || value == 3.0 || value == 4.0)) {
            snprintf(msg, n, "controller = %g is not allowed: must be 0 (passive), 1 (skyhook), "
                     "2 (adaptive), 3 (external) or 4 (scheduled)", value);
            return 1;
        }
        break;
    case vr_orifice_d: case vr_orifice_t:
        if (!(value >= 0.0)) {
            snprintf(msg, n, "%s = %g is not allowed: must be >= 0", name, value);
            return 1;
        }
        break;
    case vr_c_d:
        if (!(value > 0.0 && value <= 1.0)) {
            snprintf(msg, n, "c_d = %g is not allowed: must be in (0, 1]", value);
            return 1;
        }
        break;
    case vr_alpha_min: case vr_alpha_max:
        if (!(value > 1.0)) {
            snprintf(msg, n, "%s = %g is not allowed: must be > 1", name, value);
            return 1;
        }
        break;
    case vr_actuator_hz: case vr_alpha_rate: case vr_adaptive_tau: case vr_adaptive_x0:
        if (!(value > 0.0)) {
            snprintf(msg, n, "%s = %g is not allowed: must be > 0", name, value);
            return 1;
        }
        break;
    case vr_adaptive_gain:
        if (!(value >= -4.0 && value <= 4.0)) {
            snprintf(msg, n, "adaptive_gain = %g is not allowed: must be in [-4, 4]", value);
            return 1;
        }
        break;
    case vr_sched_window:
        if (!(value >= 0.2 && value <= 60.0)) {
            snprintf(msg, n, "sched_window = %g is not allowed: must be in [0.2, 60] s", value);
            return 1;
        }
        break;
    case vr_sched_split_hz:
        if (!(value >= 0.3 && value <= 10.0)) {
            snprintf(msg, n, "sched_split_hz = %g is not allowed: must be in [0.3, 10] Hz", value);
            return 1;
        }
        break;
    case vr_sched_threshold:
        if (!(value >= 0.0 && value <= 1.0)) {
            snprintf(msg, n, "sched_threshold = %g is not allowed: must be in [0, 1]", value);
            return 1;
        }
        break;
    case vr_sched_hysteresis:
        if (!(value >= 0.0 && value <= 0.5)) {
            snprintf(msg, n, "sched_hysteresis = %g is not allowed: must be in [0, 0.5]", value);
            return 1;
        }
        break;
    case vr_alpha_low: case vr_alpha_high:
        if (!(value > 1.0)) {
            snprintf(msg, n, "%s = %g is not allowed: must be > 1", name, value);
            return 1;
        }
        break;
    default:
        break;
    }
    return 0;
}

int model_check_all(const ModelData *m, char *msg, size_t n) {
    const unsigned vrs[] = {vr_alpha, vr_R, vr_stroke, vr_beta, vr_rho, vr_m_pi, vr_k_pi,
                            vr_atf, vr_internal_step, vr_orifice_d, vr_orifice_t, vr_c_d,
                            vr_alpha_min, vr_alpha_max, vr_actuator_hz, vr_alpha_rate,
                            vr_adaptive_tau, vr_adaptive_x0, vr_adaptive_gain,
                            vr_sched_window, vr_sched_split_hz, vr_sched_threshold,
                            vr_sched_hysteresis, vr_alpha_low, vr_alpha_high};
    const double vals[] = {m->alpha, m->R, m->stroke, m->beta, m->rho, m->m_pi, m->k_pi,
                           m->atf, m->internal_step, m->orifice_d, m->orifice_t, m->c_d,
                           m->alpha_min, m->alpha_max, m->actuator_hz, m->alpha_rate,
                           m->adaptive_tau, m->adaptive_x0, m->adaptive_gain,
                           m->sched_window, m->sched_split_hz, m->sched_threshold,
                           m->sched_hysteresis, m->alpha_low, m->alpha_high};
    size_t i;
    double l = m->stroke / (1.0 + 2.0 * m->beta);
    double d_channel = 2.0 * sqrt(m->R * m->R / m->alpha);
    for (i = 0; i < sizeof(vrs) / sizeof(vrs[0]); i++) {
        if (model_check_value(vrs[i], vals[i], msg, n)) return 1;
    }
    if (model_check_value(vr_sign_mode, (double)m->sign_mode, msg, n)) return 1;
    if (model_check_value(vr_controller, (double)m->controller, msg, n)) return 1;
    if (!(m->alpha_min <= m->alpha_max)) {
        snprintf(msg, n, "alpha_min = %g, alpha_max = %g are not allowed: must be "
                 "1 < alpha_min <= alpha_max", m->alpha_min, m->alpha_max);
        return 1;
    }
    if (m->controller != 0 && !(m->alpha_min <= m->alpha && m->alpha <= m->alpha_max)) {
        snprintf(msg, n, "alpha = %g is not allowed with a controller: must be in [alpha_min, "
                 "alpha_max] = [%g, %g]", m->alpha, m->alpha_min, m->alpha_max);
        return 1;
    }
    if (m->controller == 4 && !(m->sched_threshold - 0.5 * m->sched_hysteresis > 0.0 &&
                                m->sched_threshold + 0.5 * m->sched_hysteresis < 1.0)) {
        snprintf(msg, n, "sched_threshold = %g with sched_hysteresis = %g is not allowed: "
                 "threshold -+ hysteresis/2 must lie inside (0, 1)", m->sched_threshold,
                 m->sched_hysteresis);
        return 1;
    }
    if (m->controller == 4 && !(m->alpha_min <= m->alpha_low && m->alpha_low <= m->alpha_high &&
                                m->alpha_high <= m->alpha_max)) {
        snprintf(msg, n, "alpha_low = %g, alpha_high = %g are not allowed: must be alpha_min <= "
                 "alpha_low <= alpha_high <= alpha_max = [%g, %g]", m->alpha_low, m->alpha_high,
                 m->alpha_min, m->alpha_max);
        return 1;
    }
    if (m->controller != 0 && m->orifice_d > 0.0) {
        snprintf(msg, n, "orifice_d = %g is not allowed with controller = %d: the orifice and "
                 "the controlled cross-section are separate variants (orifice_d = 0)",
                 m->orifice_d, m->controller);
        return 1;
    }
    if (m->orifice_d > 0.0 && !(m->orifice_d <= d_channel * (1.0 + 1e-12))) {
        snprintf(msg, n, "orifice_d = %g is not allowed: must be in (0, %g] m (the channel "
                 "diameter 2 sqrt(a/pi))", m->orifice_d, d_channel);
        return 1;
    }
    if (m->orifice_d > 0.0 && !(m->orifice_t < l)) {
        snprintf(msg, n, "orifice_t = %g is not allowed: must be < the channel length l = %g m",
                 m->orifice_t, l);
        return 1;
    }
    return 0;
}

/* s(v) of F_d = C_q v^2 s(v) and its derivative ds/dv */
static double sign_factor(const ModelData *m, double v, double *ds) {
    if (m->sign_mode == 1) {
        double x = m->atf * v;
        *ds = (2.0 / FDA_PI) * m->atf / (1.0 + x * x);
        return (2.0 / FDA_PI) * atan(x);
    }
    *ds = 0.0; /* the delta at v = 0 is multiplied by v^2 = 0 */
    return (double)((v > 0.0) - (v < 0.0));
}

/* F_d(v) = cq v^2 s(v) and dF_d/dv */
static double damping_cq(const ModelData *m, double cq, double v, double *dfd) {
    double ds;
    double s = sign_factor(m, v, &ds);
    *dfd = cq * (2.0 * v * s + v * v * ds);
    return cq * v * v * s;
}

/* mass matrix entries (with the plunger) and C_q at area ratio al: the derived values
   without a controller, else the alpha-dependent ones */
typedef struct {
    double m11, m12, m22, cq;
} Eff;

static Eff eff_at(const ModelData *m, double al) {
    Eff e;
    if (m->controller == 0) {
        e.m11 = m->m11;
        e.m12 = m->m12;
        e.m22 = m->m22;
        e.cq = m->C_q;
    } else {
        double r = m->rAl, z = 1.0 - 1.0 / al;
        e.m11 = r * (1.0 - al) * (1.0 - al) / al;
        e.m12 = r * (1.0 - al);
        e.m22 = r * (al + 2.0 * m->beta) + m->m_pi;
        e.cq = 0.5 * m->rho * al * al * (0.44 + z * z) * m->A;
    }
    return e;
}

/* plunger acceleration at area ratio al moving at ad = alpha' (0 without controller) */
static double plunger_acc_at(const ModelData *m, double al, double ad, double z_pi, double v_pi,
                             double v_c, double a_c, double z_b) {
    double dfd;
    Eff e = eff_at(m, al);
    double fd = damping_cq(m, e.cq, v_pi - v_c, &dfd);
    if (ad == 0.0) return (-e.m12 * a_c - fd - m->k_pi * (z_pi - z_b)) / e.m22;
    return (-e.m12 * a_c - ad * m->rAl * (v_pi - v_c) - fd - m->k_pi * (z_pi - z_b)) / e.m22;
}

/* plunger acceleration for given kinematics, at the current alpha */
static double plunger_acc(const ModelData *m, double z_pi, double v_pi, double v_c, double a_c,
                          double z_b) {
    return plunger_acc_at(m, m->alpha_now, m->alpha_dot, z_pi, v_pi, v_c, a_c, z_b);
}

/* force on the car body at the current alpha */
static double car_force(const ModelData *m) {
    double dfd, al = m->alpha_now, ad = m->alpha_dot;
    Eff e = eff_at(m, al);
    double fd = damping_cq(m, e.cq, m->v_pi - m->v_c, &dfd);
    double a_pi = plunger_acc(m, m->z_pi, m->v_pi, m->v_c, m->a_c, m->z_b);
    double f = -(e.m11 * m->a_c + e.m12 * a_pi) + fd;
    if (ad != 0.0) f -= ad * m->rAl * ((1.0 - 1.0 / (al * al)) * m->v_c - m->v_pi);
    return f;
}

/* the controller's command, clipped to [alpha_min, alpha_max] */
static double alpha_command(const ModelData *m, double v_c, double v_rel) {
    double cmd;
    switch (m->controller) {
    case 1:
        cmd = (v_c * v_rel < 0.0) ? m->alpha_max : m->alpha_min;
        break;
    case 2: {
        double x = sqrt(2.0 * (m->ms > 0.0 ? m->ms : 0.0));
        if (x < 1e-12) x = 1e-12;
        cmd = m->alpha * (1.0 + m->adaptive_gain * (x / m->adaptive_x0 - 1.0));
        break;
    }
    case 3:
        cmd = m->alpha_cmd;
        break;
    case 4:
        cmd = m->high ? m->alpha_high : m->alpha_low;
        break;
    default:
        cmd = m->alpha;
        break;
    }
    if (cmd < m->alpha_min) cmd = m->alpha_min;
    if (cmd > m->alpha_max) cmd = m->alpha_max;
    return cmd;
}

/* one control period h from the state now: alpha' over the step, alpha and the mean
   square at its end (the law of ngt_fullcar.fda.controller_step) */
static void controller_step(ModelData *m, double h, double *a0, double *ad) {
    double v_rel = m->v_pi - m->v_c, s_rel = m->z_pi - m->z_c;
    double cmd = alpha_command(m, m->v_c, v_rel);
    double rate = 2.0 * FDA_PI * m->actuator_hz * (cmd - m->alpha_now);
    double a1;
    if (rate > m->alpha_rate) rate = m->alpha_rate;
    if (rate < -m->alpha_rate) rate = -m->alpha_rate;
    a1 = m->alpha_now + h * rate;
    if (a1 < m->alpha_min) a1 = m->alpha_min;
    if (a1 > m->alpha_max) a1 = m->alpha_max;
    *a0 = m->alpha_now;
    *ad = (a1 - *a0) / h;
    m->alpha_now = a1;
    m->alpha_dot = *ad;
    m->ms += (h / m->adaptive_tau) * (s_rel * s_rel - m->ms);
    if (m->controller == 4) {
        /* the law of ngt_fullcar.fda.schedule_update */
        double c = -expm1(-2.0 * FDA_PI * m->sched_split_hz * h), hp, g, share;
        double half = 0.5 * m->sched_hysteresis;
        m->lp += c * (v_rel - m->lp);
        hp = v_rel - m->lp;
        g = h / m->sched_window;
        m->e_low += g * (m->lp * m->lp - m->e_low);
        m->e_high += g * (hp * hp - m->e_high);
        share = low_share(m);
        if (share > m->sched_threshold + half) m->high = 1;
        else if (share < m->sched_threshold - half) m->high = 0;
    }
}

int model_set_real(ModelData *m, unsigned vr, double value) {
    switch (vr) {
    case vr_alpha: m->alpha = value; break;
    case vr_R: m->R = value; break;
    case vr_stroke: m->stroke = value; break;
    case vr_beta: m->beta = value; break;
    case vr_rho: m->rho = value; break;
    case vr_m_pi: m->m_pi = value; break;
    case vr_k_pi: m->k_pi = value; break;
    case vr_atf: m->atf = value; break;
    case vr_internal_step: m->internal_step = value; break;
    case vr_orifice_d: m->orifice_d = value; break;
    case vr_orifice_t: m->orifice_t = value; break;
    case vr_c_d: m->c_d = value; break;
    case vr_alpha_min: m->alpha_min = value; break;
    case vr_alpha_max: m->alpha_max = value; break;
    case vr_actuator_hz: m->actuator_hz = value; break;
    case vr_alpha_rate: m->alpha_rate = value; break;
    case vr_adaptive_tau: m->adaptive_tau = value; break;
    case vr_adaptive_x0: m->adaptive_x0 = value; break;
    case vr_adaptive_gain: m->adaptive_gain = value; break;
    case vr_sched_window: m->sched_window = value; break;
    case vr_sched_split_hz: m->sched_split_hz = value; break;
    case vr_sched_threshold: m->sched_threshold = value; break;
    case vr_sched_hysteresis: m->sched_hysteresis = value; break;
    case vr_alpha_low: m->alpha_low = value; break;
    case vr_alpha_high: m->alpha_high = value; break;
    case vr_alpha_cmd_in: m->alpha_cmd = value; return 0;
    case vr_car_pos_in: m->z_c = value; return 0;
    case vr_carvel_in: m->v_c = value; return 0;
    case vr_caracc_in: m->a_c = value; return 0;
    case vr_frame_pos_in: m->z_b = value; return 0;
    case vr_framevel_in: m->v_b = value; return 0;
    case vr_z_pi: m->z_pi = value; return 0;
    case vr_v_pi: m->v_pi = value; return 0;
    default: return 1;
    }
    model_update_derived(m);
    model_start(m);
    return 0;
}

int model_get_real(const ModelData *m, unsigned vr, double *value) {
    double dfd, v_rel;
    switch (vr) {
    case vr_orifice_d: *value = m->orifice_d; return 0;
    case vr_orifice_t: *value = m->orifice_t; return 0;
    case vr_c_d: *value = m->c_d; return 0;
    case vr_alpha_min: *value = m->alpha_min; return 0;
    case vr_alpha_max: *value = m->alpha_max; return 0;
    case vr_actuator_hz: *value = m->actuator_hz; return 0;
    case vr_alpha_rate: *value = m->alpha_rate; return 0;
    case vr_adaptive_tau: *value = m->adaptive_tau; return 0;
    case vr_adaptive_x0: *value = m->adaptive_x0; return 0;
    case vr_adaptive_gain: *value = m->adaptive_gain; return 0;
    case vr_sched_window: *value = m->sched_window; return 0;
    case vr_sched_split_hz: *value = m->sched_split_hz; return 0;
    case vr_sched_threshold: *value = m->sched_threshold; return 0;
    case vr_sched_hysteresis: *value = m->sched_hysteresis; return 0;
    case vr_alpha_low: *value = m->alpha_low; return 0;
    case vr_alpha_high: *value = m->alpha_high; return 0;
    case vr_low_share_out: *value = low_share(m); return 0;
    case vr_alpha_cmd_in: *value = m->alpha_cmd; return 0;
    case vr_alpha_out: *value = m->alpha_now; return 0;
    case vr_actuator_power_out:
        v_rel = m->v_pi - m->v_c;
        *value = -0.5 * m->alpha_dot * m->rAl *
                 (v_rel * v_rel - m->v_c * m->v_c / (m->alpha_now * m->alpha_now));
        return 0;
    case vr_alpha: *value = m->alpha; return 0;
    case vr_R: *value = m->R; return 0;
    case vr_stroke: *value = m->stroke; return 0;
    case vr_beta: *value = m->beta; return 0;
    case vr_rho: *value = m->rho; return 0;
    case vr_m_pi: *value = m->m_pi; return 0;
    case vr_k_pi: *value = m->k_pi; return 0;
    case vr_atf: *value = m->atf; return 0;
    case vr_internal_step: *value = m->internal_step; return 0;
    case vr_car_pos_in: *value = m->z_c; return 0;
    case vr_carvel_in: *value = m->v_c; return 0;
    case vr_caracc_in: *value = m->a_c; return 0;
    case vr_frame_pos_in: *value = m->z_b; return 0;
    case vr_framevel_in: *value = m->v_b; return 0;
    case vr_z_pi: case vr_plunger_pos_out: *value = m->z_pi; return 0;
    case vr_v_pi: case vr_der_z_pi: *value = m->v_pi; return 0;
    case vr_s_rel_out: *value = m->z_pi - m->z_c; return 0;
    case vr_frameforce_out: *value = m->k_pi * (m->z_pi - m->z_b); return 0;
    case vr_dp_out:
        *value = damping_cq(m, eff_at(m, m->alpha_now).cq, m->v_pi - m->v_c, &dfd) / m->A;
        return 0;
    case vr_der_v_pi:
        *value = plunger_acc(m, m->z_pi, m->v_pi, m->v_c, m->a_c, m->z_b);
        return 0;
    case vr_carforce_out:
        *value = car_force(m);
        return 0;
    case vr_m_F: *value = m->m_F; return 0;
    case vr_C_q: *value = m->C_q; return 0;
    case vr_m_eff: *value = m->m22; return 0;
    default: return 1;
    }
}

int model_set_integer(ModelData *m, unsigned vr, int value) {
    if (vr == vr_sign_mode) {
        m->sign_mode = value;
    } else if (vr == vr_controller) {
        m->controller = value;
    } else {
        return 1;
    }
    model_start(m);
    return 0;
}

int model_get_integer(const ModelData *m, unsigned vr, int *value) {
    if (vr == vr_sign_mode) {
        *value = m->sign_mode;
    } else if (vr == vr_controller) {
        *value = m->controller;
    } else {
        return 1;
    }
    return 0;
}

void model_get_states(const ModelData *m, double x[N_STATES]) {
    x[0] = m->z_pi;
    x[1] = m->v_pi;
}

void model_set_states(ModelData *m, const double x[N_STATES]) {
    m->z_pi = x[0];
    m->v_pi = x[1];
}

void model_derivatives(const ModelData *m, double dx[N_STATES]) {
    dx[0] = m->v_pi;
    dx[1] = plunger_acc(m, m->z_pi, m->v_pi, m->v_c, m->a_c, m->z_b);
}

int model_known_index(unsigned vr) {
    switch (vr) {
    case vr_car_pos_in: return 0;
    case vr_carvel_in: return 1;
    case vr_caracc_in: return 2;
    case vr_frame_pos_in: return 3;
    case vr_framevel_in: return 4;
    case vr_z_pi: return 5;
    case vr_v_pi: return 6;
    default: return -1;
    }
}

int model_gradient(const ModelData *m, unsigned vr, double g[N_KNOWNS]) {
    double dfd, api[N_KNOWNS], al = m->alpha_now, ad = m->alpha_dot, cv;
    Eff e = eff_at(m, al);
    int i;
    for (i = 0; i < N_KNOWNS; i++) g[i] = 0.0;
    (void)damping_cq(m, e.cq, m->v_pi - m->v_c, &dfd);
    /* dependence on v_rel: F_d and, with a moving alpha, alpha' rho A l v_rel */
    cv = dfd + ad * m->rAl;
    /* gradient of a_pi: (-m12 a_c - alpha' rAl v_rel - F_d(v_rel) - k_pi (z_pi - z_b)) / m22 */
    for (i = 0; i < N_KNOWNS; i++) api[i] = 0.0;
    api[1] = cv / e.m22;
    api[2] = -e.m12 / e.m22;
    api[3] = m->k_pi / e.m22;
    api[5] = -m->k_pi / e.m22;
    api[6] = -cv / e.m22;
    switch (vr) {
    case vr_carforce_out:
        /* -(m11 a_c + m12 a_pi) - alpha' rAl ((1 - 1/alpha^2) v_c - v_pi) + F_d */
        for (i = 0; i < N_KNOWNS; i++) g[i] = -e.m12 * api[i];
        g[2] -= e.m11;
        g[1] -= dfd + ad * m->rAl * (1.0 - 1.0 / (al * al));
        g[6] += dfd + ad * m->rAl;
        return 0;
    case vr_frameforce_out:
        g[3] = -m->k_pi;
        g[5] = m->k_pi;
        return 0;
    case vr_plunger_pos_out:
        g[5] = 1.0;
        return 0;
    case vr_s_rel_out:
        g[0] = -1.0;
        g[5] = 1.0;
        return 0;
    case vr_dp_out:
        g[1] = -dfd / m->A;
        g[6] = dfd / m->A;
        return 0;
    case vr_alpha_out:
    case vr_actuator_power_out:
    case vr_low_share_out:
        return 1; /* not offered: alpha moves only in doStep */
    case vr_der_z_pi:
        g[6] = 1.0;
        return 0;
    case vr_der_v_pi:
        for (i = 0; i < N_KNOWNS; i++) g[i] = api[i];
        return 0;
    default:
        return 1;
    }
}

/* plunger acceleration at time s (from the start of the step) on the extrapolated
   input trajectory: car acceleration a_c + da_c s (v_c, z_c its integrals), bogie
   velocity v_b + dv_b s (z_b its integral) */
static double acc_at(const ModelData *m, double s, double z_pi, double v_pi, double al,
                     double ad) {
    double a_c = m->a_c + m->da_c * s;
    double v_c = m->v_c + s * (m->a_c + 0.5 * m->da_c * s);
    double z_b = m->z_b + s * (m->v_b + 0.5 * m->dv_b * s);
    return plunger_acc_at(m, al, ad, z_pi, v_pi, v_c, a_c, z_b);
}

void model_do_step(ModelData *m, double h) {
    double n_real = ceil(h / m->internal_step * (1.0 - 1e-12));
    long n, k;
    double hs, z = m->z_pi, v = m->v_pi, a0 = m->alpha_now, ad = 0.0, al;
    /* the controller sets alpha' over the step; M_f and C_q are those of alpha at the
       end of the step (as in the implicit native element), the rate term alpha' dM/dalpha */
    if (m->controller != 0) controller_step(m, h, &a0, &ad);
    al = m->alpha_now;
    if (n_real < 1.0) n_real = 1.0;
    if (n_real > 1e9) n_real = 1e9; /* the glue rejects such steps before */
    n = (long)n_real;
    hs = h / (double)n;
    for (k = 0; k < n; k++) {
        double s = hs * (double)k;
        double k1z = v, k1v = acc_at(m, s, z, v, al, ad);
        double k2z = v + 0.5 * hs * k1v;
        double k2v = acc_at(m, s + 0.5 * hs, z + 0.5 * hs * k1z, k2z, al, ad);
        double k3z = v + 0.5 * hs * k2v;
        double k3v = acc_at(m, s + 0.5 * hs, z + 0.5 * hs * k2z, k3z, al, ad);
        double k4z = v + hs * k3v, k4v = acc_at(m, s + hs, z + hs * k3z, k4z, al, ad);
        z += hs / 6.0 * (k1z + 2.0 * k2z + 2.0 * k3z + k4z);
        v += hs / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    }
    m->z_pi = z;
    m->v_pi = v;
    /* inputs extrapolated to the end of the step */
    m->z_c += h * (m->v_c + h * (0.5 * m->a_c + m->da_c * h / 6.0));
    m->v_c += h * (m->a_c + 0.5 * m->da_c * h);
    m->a_c += h * m->da_c;
    m->z_b += h * (m->v_b + 0.5 * m->dv_b * h);
    m->v_b += h * m->dv_b;
    m->da_c = m->dv_b = 0.0;
}
