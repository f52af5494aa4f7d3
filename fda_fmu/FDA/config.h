/*
 * FDA (Fluid Dynamic Absorber) FMU: identifiers, value references, model data.
 *
 * Part of ngt_fullcar (BSD-3-Clause). The value references here must match
 * modelDescription.xml; tests/test_fmu.py checks that they do.
 */
#ifndef FDA_CONFIG_H
#define FDA_CONFIG_H

#define MODEL_IDENTIFIER_STR "FDA"
#define MODEL_GUID "{16cfa4be-34b5-4f21-8d12-28d900510314}"

/* version of the FMU-state serialization layout (bump when ModelData changes) */
#define FDA_STATE_VERSION 1u

#define N_STATES 2

/* value references (one number space for all types; sign_mode is the only Integer) */
typedef enum {
    /* parameters (variability fixed) */
    vr_alpha = 0,
    vr_R = 1,
    vr_stroke = 2,
    vr_beta = 3,
    vr_rho = 4,
    vr_m_pi = 5,
    vr_k_pi = 6,
    vr_atf = 7,
    vr_internal_step = 8,
    vr_sign_mode = 9, /* Integer: 0 exact sign(v), 1 (2/pi) atan(atf v) */
    /* inputs */
    vr_car_pos_in = 10,
    vr_carvel_in = 11,
    vr_caracc_in = 12,
    vr_frame_pos_in = 13,
    vr_framevel_in = 14,
    /* outputs */
    vr_carforce_out = 20,
    vr_frameforce_out = 21,
    vr_plunger_pos_out = 22,
    vr_s_rel_out = 23,
    vr_dp_out = 24,
    /* continuous states and their derivatives */
    vr_z_pi = 30,
    vr_der_z_pi = 31,
    vr_v_pi = 32,
    vr_der_v_pi = 33,
    /* calculated parameters */
    vr_m_F = 40,
    vr_C_q = 41,
    vr_m_eff = 42
} ValueReference;

/* default values (case 1 of the study's Table 5.1), also the XML start values */
#define DEF_ALPHA 50.0
#define DEF_R 0.071
#define DEF_STROKE 0.37
#define DEF_BETA 0.72
#define DEF_RHO 880.0
#define DEF_M_PI 0.2
#define DEF_K_PI 40000.0
#define DEF_ATF 1000.0
#define DEF_INTERNAL_STEP 1e-4
#define DEF_SIGN_MODE 0

/* Everything the model knows; lives inside the instance (no global state). */
typedef struct {
    /* parameters */
    double alpha, R, stroke, beta, rho, m_pi, k_pi, atf, internal_step;
    int sign_mode;
    /* inputs: car-side point, bogie-side point (absolute, z up) */
    double z_c, v_c, a_c, z_b, v_b;
    /* first time derivatives of caracc_in and framevel_in for the next doStep
       (fmi2SetRealInputDerivatives, order 1); zero = held */
    double da_c, dv_b;
    /* continuous states */
    double z_pi, v_pi;
    /* derived from the parameters by model_update_derived() */
    double A, m_F, C_q, m11, m12, m22;
} ModelData;

#endif /* FDA_CONFIG_H */
