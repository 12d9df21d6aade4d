/* An output of every FMI 2.0 type, as an FMI 2.0 co-simulation FMU that can ask to end the simulation.
 *
 * After n steps, at time t: r = t (Real), y = 2 x (Real, from the Real input x), i = 1000 n - 5 (Integer),
 * phase = n mod 3 + 1 (an enumeration: climb, circle, hover), odd = n is odd (Boolean) and
 * s = "step <n>, <odd|even>" (String, with a comma). The parameter terminate_at makes the first step
 * that reaches it return fmi2Discard with fmi2Terminated true and fmi2LastSuccessfulTime its end.
 *
 * Value references: Real 0 r, 1 x, 2 y, 3 terminate_at; Integer 0 i, 1 phase; Boolean 0 odd; String 0 s.
 */
#include <stdio.h>

#include "fmi2Functions.h"
#include "../common/trivial.h"

typedef struct {
    fmi2CallbackFunctions cb;
    double time, x, terminate_at;
    int n, terminated;
    char s[64];
} Types;

static void text(Types *k) { snprintf(k->s, sizeof k->s, "step %d, %s", k->n, k->n % 2 ? "odd" : "even"); }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    (void)name;
    TEST_FMU_NEW_INSTANCE(Types, self);
    self->terminate_at = 1e300;
    text(self);
    return self;
}
TEST_FMU_SETUP_EXPERIMENT(Types)
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    Types *k = c;
    for (size_t i = 0; i < nvr; i++) {
        switch (vr[i]) {
        case 0: value[i] = k->time; break;
        case 1: value[i] = k->x; break;
        case 2: value[i] = 2.0 * k->x; break;
        case 3: value[i] = k->terminate_at; break;
        default: return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    Types *k = c;
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] == 1) k->x = value[i];
        else if (vr[i] == 3) k->terminate_at = value[i];
        else return fmi2Error;
    }
    return fmi2OK;
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    Types *k = c;
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] > 1) return fmi2Error;
        value[i] = vr[i] == 0 ? 1000 * k->n - 5 : k->n % 3 + 1;
    }
    return fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    (void)c; (void)vr; (void)value;
    return nvr ? fmi2Error : fmi2OK;
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] != 0) return fmi2Error;
        value[i] = ((Types *)c)->n % 2 == 1;
    }
    return fmi2OK;
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    (void)c; (void)vr; (void)value;
    return nvr ? fmi2Error : fmi2OK;
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] != 0) return fmi2Error;
        value[i] = ((Types *)c)->s;
    }
    return fmi2OK;
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    (void)c; (void)vr; (void)value;
    return nvr ? fmi2Error : fmi2OK;
}
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    (void)noSetPrior;
    Types *k = c;
    if (k->terminated) return fmi2Error;
    k->n += 1;
    k->time = t + h;
    text(k);
    if (k->time >= k->terminate_at - 1e-12) {
        k->terminated = 1;
        if (k->cb.logger)
            k->cb.logger(k->cb.componentEnvironment, "types2", fmi2OK, "logStatusDiscard",
                         "reached terminate_at: the simulation should end here");
        return fmi2Discard;
    }
    return fmi2OK;
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    if (s != fmi2Terminated) return fmi2Error;
    *value = ((Types *)c)->terminated;
    return fmi2OK;
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    if (s != fmi2LastSuccessfulTime) return fmi2Error;
    *value = ((Types *)c)->time;
    return fmi2OK;
}
#define TEST_FMU_HAS_DISCRETE
#define TEST_FMU_HAS_STRINGS
#define TEST_FMU_HAS_STATUS
#include "../common/unsupported.h"
