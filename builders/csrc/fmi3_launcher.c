/* The FMI 3.0 binary of the project's pythonfmu3 FMUs: starts Python (pystart.c), then forwards
 * every FMI call to pythonfmu3's own binary, which lies beside this one in binaries/<platform>/ (platform.h names it).
 *
 * Three calls do more than forward:
 * - fmi3InstantiateCoSimulation: on the first call, makes sure Python runs in this process and loads
 *   pythonfmu3's binary; when that fails it logs why, with the fix, through the host's logger
 *   (whatever loggingOn says) and returns NULL.
 * - fmi3EnterInitializationMode: pythonfmu3 0.3.4 does not pass the start time to Python; it is
 *   set first as the value of the independent variable (value reference TIME_VR, see
 *   fmus/fmi3_slave.py), which starts the slave's clock there.
 * - fmi3DoStep: pythonfmu3 0.3.4 writes neither eventHandlingNeeded nor earlyReturn, and
 *   terminateSimulation only when the slave says; all three are cleared before the call.
 */
#include <stdio.h>
#include <string.h>

#include "fmi3Functions.h"
#include "pystart.h"

#define PYTHONFMU_BINARY PLAT_PYTHONFMU_BINARY
#define TIME_VR 2147483647u /* fmus/fmi3_slave.py */

/* The calls forwarded as they are: name, parameters, arguments. */
#define FORWARDED(X) \
    X(fmi3SetDebugLogging, (fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories, const fmi3String categories[]), (instance, loggingOn, nCategories, categories)) \
    X(fmi3ExitInitializationMode, (fmi3Instance instance), (instance)) \
    X(fmi3EnterEventMode, (fmi3Instance instance), (instance)) \
    X(fmi3Terminate, (fmi3Instance instance), (instance)) \
    X(fmi3Reset, (fmi3Instance instance), (instance)) \
    X(fmi3GetFloat32, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Float32 values[], size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3GetFloat64, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Float64 values[], size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3GetInt8, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Int8 values[], size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3GetUInt8, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3UInt8 values[], size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3GetInt16, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Int16 values[], size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3GetUInt16, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3UInt16 values[], size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3GetInt32, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Int32 values[], size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3GetUInt32, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3UInt32 values[], size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3GetInt64, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Int64 values[], size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3GetUInt64, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3UInt64 values[], size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3GetBoolean, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Boolean values[], size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3GetString, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3String values[], size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3GetBinary, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, size_t valueSizes[], fmi3Binary values[], size_t nValues), (instance, valueReferences, nValueReferences, valueSizes, values, nValues)) \
    X(fmi3GetClock, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Clock values[]), (instance, valueReferences, nValueReferences, values)) \
    X(fmi3SetFloat32, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Float32 values[], size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3SetFloat64, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Float64 values[], size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3SetInt8, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Int8 values[], size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3SetUInt8, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3UInt8 values[], size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3SetInt16, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Int16 values[], size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3SetUInt16, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3UInt16 values[], size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3SetInt32, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Int32 values[], size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3SetUInt32, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3UInt32 values[], size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3SetInt64, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Int64 values[], size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3SetUInt64, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3UInt64 values[], size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3SetBoolean, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Boolean values[], size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3SetString, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3String values[], size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3SetBinary, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const size_t valueSizes[], const fmi3Binary values[], size_t nValues), (instance, valueReferences, nValueReferences, valueSizes, values, nValues)) \
    X(fmi3SetClock, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Clock values[]), (instance, valueReferences, nValueReferences, values)) \
    X(fmi3GetNumberOfVariableDependencies, (fmi3Instance instance, fmi3ValueReference valueReference, size_t* nDependencies), (instance, valueReference, nDependencies)) \
    X(fmi3GetVariableDependencies, (fmi3Instance instance, fmi3ValueReference dependent, size_t elementIndicesOfDependent[], fmi3ValueReference independents[], size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[], size_t nDependencies), (instance, dependent, elementIndicesOfDependent, independents, elementIndicesOfIndependents, dependencyKinds, nDependencies)) \
    X(fmi3GetFMUState, (fmi3Instance instance, fmi3FMUState* FMUState), (instance, FMUState)) \
    X(fmi3SetFMUState, (fmi3Instance instance, fmi3FMUState FMUState), (instance, FMUState)) \
    X(fmi3FreeFMUState, (fmi3Instance instance, fmi3FMUState* FMUState), (instance, FMUState)) \
    X(fmi3SerializedFMUStateSize, (fmi3Instance instance, fmi3FMUState FMUState, size_t* size), (instance, FMUState, size)) \
    X(fmi3SerializeFMUState, (fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[], size_t size), (instance, FMUState, serializedState, size)) \
    X(fmi3DeserializeFMUState, (fmi3Instance instance, const fmi3Byte serializedState[], size_t size, fmi3FMUState* FMUState), (instance, serializedState, size, FMUState)) \
    X(fmi3GetDirectionalDerivative, (fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns, const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[], size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity), (instance, unknowns, nUnknowns, knowns, nKnowns, seed, nSeed, sensitivity, nSensitivity)) \
    X(fmi3GetAdjointDerivative, (fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns, const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[], size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity), (instance, unknowns, nUnknowns, knowns, nKnowns, seed, nSeed, sensitivity, nSensitivity)) \
    X(fmi3EnterConfigurationMode, (fmi3Instance instance), (instance)) \
    X(fmi3ExitConfigurationMode, (fmi3Instance instance), (instance)) \
    X(fmi3GetIntervalDecimal, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[]), (instance, valueReferences, nValueReferences, intervals, qualifiers)) \
    X(fmi3GetIntervalFraction, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[]), (instance, valueReferences, nValueReferences, counters, resolutions, qualifiers)) \
    X(fmi3GetShiftDecimal, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Float64 shifts[]), (instance, valueReferences, nValueReferences, shifts)) \
    X(fmi3GetShiftFraction, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[]), (instance, valueReferences, nValueReferences, counters, resolutions)) \
    X(fmi3SetIntervalDecimal, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Float64 intervals[]), (instance, valueReferences, nValueReferences, intervals)) \
    X(fmi3SetIntervalFraction, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]), (instance, valueReferences, nValueReferences, counters, resolutions)) \
    X(fmi3SetShiftDecimal, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Float64 shifts[]), (instance, valueReferences, nValueReferences, shifts)) \
    X(fmi3SetShiftFraction, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]), (instance, valueReferences, nValueReferences, counters, resolutions)) \
    X(fmi3EvaluateDiscreteStates, (fmi3Instance instance), (instance)) \
    X(fmi3UpdateDiscreteStates, (fmi3Instance instance, fmi3Boolean* discreteStatesNeedUpdate, fmi3Boolean* terminateSimulation, fmi3Boolean* nominalsOfContinuousStatesChanged, fmi3Boolean* valuesOfContinuousStatesChanged, fmi3Boolean* nextEventTimeDefined, fmi3Float64* nextEventTime), (instance, discreteStatesNeedUpdate, terminateSimulation, nominalsOfContinuousStatesChanged, valuesOfContinuousStatesChanged, nextEventTimeDefined, nextEventTime)) \
    X(fmi3EnterContinuousTimeMode, (fmi3Instance instance), (instance)) \
    X(fmi3CompletedIntegratorStep, (fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean* enterEventMode, fmi3Boolean* terminateSimulation), (instance, noSetFMUStatePriorToCurrentPoint, enterEventMode, terminateSimulation)) \
    X(fmi3SetTime, (fmi3Instance instance, fmi3Float64 time), (instance, time)) \
    X(fmi3SetContinuousStates, (fmi3Instance instance, const fmi3Float64 continuousStates[], size_t nContinuousStates), (instance, continuousStates, nContinuousStates)) \
    X(fmi3GetContinuousStateDerivatives, (fmi3Instance instance, fmi3Float64 derivatives[], size_t nContinuousStates), (instance, derivatives, nContinuousStates)) \
    X(fmi3GetEventIndicators, (fmi3Instance instance, fmi3Float64 eventIndicators[], size_t nEventIndicators), (instance, eventIndicators, nEventIndicators)) \
    X(fmi3GetContinuousStates, (fmi3Instance instance, fmi3Float64 continuousStates[], size_t nContinuousStates), (instance, continuousStates, nContinuousStates)) \
    X(fmi3GetNominalsOfContinuousStates, (fmi3Instance instance, fmi3Float64 nominals[], size_t nContinuousStates), (instance, nominals, nContinuousStates)) \
    X(fmi3GetNumberOfEventIndicators, (fmi3Instance instance, size_t* nEventIndicators), (instance, nEventIndicators)) \
    X(fmi3GetNumberOfContinuousStates, (fmi3Instance instance, size_t* nContinuousStates), (instance, nContinuousStates)) \
    X(fmi3EnterStepMode, (fmi3Instance instance), (instance)) \
    X(fmi3GetOutputDerivatives, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Int32 orders[], fmi3Float64 values[], size_t nValues), (instance, valueReferences, nValueReferences, orders, values, nValues)) \
    X(fmi3ActivateModelPartition, (fmi3Instance instance, fmi3ValueReference clockReference, fmi3Float64 activationTime), (instance, clockReference, activationTime))

FORWARDED(PYSTART_POINTER)
static fmi3InstantiateCoSimulationTYPE *real_fmi3InstantiateCoSimulation;
static fmi3FreeInstanceTYPE *real_fmi3FreeInstance;
static fmi3EnterInitializationModeTYPE *real_fmi3EnterInitializationMode;
static fmi3DoStepTYPE *real_fmi3DoStep;
static int bound = 0; /* whether the functions above are bound */

#define FORWARD(name, params, args) \
    fmi3Status name params { return real_##name ? real_##name args : fmi3Error; }
FORWARDED(FORWARD)

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    return NULL; /* co-simulation only */
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
    return NULL; /* co-simulation only */
}

typedef struct {
    fmi3LogMessageCallback logger;
    fmi3InstanceEnvironment environment;
    const char *instance;
    fmi3Boolean logging; /* loggingOn */
} Host;

static void report(void *context, const char *message) {
    const Host *host = context;
    if (host->logger)
        host->logger(host->environment, fmi3Error, "logStatusError", message);
    else
        fprintf(stderr, "%s: %s\n", host->instance, message);
}

/* Which Python runs the FMU, logged as information when the host turned logging on. */
static void note(void *context, const char *message) {
    const Host *host = context;
    if (host->logging && host->logger) host->logger(host->environment, fmi3OK, "logAll", message);
}

/* Loads the forwarded functions from pythonfmu3's binary; returns the name of a missing one. */
static const char *bind(void *lib) {
    FORWARDED(PYSTART_BIND)
    PYSTART_BIND(fmi3InstantiateCoSimulation, , )
    PYSTART_BIND(fmi3FreeInstance, , )
    PYSTART_BIND(fmi3EnterInitializationMode, , )
    PYSTART_BIND(fmi3DoStep, , )
    return NULL;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    Host host = {logMessage, instanceEnvironment, instanceName ? instanceName : "?", loggingOn};
    char resources[4096];
    if (!resourcePath || !*resourcePath) {
        report(&host, "no resourcePath; the FMU needs its resources folder");
        return NULL;
    }
    /* FMI 3.0 passes a path; a file URI, as some hosts still pass, is accepted too */
    if (strncmp(resourcePath, "file:", 5) == 0) {
        if (pystart_uri_to_path(resourcePath, resources, sizeof resources)) {
            report(&host, "resourcePath is a URI that is not a local file; the FMU needs its resources folder");
            return NULL;
        }
    } else {
        snprintf(resources, sizeof resources, "%s", resourcePath);
        size_t n = strlen(resources);
        while (n > 1 && resources[n - 1] == '/') resources[--n] = '\0';
    }
    if (!pystart_launch(resources, (const void *)&fmi3InstantiateCoSimulation, PYTHONFMU_BINARY, bind, &bound, report,
                        note, &host))
        return NULL;
    char handed[sizeof resources + 64];
    int uri = strncmp(resourcePath, "file:", 5) == 0;
    if (pystart_pythonfmu_location(resources, resourcePath, uri, "pythonfmu3's binary", handed, sizeof handed, report, &host))
        return NULL;
    return real_fmi3InstantiateCoSimulation(instanceName, instantiationToken, handed, visible, loggingOn,
                                            eventModeUsed, earlyReturnAllowed, requiredIntermediateVariables,
                                            nRequiredIntermediateVariables, instanceEnvironment, logMessage,
                                            intermediateUpdate);
}

void fmi3FreeInstance(fmi3Instance c) {
    if (real_fmi3FreeInstance) real_fmi3FreeInstance(c);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    if (!real_fmi3EnterInitializationMode || !real_fmi3SetFloat64) return fmi3Error;
    const fmi3ValueReference vr = TIME_VR;
    fmi3Status status = real_fmi3SetFloat64(c, &vr, 1, &startTime, 1);
    if (status > fmi3Warning) return status;
    return real_fmi3EnterInitializationMode(c, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime);
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *eventHandlingNeeded,
                      fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    if (!real_fmi3DoStep) return fmi3Error;
    *eventHandlingNeeded = *terminateSimulation = *earlyReturn = fmi3False;
    return real_fmi3DoStep(c, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint,
                           eventHandlingNeeded, terminateSimulation, earlyReturn, lastSuccessfulTime);
}
