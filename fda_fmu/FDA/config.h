/*
 * FDA (Fluid Dynamic Absorber) FMU: identifiers, value references, model data.
 *
 * Part of ngt_fullcar (BSD-3-Clause). The value references here must match
 * modelDescription.xml; tests/test_fmu.py checks that they do.
 */
#ifndef FDA_CONFIG_H
#define FDA_CONFIG_H

#define MODEL_IDENTIFIER_STR "FDA"
#define MODEL_GUID "{bb5143f2-8881-4aaf-aa88-ff4f068c1844}"

/* version of the FMU-state serialization layout (bump when ModelData changes) */
#define FDA_STATE_VERSION 3u

#define N_STATES 2

/* value references (one number space for all types; sign_mode and controller are Integers) */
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
    vr_alpha_cmd_in = 15, /* alpha command of controller 3 (external), e.g. from Simpack */
    /* outputs */
    vr_carforce_out = 20,
    vr_frameforce_out = 21,
    vr_plunger_pos_out = 22,
    vr_s_rel_out = 23,
    vr_dp_out = 24,
    vr_alpha_out = 25,           /* the area ratio now (the design alpha unless controlled) */
    vr_actuator_power_out = 26,  /* power the cross-section actuator puts into the fluid */
    /* continuous states and their derivatives */
    vr_z_pi = 30,
    vr_der_z_pi = 31,
    vr_v_pi = 32,
    vr_der_v_pi = 33,
    /* calculated parameters */
    vr_m_F = 40,
    vr_C_q = 41,
    vr_m_eff = 42,
    /* variants: orifice (orifice_d > 0) and controlled cross-section (controller > 0) */
    vr_orifice_d = 50,
    vr_orifice_t = 51,
    vr_c_d = 52,
    vr_alpha_min = 53,
    vr_alpha_max = 54,
    vr_actuator_hz = 55,
    vr_alpha_rate = 56,
    vr_adaptive_tau = 57,
    vr_adaptive_x0 = 58,
    vr_adaptive_gain = 59,
    vr_controller = 60, /* Integer: 0 passive (alpha fixed), 1 skyhook, 2 adaptive, 3 external,
                           4 scheduled */
    /* the scheduled controller (controller 4) */
    vr_sched_window = 61,
    vr_sched_split_hz = 62,
    vr_sched_threshold = 63,
    vr_sched_hysteresis = 64,
    vr_alpha_low = 65,
    vr_alpha_high = 66,
    vr_low_share_out = 67 /* its estimate: low-frequency share of the stroke-rate energy */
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
#define DEF_ORIFICE_D 0.0 /* no orifice */
#define DEF_ORIFICE_T 0.002
#define DEF_C_D 0.61
#define DEF_ALPHA_MIN 10.0
#define DEF_ALPHA_MAX 200.0
#define DEF_ACTUATOR_HZ 10.0
#define DEF_ALPHA_RATE 1000.0
#define DEF_ADAPTIVE_TAU 1.0
#define DEF_ADAPTIVE_X0 0.002
#define DEF_ADAPTIVE_GAIN 1.0
#define DEF_CONTROLLER 0
#define DEF_SCHED_WINDOW 3.0
#define DEF_SCHED_SPLIT_HZ 2.0
#define DEF_SCHED_THRESHOLD 0.5
#define DEF_SCHED_HYSTERESIS 0.1
#define DEF_ALPHA_LOW 11.8
#define DEF_ALPHA_HIGH 199.0

/* Everything the model knows; lives inside the instance (no global state). */
typedef struct {
    /* parameters */
    double alpha, R, stroke, beta, rho, m_pi, k_pi, atf, internal_step;
    int sign_mode;
    double orifice_d, orifice_t, c_d, alpha_min, alpha_max, actuator_hz, alpha_rate;
    double adaptive_tau, adaptive_x0, adaptive_gain;
    int controller;
    double sched_window, sched_split_hz, sched_threshold, sched_hysteresis, alpha_low, alpha_high;
    /* inputs: car-side point, bogie-side point (absolute, z up) */
    double z_c, v_c, a_c, z_b, v_b;
    double alpha_cmd;
    /* first time derivatives of caracc_in and framevel_in for the next doStep
       (fmi2SetRealInputDerivatives, order 1); zero = held */
    double da_c, dv_b;
    /* continuous states */
    double z_pi, v_pi;
    /* controller state (sampled once per doStep): alpha now, its rate over the last
       step, the running mean square of the stroke */
    double alpha_now, alpha_dot, ms;
    /* the scheduled controller's estimator: low-passed stroke rate, running mean squares
       of its low and high parts, the regime (1 long-wave: alpha_high) */
    double lp, e_low, e_high;
    int high;
    /* derived from the parameters by model_update_derived() */
    double A, m_F, C_q, m11, m12, m22, rAl, K_o;
} ModelData;

#endif /* FDA_CONFIG_H */
