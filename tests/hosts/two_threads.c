/* An FMI 2.0 host with no Python in it that instantiates several FMUs from threads at the same moment.
 *
 * usage: two_threads STOP STEP BINARY RESOURCE_URI GUID VR [BINARY RESOURCE_URI GUID VR]...
 *
 * Loads each BINARY, then starts one thread per FMU. The threads wait for each other at a barrier
 * and call fmi2Instantiate together, so that the FMUs' launchers start Python at the same moment;
 * then each initialises its FMU, steps it from 0 to STOP by STEP, and prints "index value" with the
 * Real of value reference VR at STOP. Exit status: 0 when every call of every thread returned OK,
 * 1 when one failed, 2 for bad usage or a binary that does not load.
 */
#include <dlfcn.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#include "fmi2Functions.h"

#define MAX_FMUS 8

typedef struct {
    int index;
    const char *uri, *guid;
    fmi2ValueReference vr;
    double stop, step, value;
    int failed;
    fmi2InstantiateTYPE *instantiate;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2DoStepTYPE *step_fn;
    fmi2GetRealTYPE *get_real;
    fmi2TerminateTYPE *terminate;
    fmi2FreeInstanceTYPE *free_instance;
} Fmu;

static pthread_barrier_t barrier;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    va_list args;
    va_start(args, message);
    fprintf(stderr, "[%d] %s: ", (int)status, name ? name : "?");
    vfprintf(stderr, message, args);
    fprintf(stderr, "\n");
    va_end(args);
}

static void *symbol(void *lib, const char *name) {
    void *f = dlsym(lib, name);
    if (!f) {
        fprintf(stderr, "two_threads: the binary has no %s\n", name);
        exit(2);
    }
    return f;
}

static void *run(void *arg) {
    Fmu *f = arg;
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    char name[32];
    snprintf(name, sizeof name, "thread%d", f->index);
    pthread_barrier_wait(&barrier);
    fmi2Component c = f->instantiate(name, fmi2CoSimulation, f->guid, f->uri, &callbacks, fmi2False, fmi2False);
    if (!c) {
        fprintf(stderr, "two_threads: fmi2Instantiate of FMU %d returned NULL\n", f->index);
        f->failed = 1;
        return NULL;
    }
    int n = (int)(f->stop / f->step + 0.5);
    f->failed = f->setup(c, fmi2False, 0.0, 0.0, fmi2True, f->stop) > fmi2Warning || f->enter(c) > fmi2Warning ||
                f->exit_init(c) > fmi2Warning;
    for (int k = 0; k < n && !f->failed; k++)  /* time as t0 + k*h */
        f->failed = f->step_fn(c, k * f->step, f->step, fmi2True) > fmi2Warning;
    if (!f->failed) f->failed = f->get_real(c, &f->vr, 1, &f->value) > fmi2Warning;
    if (!f->failed) f->failed = f->terminate(c) > fmi2Warning;
    f->free_instance(c);
    return NULL;
}

int main(int argc, char **argv) {
    if (argc < 7 || (argc - 3) % 4 || (argc - 3) / 4 > MAX_FMUS) {
        fprintf(stderr, "usage: two_threads STOP STEP BINARY RESOURCE_URI GUID VR [BINARY RESOURCE_URI GUID VR]...\n");
        return 2;
    }
    int count = (argc - 3) / 4;
    Fmu fmus[MAX_FMUS] = {{0}};
    pthread_t threads[MAX_FMUS];
    for (int k = 0; k < count; k++) {
        char **a = argv + 3 + 4 * k;
        void *lib = dlopen(a[0], RTLD_NOW | RTLD_LOCAL);
        if (!lib) {
            fprintf(stderr, "two_threads: cannot load %s: %s\n", a[0], dlerror());
            return 2;
        }
        Fmu *f = &fmus[k];
        f->index = k, f->uri = a[1], f->guid = a[2], f->vr = (fmi2ValueReference)strtoul(a[3], NULL, 10);
        f->stop = atof(argv[1]), f->step = atof(argv[2]);
        f->instantiate = symbol(lib, "fmi2Instantiate");
        f->setup = symbol(lib, "fmi2SetupExperiment");
        f->enter = symbol(lib, "fmi2EnterInitializationMode");
        f->exit_init = symbol(lib, "fmi2ExitInitializationMode");
        f->step_fn = symbol(lib, "fmi2DoStep");
        f->get_real = symbol(lib, "fmi2GetReal");
        f->terminate = symbol(lib, "fmi2Terminate");
        f->free_instance = symbol(lib, "fmi2FreeInstance");
    }
    pthread_barrier_init(&barrier, NULL, (unsigned)count);
    for (int k = 0; k < count; k++) pthread_create(&threads[k], NULL, run, &fmus[k]);
    int failed = 0;
    for (int k = 0; k < count; k++) {
        pthread_join(threads[k], NULL);
        failed |= fmus[k].failed;
        if (!fmus[k].failed) printf("%d %.17g\n", k, fmus[k].value);
    }
    return failed ? 1 : 0;
}
