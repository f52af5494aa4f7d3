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
    {vr_carforce_out, VK_OUTPUT, "carforce_out"},
    {vr_frameforce_out, VK_OUTPUT, "frameforce_out"},
    {vr_plunger_pos_out, VK_OUTPUT, "plunger_pos_out"},
    {vr_s_rel_out, VK_OUTPUT, "s_rel_out"},
    {vr_dp_out, VK_OUTPUT, "dp_out"},
    {vr_z_pi, VK_STATE, "z_pi"},
    {vr_der_z_pi, VK_DERIVATIVE, "der(z_pi)"},
    {vr_v_pi, VK_STATE, "v_pi"},
    {vr_der_v_pi, VK_DERIVATIVE, "der(v_pi)"},
    {vr_m_F, VK_CALCULATED, "m_F"},
    {vr_C_q, VK_CALCULATED, "C_q"},
    {vr_m_eff, VK_CALCULATED, "m_eff"},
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
    m->A = FDA_PI * m->R * m->R;
    m->m_F = m->rho * (m->A / al) * l;
    m->C_q = 0.5 * m->rho * al * al * sum_zeta * m->A;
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
    m->z_c = m->v_c = m->a_c = m->z_b = m->v_b = 0.0;
    m->da_c = m->dv_b = 0.0;
    m->z_pi = m->v_pi = 0.0;
    model_update_derived(m);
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
    default:
        break;
    }
    return 0;
}

int model_check_all(const ModelData *m, char *msg, size_t n) {
    const unsigned vrs[] = {vr_alpha, vr_R, vr_stroke, vr_beta, vr_rho, vr_m_pi, vr_k_pi,
                            vr_atf, vr_internal_step};
    const double vals[] = {m->alpha, m->R, m->stroke, m->beta, m->rho, m->m_pi, m->k_pi,
                           m->atf, m->internal_step};
    size_t i;
    for (i = 0; i < sizeof(vrs) / sizeof(vrs[0]); i++) {
        if (model_check_value(vrs[i], vals[i], msg, n)) return 1;
    }
    return model_check_value(vr_sign_mode, (double)m->sign_mode, msg, n);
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

/* F_d(v) and dF_d/dv */
static double damping(const ModelData *m, double v, double *dfd) {
    double ds;
    double s = sign_factor(m, v, &ds);
    *dfd = m->C_q * (2.0 * v * s + v * v * ds);
    return m->C_q * v * v * s;
}

/* plunger acceleration for given kinematics */
static double plunger_acc(const ModelData *m, double z_pi, double v_pi, double v_c, double a_c,
                          double z_b) {
    double dfd;
    double fd = damping(m, v_pi - v_c, &dfd);
    return (-m->m12 * a_c - fd - m->k_pi * (z_pi - z_b)) / m->m22;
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
    return 0;
}

int model_get_real(const ModelData *m, unsigned vr, double *value) {
    double dfd, fd, a_pi;
    switch (vr) {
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
        *value = damping(m, m->v_pi - m->v_c, &dfd) / m->A;
        return 0;
    case vr_der_v_pi:
        *value = plunger_acc(m, m->z_pi, m->v_pi, m->v_c, m->a_c, m->z_b);
        return 0;
    case vr_carforce_out:
        fd = damping(m, m->v_pi - m->v_c, &dfd);
        a_pi = plunger_acc(m, m->z_pi, m->v_pi, m->v_c, m->a_c, m->z_b);
        *value = -(m->m11 * m->a_c + m->m12 * a_pi) + fd;
        return 0;
    case vr_m_F: *value = m->m_F; return 0;
    case vr_C_q: *value = m->C_q; return 0;
    case vr_m_eff: *value = m->m22; return 0;
    default: return 1;
    }
}

int model_set_integer(ModelData *m, unsigned vr, int value) {
    if (vr != vr_sign_mode) return 1;
    m->sign_mode = value;
    return 0;
}

int model_get_integer(const ModelData *m, unsigned vr, int *value) {
    if (vr != vr_sign_mode) return 1;
    *value = m->sign_mode;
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
    double dfd, api[N_KNOWNS];
    int i;
    for (i = 0; i < N_KNOWNS; i++) g[i] = 0.0;
    (void)damping(m, m->v_pi - m->v_c, &dfd);
    /* gradient of a_pi: (-m12 a_c - F_d(v_pi - v_c) - k_pi (z_pi - z_b)) / m22 */
    for (i = 0; i < N_KNOWNS; i++) api[i] = 0.0;
    api[1] = dfd / m->m22;
    api[2] = -m->m12 / m->m22;
    api[3] = m->k_pi / m->m22;
    api[5] = -m->k_pi / m->m22;
    api[6] = -dfd / m->m22;
    switch (vr) {
    case vr_carforce_out: /* -(m11 a_c + m12 a_pi) + F_d */
        for (i = 0; i < N_KNOWNS; i++) g[i] = -m->m12 * api[i];
        g[2] -= m->m11;
        g[1] -= dfd;
        g[6] += dfd;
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
static double acc_at(const ModelData *m, double s, double z_pi, double v_pi) {
    double a_c = m->a_c + m->da_c * s;
    double v_c = m->v_c + s * (m->a_c + 0.5 * m->da_c * s);
    double z_b = m->z_b + s * (m->v_b + 0.5 * m->dv_b * s);
    return plunger_acc(m, z_pi, v_pi, v_c, a_c, z_b);
}

void model_do_step(ModelData *m, double h) {
    double n_real = ceil(h / m->internal_step * (1.0 - 1e-12));
    long n, k;
    double hs, z = m->z_pi, v = m->v_pi;
    if (n_real < 1.0) n_real = 1.0;
    if (n_real > 1e9) n_real = 1e9; /* the glue rejects such steps before */
    n = (long)n_real;
    hs = h / (double)n;
    for (k = 0; k < n; k++) {
        double s = hs * (double)k;
        double k1z = v, k1v = acc_at(m, s, z, v);
        double k2z = v + 0.5 * hs * k1v, k2v = acc_at(m, s + 0.5 * hs, z + 0.5 * hs * k1z, k2z);
        double k3z = v + 0.5 * hs * k2v, k3v = acc_at(m, s + 0.5 * hs, z + 0.5 * hs * k2z, k3z);
        double k4z = v + hs * k3v, k4v = acc_at(m, s + hs, z + hs * k3z, k4z);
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
