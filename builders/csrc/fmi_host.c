/* A minimal FMI co-simulation host in C: no Python in the process, for `quadfmu check` and the tests.
 * Compiled as fmi2_host for FMI 2.0 and, with -DFMI3, as fmi3_host for FMI 3.0; for Linux and, with
 * mingw-w64, for Windows (fmi2_host.exe), with platform.h's seam.
 *
 * usage: fmi2_host [-l] [-r ROUNDS] [-a ALIVE] [-p LIBRARY] [-s VR=VALUE]... BINARY RESOURCE_URI GUID STOP STEP [VR...]
 *        fmi3_host [-l] [-r ROUNDS] [-a ALIVE] [-p LIBRARY] [-s VR=VALUE]... BINARY RESOURCE_PATH TOKEN STOP STEP [VR...]
 *
 * Loads BINARY, then ROUNDS times (default 1): instantiates ALIVE instances (default 1), all alive at
 * once, sets the Reals given with -s before initialisation, initialises them, steps them together
 * from 0 to STOP by STEP, terminates and frees them. After each step it prints one CSV row per
 * instance: round, instance, time, then the Reals with the value references VR. It unloads the
 * binary at the end, as hosts do. -l turns the FMU's logging on; messages go to standard error. -p loads
 * LIBRARY first, as a host that embeds Python has its Python library loaded before any FMU.
 * An FMI 3.0 FMU that sets terminateSimulation ends the round after that step.
 * Exit status: 0 when every call returned OK (or warning), 1 when one failed, 2 for bad usage or
 * a binary that does not load.
 *
 * On Windows it takes its arguments as wide strings (wmain) and passes them on as UTF-8, as it passes every
 * path to platform.h's seam: a BINARY or RESOURCE folder named in any script loads.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "platform.h"

#ifdef _WIN32
#include <windows.h>
#endif

#ifdef FMI3
#include "fmi3Functions.h"
#define HOST "fmi3_host"
#define INSTANTIATE "fmi3InstantiateCoSimulation"
#define V(name) fmi3##name /* a type or constant of the FMI version */
#else
#include "fmi2Functions.h"
#define HOST "fmi2_host"
#define INSTANTIATE "fmi2Instantiate"
#define V(name) fmi2##name
#endif

#define MAX_ALIVE 16
#define MAX_VALUES 64

#ifdef FMI3
static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
    fprintf(stderr, "[%d] %s: %s\n", (int)status, env ? (const char *)env : "?", message);
}
#else
static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    va_list args;
    va_start(args, message);
    fprintf(stderr, "[%d] %s: ", (int)status, name ? name : "?");
    vfprintf(stderr, message, args);
    fprintf(stderr, "\n");
    va_end(args);
}
#endif

static void *load(void *lib, const char *name) {
    void *f = plat_sym(lib, name);
    if (!f) {
        fprintf(stderr, HOST ": the binary has no %s\n", name);
        exit(2);
    }
    return f;
}

#define FAIL(call, who)                                                        \
    do {                                                                       \
        V(Status) s_ = (call);                                                 \
        if (s_ > V(Warning)) {                                                 \
            fprintf(stderr, HOST ": %s returned %d (instance %d)\n", #call, (int)s_, who); \
            return 1;                                                          \
        }                                                                      \
    } while (0)

static int host(int argc, char **argv) {
    int rounds = 1, alive = 1, logging = 0, opt, nset = 0;
    V(ValueReference) set_vr[MAX_VALUES];
    double set_value[MAX_VALUES];
    const char *preload = NULL;
    while ((opt = getopt(argc, argv, "lr:a:p:s:")) != -1) {
        if (opt == 'l') logging = 1;
        else if (opt == 'p') preload = optarg;
        else if (opt == 'r') rounds = atoi(optarg);
        else if (opt == 'a') alive = atoi(optarg);
        else if (opt == 's' && nset < MAX_VALUES && strchr(optarg, '=')) {
            set_vr[nset] = (V(ValueReference))strtoul(optarg, NULL, 10);
            set_value[nset++] = strtod(strchr(optarg, '=') + 1, NULL);
        } else {
            optind = argc + 1;
            break;
        }
    }
    if (argc - optind < 5 || rounds < 1 || alive < 1 || alive > MAX_ALIVE || argc - optind - 5 > MAX_VALUES) {
        fprintf(stderr, "usage: " HOST " [-l] [-r ROUNDS] [-a ALIVE] [-p LIBRARY] [-s VR=VALUE]... "
                        "BINARY RESOURCES GUID STOP STEP [VR...]\n");
        return 2;
    }
    const char *binary = argv[optind], *uri = argv[optind + 1], *guid = argv[optind + 2];
    double stop = atof(argv[optind + 3]), h = atof(argv[optind + 4]);
    size_t nvr = (size_t)(argc - optind - 5);
    V(ValueReference) vr[MAX_VALUES];
    for (size_t i = 0; i < nvr; i++) vr[i] = (V(ValueReference))strtoul(argv[optind + 5 + (int)i], NULL, 10);
    if (h <= 0 || stop < 0) {
        fprintf(stderr, HOST ": STEP must be > 0 and STOP >= 0\n");
        return 2;
    }

    if (preload && !plat_open(preload, 1)) {
        fprintf(stderr, HOST ": cannot load %s: %s\n", preload, plat_error());
        return 2;
    }
    void *lib = plat_open(binary, 0);
    if (!lib) {
        fprintf(stderr, HOST ": cannot load %s: %s\n", binary, plat_error());
        return 2;
    }
#ifdef FMI3
    fmi3InstantiateCoSimulationTYPE *instantiate = load(lib, INSTANTIATE);
    fmi3EnterInitializationModeTYPE *enter = load(lib, "fmi3EnterInitializationMode");
    fmi3ExitInitializationModeTYPE *leave = load(lib, "fmi3ExitInitializationMode");
    fmi3SetFloat64TYPE *set_real = load(lib, "fmi3SetFloat64");
    fmi3GetFloat64TYPE *get_real = load(lib, "fmi3GetFloat64");
    fmi3DoStepTYPE *do_step = load(lib, "fmi3DoStep");
    fmi3TerminateTYPE *terminate = load(lib, "fmi3Terminate");
    fmi3FreeInstanceTYPE *free_instance = load(lib, "fmi3FreeInstance");
    char names[MAX_ALIVE][32];
#else
    fmi2InstantiateTYPE *instantiate = load(lib, INSTANTIATE);
    fmi2SetupExperimentTYPE *setup = load(lib, "fmi2SetupExperiment");
    fmi2EnterInitializationModeTYPE *enter = load(lib, "fmi2EnterInitializationMode");
    fmi2ExitInitializationModeTYPE *leave = load(lib, "fmi2ExitInitializationMode");
    fmi2SetRealTYPE *set_real = load(lib, "fmi2SetReal");
    fmi2GetRealTYPE *get_real = load(lib, "fmi2GetReal");
    fmi2DoStepTYPE *do_step = load(lib, "fmi2DoStep");
    fmi2TerminateTYPE *terminate = load(lib, "fmi2Terminate");
    fmi2FreeInstanceTYPE *free_instance = load(lib, "fmi2FreeInstance");
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
#endif
    long steps = (long)(stop / h + 0.5);
    double values[MAX_VALUES];

    for (int r = 0; r < rounds; r++) {
        void *c[MAX_ALIVE];
        for (int i = 0; i < alive; i++) {
#ifdef FMI3
            char *name = names[i];
            snprintf(name, sizeof names[i], HOST "%d", i);
            c[i] = instantiate(name, guid, uri, fmi3False, logging ? fmi3True : fmi3False, fmi3False, fmi3False, NULL,
                               0, name, logger, NULL);
#else
            char name[32];
            snprintf(name, sizeof name, HOST "%d", i);
            c[i] = instantiate(name, fmi2CoSimulation, guid, uri, &cb, fmi2False, logging ? fmi2True : fmi2False);
#endif
            if (!c[i]) {
                fprintf(stderr, HOST ": " INSTANTIATE " returned NULL (instance %d)\n", i);
                return 1;
            }
        }
        for (int i = 0; i < alive; i++) {
#ifdef FMI3
            FAIL(enter(c[i], fmi3False, 0.0, 0.0, fmi3True, stop), i);
            if (nset) FAIL(set_real(c[i], set_vr, (size_t)nset, set_value, (size_t)nset), i);
#else
            FAIL(setup(c[i], fmi2False, 0.0, 0.0, fmi2True, stop), i);
            FAIL(enter(c[i]), i);
            if (nset) FAIL(set_real(c[i], set_vr, (size_t)nset, set_value), i);
#endif
            FAIL(leave(c[i]), i);
        }
        int ended = 0;
        for (long k = 0; k < steps && !ended; k++) {
            for (int i = 0; i < alive; i++) {
#ifdef FMI3
                fmi3Boolean event = fmi3False, stop_now = fmi3False, early = fmi3False;
                fmi3Float64 reached = 0.0;
                FAIL(do_step(c[i], k * h, h, fmi3True, &event, &stop_now, &early, &reached), i);
                if (stop_now) ended = 1;
                if (nvr) FAIL(get_real(c[i], vr, nvr, values, nvr), i);
#else
                FAIL(do_step(c[i], k * h, h, fmi2True), i);
                if (nvr) FAIL(get_real(c[i], vr, nvr, values), i);
#endif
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
    plat_close(lib);
    return 0;
}

#ifdef _WIN32
int wmain(int argc, wchar_t **wargv) {
    char **argv = calloc((size_t)argc + 1, sizeof *argv);
    for (int i = 0; argv && i < argc; i++) {
        int n = WideCharToMultiByte(CP_UTF8, 0, wargv[i], -1, NULL, 0, NULL, NULL);
        if (n <= 0 || !(argv[i] = malloc((size_t)n)) || plat_to_utf8(wargv[i], argv[i], (size_t)n)) {
            fprintf(stderr, HOST ": argument %d is not valid text\n", i);
            return 2;
        }
    }
    return argv ? host(argc, argv) : 2;
}
#else
int main(int argc, char **argv) { return host(argc, argv); }
#endif
