/* FMI 3.0 functions that every FMI 3.0 test FMU implements the same way. An instance type T starts with
 * the fields of TEST_FMU3_FIELDS: the host's logger and environment, the instance name and the clock. */
#ifndef TEST_FMU3_TRIVIAL_H
#define TEST_FMU3_TRIVIAL_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define TEST_FMU3_FIELDS           \
    fmi3LogMessageCallback logger; \
    fmi3InstanceEnvironment env;   \
    char name[128];                \
    double time

const char *fmi3GetVersion(void) { return fmi3Version; }
fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cats[]) { return fmi3OK; }
void fmi3FreeInstance(fmi3Instance c) { free(c); }
fmi3Status fmi3Terminate(fmi3Instance c) { return fmi3OK; }

/* fmi3InstantiateCoSimulation's common part for an instance type T: a zeroed instance `self` that holds
 * the host's logger, environment and the instance name, or NULL. */
#define TEST_FMU3_NEW_INSTANCE(T, self)                                           \
    T *self = calloc(1, sizeof(T));                                               \
    if (!self) return NULL;                                                       \
    self->logger = logMessage;                                                    \
    self->env = instanceEnvironment;                                              \
    snprintf(self->name, sizeof self->name, "%s", instanceName ? instanceName : "?")

/* fmi3InstantiateCoSimulation's parameter list. */
#define TEST_FMU3_INSTANTIATE_PARAMS                                                                          \
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath, fmi3Boolean visible,     \
        fmi3Boolean loggingOn, fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,                     \
        const fmi3ValueReference requiredIntermediateVariables[], size_t nRequiredIntermediateVariables,      \
        fmi3InstanceEnvironment instanceEnvironment, fmi3LogMessageCallback logMessage,                       \
        fmi3IntermediateUpdateCallback intermediateUpdate

/* fmi3EnterInitializationMode for an instance type T: the clock starts at `startTime`. */
#define TEST_FMU3_ENTER_INITIALIZATION(T)                                                                   \
    fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tolDef, fmi3Float64 tol,           \
                                           fmi3Float64 startTime, fmi3Boolean stopDef, fmi3Float64 stop) { \
        ((T *)c)->time = startTime;                                                                       \
        return fmi3OK;                                                                                    \
    }

/* Logs `message` through the host's logger of instance `self` (any type with TEST_FMU3_FIELDS). */
#define TEST_FMU3_SAY(self, status, message) \
    do { if ((self)->logger) (self)->logger((self)->env, (status), "logStatusError", (message)); } while (0)

/* `static fmi3Status refuse(T *self, function, vr)` for an instance type T: logs that `vr` is not a
 * variable of the function's type here, and returns fmi3Error. */
#define TEST_FMU3_REFUSE(T)                                                                                 \
    static fmi3Status refuse(T *self, const char *function, fmi3ValueReference vr) {                       \
        char msg[160];                                                                                    \
        snprintf(msg, sizeof msg, "%s: value reference %u is not a variable of that type here", function, vr); \
        TEST_FMU3_SAY(self, fmi3Error, msg);                                                              \
        return fmi3Error;                                                                                 \
    }

/* A getter and a setter of type T (fmi3Get<NAME>, fmi3Set<NAME>) that refuse every value reference with
 * refuse() of TEST_FMU3_REFUSE; an FMU that has variables of that type writes its own. */
#define TEST_FMU3_NO_GET(T, NAME)                                                                             \
    fmi3Status fmi3Get##NAME(fmi3Instance c, const fmi3ValueReference vr[], size_t n, T v[], size_t nv) {      \
        return n ? refuse(c, "fmi3Get" #NAME, vr[0]) : fmi3OK;                                               \
    }
#define TEST_FMU3_NO_SET(T, NAME)                                                                             \
    fmi3Status fmi3Set##NAME(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const T v[], size_t nv) { \
        return n ? refuse(c, "fmi3Set" #NAME, vr[0]) : fmi3OK;                                               \
    }

#endif
