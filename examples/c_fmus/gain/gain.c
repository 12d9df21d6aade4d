/* A direct-feedthrough gain as an FMI 2.0 co-simulation FMU, for algebraic loops: y = k u + w, computed
 * from the inputs as they are whenever it is read (between two steps too, as FMI 2.0 allows).
 *
 * Value references (Real): 0 u, 1 w (inputs), 2 k (parameter), 3 y (output).
 */
#include "fmi2Functions.h"
#include "../common/trivial.h"

typedef struct {
    fmi2CallbackFunctions cb;
    double time, u, w, k;
} Gain;

TEST_FMU_START_WITH(Gain, self->k = 1.0)

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    Gain *g = c;
    for (size_t i = 0; i < nvr; i++) {
        switch (vr[i]) {
        case 0: value[i] = g->u; break;
        case 1: value[i] = g->w; break;
        case 2: value[i] = g->k; break;
        case 3: value[i] = g->k * g->u + g->w; break;
        default: return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    Gain *g = c;
    for (size_t i = 0; i < nvr; i++) {
        switch (vr[i]) {
        case 0: g->u = value[i]; break;
        case 1: g->w = value[i]; break;
        case 2: g->k = value[i]; break;
        default: return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    (void)noSetPrior;
    ((Gain *)c)->time = t + h;
    return fmi2OK;
}
#include "../common/unsupported.h"
