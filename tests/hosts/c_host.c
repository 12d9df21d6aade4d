/* A minimal FMI 2.0 co-simulation host in C, for testing the FMUs outside any Python host.
 *
 * usage: c_host BINARY RESOURCE_URI GUID VR STEPS STEP
 * Instantiates the FMU, initialises it, takes STEPS steps of STEP seconds and prints the Real
 * with value reference VR after each step; messages from the FMU go to standard error.
 */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void *Component;
typedef void (*Logger)(void *, const char *, int, const char *, const char *, ...);
typedef struct {
    Logger logger;
    void *(*allocate)(size_t, size_t);
    void (*release)(void *);
    void *step_finished;
    void *environment;
} Callbacks;

static void logger(void *env, const char *name, int status, const char *category, const char *message, ...) {
    va_list args;
    va_start(args, message);
    fprintf(stderr, "[%d] %s: ", status, name);
    vfprintf(stderr, message, args);
    fprintf(stderr, "\n");
    va_end(args);
}

typedef Component (*Instantiate)(const char *, int, const char *, const char *, const Callbacks *, int, int);
typedef int (*Setup)(Component, int, double, double, int, double);
typedef int (*Call)(Component);
typedef int (*DoStep)(Component, double, double, int);
typedef int (*GetReal)(Component, const unsigned int *, size_t, double *);
typedef void (*FreeInstance)(Component);

static void *load(void *lib, const char *name) {
    void *f = dlsym(lib, name);
    if (!f) { fprintf(stderr, "missing %s\n", name); exit(2); }
    return f;
}

int main(int argc, char **argv) {
    if (argc != 7) { fprintf(stderr, "usage: c_host BINARY RESOURCE_URI GUID VR STEPS STEP\n"); return 2; }
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "dlopen: %s\n", dlerror()); return 2; }
    Instantiate fmi2Instantiate = (Instantiate)load(lib, "fmi2Instantiate");
    Setup fmi2SetupExperiment = (Setup)load(lib, "fmi2SetupExperiment");
    Call fmi2EnterInitializationMode = (Call)load(lib, "fmi2EnterInitializationMode");
    Call fmi2ExitInitializationMode = (Call)load(lib, "fmi2ExitInitializationMode");
    DoStep fmi2DoStep = (DoStep)load(lib, "fmi2DoStep");
    GetReal fmi2GetReal = (GetReal)load(lib, "fmi2GetReal");
    Call fmi2Terminate = (Call)load(lib, "fmi2Terminate");
    FreeInstance fmi2FreeInstance = (FreeInstance)load(lib, "fmi2FreeInstance");
    Callbacks cb = {logger, calloc, free, NULL, NULL};
    Component c = fmi2Instantiate("c_host", 1, argv[3], argv[2], &cb, 0, 1);
    if (!c) { fprintf(stderr, "fmi2Instantiate failed\n"); return 1; }
    unsigned int vr = (unsigned int)atoi(argv[4]);
    int steps = atoi(argv[5]);
    double h = atof(argv[6]), value = 0.0;
    if (fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) || fmi2EnterInitializationMode(c) || fmi2ExitInitializationMode(c)) {
        fprintf(stderr, "initialisation failed\n");
        return 1;
    }
    for (int k = 0; k < steps; k++) {
        int status = fmi2DoStep(c, k * h, h, 1);
        if (status != 0) { fprintf(stderr, "fmi2DoStep returned %d\n", status); return 1; }
        fmi2GetReal(c, &vr, 1, &value);
        printf("%.17g %.17g\n", (k + 1) * h, value);
    }
    fmi2Terminate(c);
    fmi2FreeInstance(c);
    return 0;
}
