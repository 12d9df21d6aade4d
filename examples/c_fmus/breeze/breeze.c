/* A wind source as another tool would write it: a steady breeze of `speed` km/h blowing towards the
 * compass bearing `bearing` (degrees clockwise from north, the world y axis; east is the world x axis),
 * its outputs `east`, `north`, `up` in km/h. Nothing of it follows the project's names or units.
 * Value references: 0 speed, 1 bearing (parameters), 2 east, 3 north, 4 up (outputs).
 */
#include <math.h>
#include <string.h>

#include "fmi2Functions.h"
#include "../common/trivial.h"

typedef struct {
    fmi2CallbackFunctions cb;
    double speed, bearing, time;
} Breeze;

TEST_FMU_START_WITH(Breeze, self->speed = 7.2; self->bearing = 90.0)

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    const Breeze *b = (const Breeze *)c;
    const double to = b->bearing * (M_PI / 180.0);
    for (size_t k = 0; k < nvr; k++) {
        switch (vr[k]) {
        case 0: value[k] = b->speed; break;
        case 1: value[k] = b->bearing; break;
        case 2: value[k] = b->speed * sin(to); break;
        case 3: value[k] = b->speed * cos(to); break;
        case 4: value[k] = 0.0; break;
        default: return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    for (size_t k = 0; k < nvr; k++) {
        if (vr[k] == 0) ((Breeze *)c)->speed = value[k];
        else if (vr[k] == 1) ((Breeze *)c)->bearing = value[k];
        else return fmi2Error;
    }
    return fmi2OK;
}
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    (void)noSetPrior;
    ((Breeze *)c)->time = t + h;
    return fmi2OK;
}

#include "../common/unsupported.h"
