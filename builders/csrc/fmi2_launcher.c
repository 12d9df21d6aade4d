/* The FMI 2.0 binary of the project's pythonfmu FMUs: starts Python (pystart.c), then forwards
 * every FMI call to pythonfmu's own binary, which lies beside this one in binaries/<platform>/ (platform.h names it).
 *
 * Two calls do more than forward. fmi2Instantiate, on the first call, makes sure Python runs in this
 * process and loads pythonfmu's binary; when that fails it logs why, with the fix, through the host's
 * logger (whatever loggingOn says) and returns NULL. fmi2GetBooleanStatus answers fmi2Terminated with
 * false: pythonfmu 0.7 reports every step its slave refuses as a wish to end the simulation, but the
 * project's slaves refuse a step only when they cannot complete it (a non-finite state, a singular
 * law), and FMI 2.0 says so with fmi2Discard alone: a master may retry the step shorter, or fail.
 */
#include <stdio.h>
#include <string.h>

#include "fmi2Functions.h"
#include "pystart.h"

#define PYTHONFMU_BINARY PLAT_PYTHONFMU_BINARY

/* The calls forwarded as they are: name, parameters, arguments. */
#define FORWARDED(X)                                                                                              \
    X(fmi2SetDebugLogging, (fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]), (c, on, n, cats)) \
    X(fmi2SetupExperiment, (fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real start, fmi2Boolean stopDef, \
                            fmi2Real stop), (c, tolDef, tol, start, stopDef, stop))                               \
    X(fmi2EnterInitializationMode, (fmi2Component c), (c))                                                        \
    X(fmi2ExitInitializationMode, (fmi2Component c), (c))                                                         \
    X(fmi2Terminate, (fmi2Component c), (c))                                                                      \
    X(fmi2Reset, (fmi2Component c), (c))                                                                          \
    X(fmi2GetReal, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]), (c, vr, n, v))       \
    X(fmi2GetInteger, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]), (c, vr, n, v)) \
    X(fmi2GetBoolean, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]), (c, vr, n, v)) \
    X(fmi2GetString, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]), (c, vr, n, v))   \
    X(fmi2SetReal, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]), (c, vr, n, v)) \
    X(fmi2SetInteger, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]),          \
      (c, vr, n, v))                                                                                              \
    X(fmi2SetBoolean, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]),          \
      (c, vr, n, v))                                                                                              \
    X(fmi2SetString, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]),            \
      (c, vr, n, v))                                                                                              \
    X(fmi2GetFMUstate, (fmi2Component c, fmi2FMUstate *s), (c, s))                                                \
    X(fmi2SetFMUstate, (fmi2Component c, fmi2FMUstate s), (c, s))                                                 \
    X(fmi2FreeFMUstate, (fmi2Component c, fmi2FMUstate *s), (c, s))                                               \
    X(fmi2SerializedFMUstateSize, (fmi2Component c, fmi2FMUstate s, size_t *n), (c, s, n))                        \
    X(fmi2SerializeFMUstate, (fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n), (c, s, b, n))             \
    X(fmi2DeSerializeFMUstate, (fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s), (c, b, n, s))    \
    X(fmi2GetDirectionalDerivative, (fmi2Component c, const fmi2ValueReference u[], size_t nu,                    \
                                     const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[]), \
      (c, u, nu, z, nz, dv, dz))                                                                                  \
    X(fmi2SetRealInputDerivatives, (fmi2Component c, const fmi2ValueReference vr[], size_t n,                     \
                                    const fmi2Integer order[], const fmi2Real v[]), (c, vr, n, order, v))          \
    X(fmi2GetRealOutputDerivatives, (fmi2Component c, const fmi2ValueReference vr[], size_t n,                    \
                                     const fmi2Integer order[], fmi2Real v[]), (c, vr, n, order, v))               \
    X(fmi2DoStep, (fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior), (c, t, h, noSetPrior))       \
    X(fmi2CancelStep, (fmi2Component c), (c))                                                                     \
    X(fmi2GetStatus, (fmi2Component c, const fmi2StatusKind k, fmi2Status *v), (c, k, v))                         \
    X(fmi2GetRealStatus, (fmi2Component c, const fmi2StatusKind k, fmi2Real *v), (c, k, v))                       \
    X(fmi2GetIntegerStatus, (fmi2Component c, const fmi2StatusKind k, fmi2Integer *v), (c, k, v))                 \
    X(fmi2GetStringStatus, (fmi2Component c, const fmi2StatusKind k, fmi2String *v), (c, k, v))

FORWARDED(PYSTART_POINTER)
static fmi2InstantiateTYPE *real_fmi2Instantiate;
static int bound = 0; /* whether the functions above are bound */
static fmi2FreeInstanceTYPE *real_fmi2FreeInstance;

#define FORWARD(name, params, args) \
    fmi2Status name params { return real_##name ? real_##name args : fmi2Error; }
FORWARDED(FORWARD)

static fmi2GetBooleanStatusTYPE *real_fmi2GetBooleanStatus;

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) {
    if (k == fmi2Terminated && v) { /* never on purpose: see the top of this file */
        *v = fmi2False;
        return fmi2OK;
    }
    return real_fmi2GetBooleanStatus ? real_fmi2GetBooleanStatus(c, k, v) : fmi2Error;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

typedef struct {
    const fmi2CallbackFunctions *functions;
    const char *instance;
    fmi2Boolean logging; /* loggingOn */
} Host;

static void report(void *context, const char *message) {
    const Host *host = context;
    if (host->functions && host->functions->logger)
        host->functions->logger(host->functions->componentEnvironment, host->instance, fmi2Error,
                                "logStatusError", "%s", message);
    else
        fprintf(stderr, "%s: %s\n", host->instance, message);
}

/* Which Python runs the FMU, logged as information when the host turned logging on. */
static void note(void *context, const char *message) {
    const Host *host = context;
    if (host->logging && host->functions && host->functions->logger)
        host->functions->logger(host->functions->componentEnvironment, host->instance, fmi2OK, "logAll", "%s",
                                message);
}

/* Loads the forwarded functions from pythonfmu's binary; returns the name of a missing one. */
static const char *bind(void *lib) {
    FORWARDED(PYSTART_BIND)
    PYSTART_BIND(fmi2Instantiate, , )
    PYSTART_BIND(fmi2FreeInstance, , )
    PYSTART_BIND(fmi2GetBooleanStatus, , )
    return NULL;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    Host host = {functions, instanceName ? instanceName : "?", loggingOn};
    char resources[4096];
    if (!fmuResourceLocation || pystart_uri_to_path(fmuResourceLocation, resources, sizeof resources)) {
        report(&host, "fmuResourceLocation is not a local file URI; the FMU needs its resources folder");
        return NULL;
    }
    if (!pystart_launch(resources, (const void *)&fmi2Instantiate, PYTHONFMU_BINARY, bind, &bound, report, note, &host))
        return NULL;
    char handed[sizeof resources + 64];
    if (pystart_pythonfmu_location(resources, fmuResourceLocation, 1, "pythonfmu's binary", handed, sizeof handed, report, &host))
        return NULL;
    return real_fmi2Instantiate(instanceName, fmuType, fmuGUID, handed, functions, visible, loggingOn);
}

void fmi2FreeInstance(fmi2Component c) {
    if (real_fmi2FreeInstance) real_fmi2FreeInstance(c);
}
