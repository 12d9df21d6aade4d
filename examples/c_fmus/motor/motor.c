/* First-order rotor-speed dynamics as an FMI 2.0 co-simulation FMU, written directly against the
 * FMI 2.0 headers (no pythonfmu): omega_i' = (omega_cmd_i - omega_i) / tau, integrated exactly
 * over each communication step with the command held.
 *
 * Value references: 0-3 omega_cmd1..4 (inputs, rpm), 4-7 omega1..4 (outputs, rpm), 8 tau (s).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "../common/trivial.h"

#define N_ROTORS 4
#define VR_TAU 8

typedef struct {
    fmi2CallbackFunctions cb;
    char name[128];
    double cmd[N_ROTORS], omega[N_ROTORS], tau, time;
    int initialized;
} Motor;

static void say(Motor *m, fmi2Status status, const char *msg) {
    if (m->cb.logger) m->cb.logger(m->cb.componentEnvironment, m->name, status, "logStatusError", msg);
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    TEST_FMU_NEW_INSTANCE(Motor, m);
    strncpy(m->name, name ? name : "motor", sizeof(m->name) - 1);
    for (int i = 0; i < N_ROTORS; i++) m->cmd[i] = m->omega[i] = 1254.8965016901793;
    m->tau = 0.01;
    return m;
}

TEST_FMU_SETUP_EXPERIMENT(Motor)
fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Motor *m = c;
    if (!(m->tau > 0.0)) { say(m, fmi2Error, "parameter tau must be > 0"); return fmi2Error; }
    for (int i = 0; i < N_ROTORS; i++) m->omega[i] = m->cmd[i];  /* start in equilibrium */
    m->initialized = 1;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    Motor *m = c;
    for (size_t k = 0; k < nvr; k++) {
        unsigned r = vr[k];
        if (r < 4) value[k] = m->cmd[r];
        else if (r < 8) value[k] = m->initialized ? m->omega[r - 4] : m->cmd[r - 4];
        else if (r == VR_TAU) value[k] = m->tau;
        else { say(m, fmi2Error, "fmi2GetReal: unknown value reference"); return fmi2Error; }
    }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    Motor *m = c;
    for (size_t k = 0; k < nvr; k++) {
        unsigned r = vr[k];
        if (r < 4) m->cmd[r] = value[k];
        else if (r == VR_TAU && !m->initialized) m->tau = value[k];
        else { say(m, fmi2Error, "fmi2SetReal: not an input or a settable parameter"); return fmi2Error; }
    }
    return fmi2OK;
}
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    Motor *m = c;
    (void)noSetPrior;
    if (fabs(t - m->time) > 1e-9 * (1.0 + fabs(t))) {
        char msg[160];
        snprintf(msg, sizeof msg, "fmi2DoStep at t = %.17g s, expected t = %.17g s", t, m->time);
        say(m, fmi2Error, msg);
        return fmi2Error;
    }
    double a = exp(-h / m->tau);
    for (int i = 0; i < N_ROTORS; i++) m->omega[i] = m->cmd[i] + (m->omega[i] - m->cmd[i]) * a;
    m->time = t + h;
    return fmi2OK;
}

#include "../common/unsupported.h"
