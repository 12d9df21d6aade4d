/* A pass-through of every scalar type as an FMI 3.0 co-simulation FMU, written against the FMI 3.0
 * headers: y = u for Float64, Float32, Int32, Boolean and String, with no units. It has no FMU state.
 * The parameter terminate_at makes it ask the host to end the simulation (fmi3DoStep's
 * terminateSimulation) with the first step that reaches that time.
 *
 * Value references: 0 time, 1 u / 2 y (Float64), 3 uf / 4 yf (Float32), 5 ui / 6 yi (Int32),
 * 7 ub / 8 yb (Boolean), 9 us / 10 ys (String), 11 terminate_at (Float64 parameter, s).
 */
#include "fmi3Functions.h"
#include "../common/fmi3_trivial.h"

#define TEST_FMU3_HAS_TYPES

typedef struct {
    TEST_FMU3_FIELDS;
    double u, terminate_at;
    float uf;
    int ui;
    bool ub;
    char us[256];
    int initialized;
} Pass;

TEST_FMU3_REFUSE(Pass)

fmi3Instance fmi3InstantiateCoSimulation(TEST_FMU3_INSTANTIATE_PARAMS) {
    TEST_FMU3_NEW_INSTANCE(Pass, p);
    p->terminate_at = 1e300;
    return p;
}
TEST_FMU3_ENTER_INITIALIZATION(Pass)
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { ((Pass *)c)->initialized = 1; return fmi3OK; }

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 v[], size_t nv) {
    Pass *p = c;
    for (size_t k = 0; k < n; k++) {
        if (vr[k] == 0) v[k] = p->time;
        else if (vr[k] == 1 || vr[k] == 2) v[k] = p->u;
        else if (vr[k] == 11) v[k] = p->terminate_at;
        else return refuse(p, "fmi3GetFloat64", vr[k]);
    }
    return fmi3OK;
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float64 v[], size_t nv) {
    Pass *p = c;
    for (size_t k = 0; k < n; k++) {
        if (vr[k] == 1) p->u = v[k];
        else if (vr[k] == 11 && !p->initialized) p->terminate_at = v[k];
        else return refuse(p, "fmi3SetFloat64", vr[k]);
    }
    return fmi3OK;
}
fmi3Status fmi3GetFloat32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float32 v[], size_t nv) {
    for (size_t k = 0; k < n; k++) {
        if (vr[k] != 3 && vr[k] != 4) return refuse(c, "fmi3GetFloat32", vr[k]);
        v[k] = ((Pass *)c)->uf;
    }
    return fmi3OK;
}
fmi3Status fmi3SetFloat32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float32 v[], size_t nv) {
    for (size_t k = 0; k < n; k++) {
        if (vr[k] != 3) return refuse(c, "fmi3SetFloat32", vr[k]);
        ((Pass *)c)->uf = v[k];
    }
    return fmi3OK;
}
fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Int32 v[], size_t nv) {
    for (size_t k = 0; k < n; k++) {
        if (vr[k] != 5 && vr[k] != 6) return refuse(c, "fmi3GetInt32", vr[k]);
        v[k] = ((Pass *)c)->ui;
    }
    return fmi3OK;
}
fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Int32 v[], size_t nv) {
    for (size_t k = 0; k < n; k++) {
        if (vr[k] != 5) return refuse(c, "fmi3SetInt32", vr[k]);
        ((Pass *)c)->ui = v[k];
    }
    return fmi3OK;
}
fmi3Status fmi3GetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Boolean v[], size_t nv) {
    for (size_t k = 0; k < n; k++) {
        if (vr[k] != 7 && vr[k] != 8) return refuse(c, "fmi3GetBoolean", vr[k]);
        v[k] = ((Pass *)c)->ub;
    }
    return fmi3OK;
}
fmi3Status fmi3SetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Boolean v[], size_t nv) {
    for (size_t k = 0; k < n; k++) {
        if (vr[k] != 7) return refuse(c, "fmi3SetBoolean", vr[k]);
        ((Pass *)c)->ub = v[k];
    }
    return fmi3OK;
}
fmi3Status fmi3GetString(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3String v[], size_t nv) {
    for (size_t k = 0; k < n; k++) {
        if (vr[k] != 9 && vr[k] != 10) return refuse(c, "fmi3GetString", vr[k]);
        v[k] = ((Pass *)c)->us;
    }
    return fmi3OK;
}
fmi3Status fmi3SetString(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3String v[], size_t nv) {
    for (size_t k = 0; k < n; k++) {
        if (vr[k] != 9) return refuse(c, "fmi3SetString", vr[k]);
        snprintf(((Pass *)c)->us, sizeof ((Pass *)c)->us, "%s", v[k] ? v[k] : "");
    }
    return fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noSetPrior,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                      fmi3Float64 *lastSuccessfulTime) {
    Pass *p = c;
    p->time = t + h;
    *eventHandlingNeeded = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = p->time;
    *terminateSimulation = p->time >= p->terminate_at - 1e-12;
    if (*terminateSimulation) {
        char msg[160];
        snprintf(msg, sizeof msg, "reached terminate_at = %.9g s: the simulation should end here", p->terminate_at);
        TEST_FMU3_SAY(p, fmi3OK, msg);
    }
    return fmi3OK;
}

#include "../common/fmi3_unsupported.h"
