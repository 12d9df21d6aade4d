/* FMI 2.0 functions that every test FMU implements the same way (the instance is freed with free()). */
#ifndef TEST_FMU_TRIVIAL_H
#define TEST_FMU_TRIVIAL_H

#include <stdlib.h>

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    (void)c; (void)on; (void)n; (void)cats; return fmi2OK;
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { (void)c; return fmi2Error; }

/* fmi2SetupExperiment for an instance type T with a `double time` field: the clock starts at `start`. */
#define TEST_FMU_SETUP_EXPERIMENT(T)                                                                         \
    fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real start,      \
                                   fmi2Boolean stopDef, fmi2Real stop) {                                   \
        (void)tolDef; (void)tol; (void)stopDef; (void)stop;                                                \
        ((T *)c)->time = start;                                                                            \
        return fmi2OK;                                                                                     \
    }

/* fmi2Instantiate's checks for an instance type T with a callbacks field `cb`: co-simulation only; a
 * zeroed instance `self` that holds the host's callbacks, or NULL. */
#define TEST_FMU_NEW_INSTANCE(T, self)                                                                       \
    (void)guid; (void)resources; (void)visible; (void)logging;                                              \
    if (type != fmi2CoSimulation) return NULL;                                                             \
    T *self = calloc(1, sizeof(T));                                                                        \
    if (!self) return NULL;                                                                                \
    self->cb = *cb

/* The whole start of an instance type T that needs nothing but its callbacks and a clock:
 * fmi2Instantiate, fmi2SetupExperiment and an fmi2ExitInitializationMode with nothing to check. */
#define TEST_FMU_PLAIN_START(T)                                                                              \
    fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,  \
                                  const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) { \
        (void)name;                                                                                        \
        TEST_FMU_NEW_INSTANCE(T, self);                                                                    \
        return self;                                                                                       \
    }                                                                                                      \
    TEST_FMU_SETUP_EXPERIMENT(T)                                                                           \
    fmi2Status fmi2ExitInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }

/* As TEST_FMU_PLAIN_START, with `init` (statements on the new instance `self`) setting its defaults. */
#define TEST_FMU_START_WITH(T, init)                                                                         \
    fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,  \
                                  const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) { \
        (void)name;                                                                                        \
        TEST_FMU_NEW_INSTANCE(T, self);                                                                    \
        init;                                                                                              \
        return self;                                                                                       \
    }                                                                                                      \
    TEST_FMU_SETUP_EXPERIMENT(T)                                                                           \
    fmi2Status fmi2ExitInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }

#endif
