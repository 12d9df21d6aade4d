/* A minimal FMI 2.0 co-simulation host in C: no Python in the process, for `quadfmu check` and the tests.
 *
 * usage: fmi2_host [-l] [-r ROUNDS] [-a ALIVE] [-s VR=VALUE]... BINARY RESOURCE_URI GUID STOP STEP [VR...]
 *
 * Loads BINARY, then ROUNDS times (default 1): instantiates ALIVE instances (default 1), all alive at
 * once, sets the Reals given with -s before initialisation, initialises them, steps them together
 * from 0 to STOP by STEP, terminates and frees them. After each step it prints one CSV row per
 * instance: round, instance, time, then the Reals with the value references VR. It unloads the
 * binary at the end, as hosts do. -l turns the FMU's logging on; messages go to standard error.
 * Exit status: 0 when every call returned fmi2OK (or warning), 1 when one failed, 2 for bad usage or
 * a binary that does not load.
 */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fmi2Functions.h"

#define MAX_ALIVE 16
#define MAX_VALUES 64

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    va_list args;
    va_start(args, message);
    fprintf(stderr, "[%d] %s: ", (int)status, name ? name : "?");
    vfprintf(stderr, message, args);
    fprintf(stderr, "\n");
    va_end(args);
}

static void *load(void *lib, const char *name) {
    void *f = dlsym(lib, name);
    if (!f) {
        fprintf(stderr, "fmi2_host: the binary has no %s\n", name);
        exit(2);
    }
    return f;
}

#define FAIL(call, who)                                                        \
    do {                                                                       \
        fmi2Status s_ = (call);                                                \
        if (s_ > fmi2Warning) {                                                \
            fprintf(stderr, "fmi2_host: %s returned %d (instance %d)\n", #call, (int)s_, who); \
            return 1;                                                          \
        }                                                                      \
    } while (0)

int main(int argc, char **argv) {
    int rounds = 1, alive = 1, logging = 0, opt, nset = 0;
    fmi2ValueReference set_vr[MAX_VALUES];
    fmi2Real set_value[MAX_VALUES];
    while ((opt = getopt(argc, argv, "lr:a:s:")) != -1) {
        if (opt == 'l') logging = 1;
        else if (opt == 'r') rounds = atoi(optarg);
        else if (opt == 'a') alive = atoi(optarg);
        else if (opt == 's' && nset < MAX_VALUES && strchr(optarg, '=')) {
            set_vr[nset] = (fmi2ValueReference)strtoul(optarg, NULL, 10);
            set_value[nset++] = strtod(strchr(optarg, '=') + 1, NULL);
        } else {
            optind = argc + 1;
            break;
        }
    }
    if (argc - optind < 5 || rounds < 1 || alive < 1 || alive > MAX_ALIVE || argc - optind - 5 > MAX_VALUES) {
        fprintf(stderr, "usage: fmi2_host [-l] [-r ROUNDS] [-a ALIVE] [-s VR=VALUE]... "
                        "BINARY RESOURCE_URI GUID STOP STEP [VR...]\n");
        return 2;
    }
    const char *binary = argv[optind], *uri = argv[optind + 1], *guid = argv[optind + 2];
    double stop = atof(argv[optind + 3]), h = atof(argv[optind + 4]);
    size_t nvr = (size_t)(argc - optind - 5);
    fmi2ValueReference vr[MAX_VALUES];
    for (size_t i = 0; i < nvr; i++) vr[i] = (fmi2ValueReference)strtoul(argv[optind + 5 + (int)i], NULL, 10);
    if (h <= 0 || stop < 0) {
        fprintf(stderr, "fmi2_host: STEP must be > 0 and STOP >= 0\n");
        return 2;
    }

    void *lib = dlopen(binary, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "fmi2_host: dlopen: %s\n", dlerror());
        return 2;
    }
    fmi2InstantiateTYPE *instantiate = load(lib, "fmi2Instantiate");
    fmi2SetupExperimentTYPE *setup = load(lib, "fmi2SetupExperiment");
    fmi2EnterInitializationModeTYPE *enter = load(lib, "fmi2EnterInitializationMode");
    fmi2ExitInitializationModeTYPE *leave = load(lib, "fmi2ExitInitializationMode");
    fmi2SetRealTYPE *set_real = load(lib, "fmi2SetReal");
    fmi2GetRealTYPE *get_real = load(lib, "fmi2GetReal");
    fmi2DoStepTYPE *do_step = load(lib, "fmi2DoStep");
    fmi2TerminateTYPE *terminate = load(lib, "fmi2Terminate");
    fmi2FreeInstanceTYPE *free_instance = load(lib, "fmi2FreeInstance");
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    long steps = (long)(stop / h + 0.5);
    fmi2Real values[MAX_VALUES];

    for (int r = 0; r < rounds; r++) {
        fmi2Component c[MAX_ALIVE];
        for (int i = 0; i < alive; i++) {
            char name[32];
            snprintf(name, sizeof name, "fmi2_host%d", i);
            c[i] = instantiate(name, fmi2CoSimulation, guid, uri, &cb, fmi2False, logging ? fmi2True : fmi2False);
            if (!c[i]) {
                fprintf(stderr, "fmi2_host: fmi2Instantiate returned NULL (instance %d)\n", i);
                return 1;
            }
        }
        for (int i = 0; i < alive; i++) {
            FAIL(setup(c[i], fmi2False, 0.0, 0.0, fmi2True, stop), i);
            FAIL(enter(c[i]), i);
            if (nset) FAIL(set_real(c[i], set_vr, (size_t)nset, set_value), i);
            FAIL(leave(c[i]), i);
        }
        for (long k = 0; k < steps; k++) {
            for (int i = 0; i < alive; i++) {
                FAIL(do_step(c[i], k * h, h, fmi2True), i);
                if (nvr) FAIL(get_real(c[i], vr, nvr, values), i);
                printf("%d,%d,%.17g", r, i, (k + 1) * h);
                for (size_t j = 0; j < nvr; j++) printf(",%.17g", values[j]);
                printf("\n");
            }
        }
        for (int i = 0; i < alive; i++) {
            FAIL(terminate(c[i]), i);
            free_instance(c[i]);
        }
    }
    fflush(stdout);
    dlclose(lib);
    return 0;
}
