/*
 * Leak / memory-error harness for the FDA FMU, run under valgrind by tests/test_fmu.py:
 *
 *   gcc -std=c99 -I fda_fmu/include -I fda_fmu/FDA -I fda_fmu/src tests/fmu_leak_check.c \
 *       fda_fmu/FDA/model.c fda_fmu/src/fmi2_glue.c -lm -o leak_check
 *   valgrind --leak-check=full --error-exitcode=1 ./leak_check 1000
 *
 * Instantiates and frees the FMU N times (alternating co-simulation and model
 * exchange), exercising every path that allocates: FMU states, (de)serialization,
 * error paths (bad parameter, wrong GUID, bad state), reset. Prints "ok N".
 */
#include <stdio.h>
#include <stdlib.h>

#include "fmi2Functions.h"
#include "config.h"

static int n_errors_logged = 0;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    (void)env;
    (void)name;
    (void)category;
    (void)message;
    if (status >= fmi2Error) n_errors_logged++;
}

#define CHECK(cond)                                                       \
    do {                                                                  \
        if (!(cond)) {                                                    \
            fprintf(stderr, "check failed line %d: %s\n", __LINE__, #cond); \
            return 2;                                                     \
        }                                                                 \
    } while (0)

int main(int argc, char **argv) {
    int n = argc > 1 ? atoi(argv[1]) : 1000;
    int i;
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    for (i = 0; i < n; i++) {
        fmi2Type type = (i % 2) ? fmi2ModelExchange : fmi2CoSimulation;
        fmi2Component c, bad;
        fmi2FMUstate s = NULL, s2 = NULL;
        const fmi2ValueReference vr_in[5] = {vr_car_pos_in, vr_carvel_in, vr_caracc_in,
                                             vr_frame_pos_in, vr_framevel_in};
        const fmi2ValueReference vr_out[5] = {vr_carforce_out, vr_frameforce_out,
                                              vr_plunger_pos_out, vr_s_rel_out, vr_dp_out};
        const fmi2ValueReference vr_alpha_ = vr_alpha, vr_sm = vr_sign_mode;
        fmi2Real u[5] = {0.001, 0.01, 0.1, 0.01, 0.02}, y[5], badv = 0.5, dv = 1.0;
        fmi2Integer sm = i % 2;
        size_t size = 0;
        fmi2Byte *buf;
        fmi2Status st;

        bad = fmi2Instantiate("bad", type, "{not-the-guid}", "", &cb, fmi2False, fmi2False);
        CHECK(bad == NULL);
        c = fmi2Instantiate("fda", type, MODEL_GUID, "", &cb, fmi2False, (i % 3) == 0);
        CHECK(c != NULL);
        if (i % 3 == 0) CHECK(fmi2SetDebugLogging(c, fmi2True, 0, NULL) == fmi2OK);
        CHECK(fmi2SetReal(c, &vr_alpha_, 1, &badv) == fmi2Error); /* rejected, logged */
        CHECK(fmi2SetInteger(c, &vr_sm, 1, &sm) == fmi2OK);
        CHECK(fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) == fmi2OK);
        CHECK(fmi2EnterInitializationMode(c) == fmi2OK);
        CHECK(fmi2SetReal(c, vr_in, 5, u) == fmi2OK);
        CHECK(fmi2ExitInitializationMode(c) == fmi2OK);
        if (type == fmi2CoSimulation) {
            CHECK(fmi2DoStep(c, 0.0, 1e-3, fmi2True) == fmi2OK);
            CHECK(fmi2DoStep(c, 1e-3, -1.0, fmi2True) == fmi2Error); /* bad step */
        } else {
            fmi2Real x[2], dx[2];
            fmi2EventInfo info;
            CHECK(fmi2NewDiscreteStates(c, &info) == fmi2OK);
            CHECK(fmi2EnterContinuousTimeMode(c) == fmi2OK);
            CHECK(fmi2GetContinuousStates(c, x, 2) == fmi2OK);
            CHECK(fmi2GetDerivatives(c, dx, 2) == fmi2OK);
            x[1] += 1e-3 * dx[1];
            CHECK(fmi2SetContinuousStates(c, x, 2) == fmi2OK);
        }
        CHECK(fmi2GetReal(c, vr_out, 5, y) == fmi2OK);
        CHECK(fmi2GetDirectionalDerivative(c, vr_out, 5, &vr_in[2], 1, &dv, y) == fmi2OK);
        CHECK(fmi2GetFMUstate(c, &s) == fmi2OK);
        CHECK(fmi2GetFMUstate(c, &s) == fmi2OK); /* reuse */
        CHECK(fmi2SerializedFMUstateSize(c, s, &size) == fmi2OK);
        buf = (fmi2Byte *)malloc(size);
        CHECK(buf != NULL);
        CHECK(fmi2SerializeFMUstate(c, s, buf, size) == fmi2OK);
        CHECK(fmi2DeSerializeFMUstate(c, buf, size, &s2) == fmi2OK);
        CHECK(fmi2DeSerializeFMUstate(c, buf, size - 1, &s2) == fmi2Error);
        CHECK(fmi2SetFMUstate(c, s2) == fmi2OK);
        free(buf);
        CHECK(fmi2FreeFMUstate(c, &s) == fmi2OK);
        CHECK(fmi2FreeFMUstate(c, &s2) == fmi2OK);
        if (i % 4 == 0) {
            CHECK(fmi2Reset(c) == fmi2OK);
            CHECK(fmi2EnterInitializationMode(c) == fmi2OK);
            CHECK(fmi2ExitInitializationMode(c) == fmi2OK);
        }
        st = fmi2Terminate(c);
        CHECK(st == fmi2OK);
        fmi2FreeInstance(c);
    }
    printf("ok %d (errors logged %d)\n", n, n_errors_logged);
    return 0;
}
