/* The part of each FMU's launcher that makes Python ready for its FMU, then loads pythonfmu's binary.
 *
 * Python itself is started once per process by libquadfmu-python.so.1 (pyruntime.c), which all
 * the project's FMUs in a process share. What is this FMU's own runs here, once per launcher:
 *
 * 1. The prelude (resources/quadfmu_prelude.py) checks that the FMU's requirements import, in
 *    any host, and that the running Python is one the FMU can run on.
 * 2. pythonfmu's binary, beside the launcher, is loaded, and an exit handler releases its
 *    interpreter guard before its static destructors run (see release_pythonfmu_state).
 */
#include "pystart.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "platform.h"
#include "pyruntime.h"

#define MESSAGE_SIZE 4096
#define FITS "fits: " /* the prelude's outcome when the FMU can run, before the Python it runs on */
#define LINE_SIZE 4096

static void *pythonfmu = NULL; /* pythonfmu's binary, once loaded (under plat_lock: Python's state is pyruntime's) */
static void (*release_state)(void) = NULL;

/* pythonfmu 0.7 keeps its interpreter guard in a static shared_ptr that the process exit destroys,
 * and then assigns to it again from the library's ELF destructor, after it was destroyed. Releasing
 * the guard through pythonfmu's own finalizePythonInterpreter() from an exit handler registered
 * after its binary was loaded (so run before its static destructors) leaves both with nothing to
 * do. The guard never finalises Python here, since Python was running before it was made. */
static void release_pythonfmu_state(void) {
    if (release_state) release_state();
}

static void fail(pystart_report report, void *context, const char *format, ...) {
    char message[MESSAGE_SIZE];
    va_list args;
    va_start(args, format);
    vsnprintf(message, sizeof message, format, args);
    va_end(args);
    report(context, message);
}

static void hex(const char *s, char *out, size_t size) {
    size_t k = 0;
    for (; *s && k + 3 < size; s++, k += 2) snprintf(out + k, 3, "%02x", (unsigned char)*s);
    out[k] = 0;
}

static void *load(const char *resources, const char *library, pystart_report report, pystart_report note,
                  void *context) {
    int started_here = 0;
    static char folder_of_binary[LINE_SIZE + 64];
    snprintf(folder_of_binary, sizeof folder_of_binary, "%s", library);
    char *separator = (char *)plat_last_separator(folder_of_binary);
    if (separator) *separator = 0;
    if (separator && plat_load_runtime(folder_of_binary)) { /* before Python and pythonfmu's binary, which import it */
        fail(report, context, "%s", plat_error());
        return NULL;
    }
    if (quadfmu_python_start(resources, report, context, &started_here)) return NULL;
    /* under this launcher's lock: static, since a host's thread may have a small stack */
    static char path[LINE_SIZE + 64], prelude[2 * sizeof path + 1], folder[2 * LINE_SIZE + 1];
    static char code[sizeof prelude + sizeof folder + 256], message[MESSAGE_SIZE];
    snprintf(path, sizeof path, "%s/quadfmu_prelude.py", resources);
    hex(path, prelude, sizeof prelude);
    hex(resources, folder, sizeof folder);
    snprintf(code, sizeof code,
             "import os\n"
             "_path = os.fsdecode(bytes.fromhex('%s'))\n"
             "with open(_path, encoding='utf-8') as _f:\n"
             "    exec(compile(_f.read(), _path, 'exec'))\n"
             "problem = prepare(os.fsdecode(bytes.fromhex('%s')), %s)\n"
             "outcome = problem or '%s' + running()\n",
             prelude, folder, started_here ? "True" : "False", FITS);
    if (quadfmu_python_exec(code, "outcome", message, sizeof message)) {
        report(context, "the FMU's prelude (resources/quadfmu_prelude.py) failed; Python printed why on standard "
               "error");
        return NULL;
    }
    if (strncmp(message, FITS, strlen(FITS))) {
        report(context, message);
        return NULL;
    }
    if (note) note(context, message + strlen(FITS));
    void *handle = plat_open(library, 0);
    if (!handle) {
        fail(report, context, "cannot load pythonfmu's binary %s: %s%s", library, plat_error(), PLAT_PYTHONFMU_NEEDS);
        return NULL;
    }
    release_state = (void (*)(void))plat_sym(handle, "finalizePythonInterpreter");
    if (release_state) plat_at_exit(release_pythonfmu_state);
    return handle;
}

void *pystart_ensure(const char *resources, const char *library, pystart_report report, pystart_report note,
                     void *context) {
    plat_lock_take();
    if (!pythonfmu) pythonfmu = load(resources, library, report, note, context);
    void *handle = pythonfmu;
    plat_lock_give();
    return handle;
}

static int hexval(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

int pystart_uri_to_path(const char *uri, char *out, size_t size) {
    const char *p;
    if (!strncmp(uri, "file:///", 8)) p = uri + 7;
    else if (!strncmp(uri, "file://localhost/", 17)) p = uri + 16;
    else if (!strncmp(uri, "file:/", 6)) p = uri + 5;
    else return -1;
    size_t k = 0;
    for (; *p; p++) {
        if (k + 1 >= size) return -1;
        if (*p == '%' && hexval(p[1]) >= 0 && hexval(p[2]) >= 0) {
            out[k++] = (char)(hexval(p[1]) * 16 + hexval(p[2]));
            p += 2;
        } else {
            out[k++] = *p;
        }
    }
    while (k > 1 && out[k - 1] == '/') k--;
    out[k] = 0;
    if (PLAT_DRIVE_LETTERS && out[0] == '/' && out[1] && out[2] == ':') memmove(out, out + 1, k); /* /C:/a */
    return 0;
}

int pystart_pythonfmu_location(const char *resources, const char *given, int uri, const char *binary, char *out,
                               size_t size, pystart_report report, void *context) {
    char plain[LINE_SIZE];
    if (plat_plain_path(resources, plain, sizeof plain)) {
        fail(report, context, "%s opens files by narrow names, and the resources folder %.600s has none: %s", binary,
             resources, plat_error());
        return -1;
    }
    const char *escape = strchr(given, '%');
    while (escape && !strncmp(escape, "%20", 3)) escape = strchr(escape + 3, '%');
    if (!strcmp(plain, resources) && !(uri && escape)) { /* as the host gave it */
        if (strlen(given) + 1 > size) {
            fail(report, context, "the resources location %.600s is too long", given);
            return -1;
        }
        memcpy(out, given, strlen(given) + 1);
        return 0;
    }
    size_t k = 0, n = strlen(given);
    if (uri) k = (size_t)snprintf(out, size, PLAT_DRIVE_LETTERS ? "file:///" : "file://");
    for (const char *p = plain; *p && k + 4 < size; p++) {
        if (uri && *p == ' ') {
            memcpy(out + k, "%20", 3);
            k += 3;
        } else {
            out[k++] = uri && *p == '\\' ? '/' : *p;
        }
    }
    if (!uri && n && (given[n - 1] == '/' || given[n - 1] == '\\') && k + 2 < size) out[k++] = given[n - 1];
    if (k + 4 >= size) {
        fail(report, context, "the resources location %.600s is too long", given);
        return -1;
    }
    out[k] = 0;
    return 0;
}

int pystart_library_folder(const void *symbol, char *out, size_t size) {
    if (plat_module_path(symbol, out, size)) return -1;
    char *separator = (char *)plat_last_separator(out);
    if (!separator) return -1;
    *separator = 0;
    return 0;
}

void *pystart_launch(const char *resources, const void *symbol, const char *binary, const char *(*bind)(void *),
                     int *bound, pystart_report report, pystart_report note, void *context) {
    char folder[LINE_SIZE], library[LINE_SIZE + 256];
    if (pystart_library_folder(symbol, folder, sizeof folder)) {
        report(context, "cannot find the folder of the FMU's binary");
        return NULL;
    }
    snprintf(library, sizeof library, "%s/%s", folder, binary);
    void *lib = pystart_ensure(resources, library, report, note, context);
    if (!lib || *bound) return lib;
    const char *missing = bind(lib);
    if (missing) {
        fail(report, context, "the binary %s beside the FMU's launcher has no %s", binary, missing);
        return NULL;
    }
    *bound = 1;
    return lib;
}
