/* Starting Python once per process for the project's FMUs: libquadfmu-python.so.1 (pyruntime.h).
 *
 * pythonfmu's binary calls Python's C API but is not linked against libpython: it only works in a
 * process that already has Python's symbols. And when it has to start Python itself, it finalises
 * the interpreter from a destructor that runs while the process exits, after the extension modules
 * that Python loaded have run their own exit-time destructors, and the host crashes after its last
 * FMI call. This library prevents both, before pythonfmu's binary is even loaded:
 *
 * 1. Python's symbols: if the process has none (the host is not Python), pyfind() finds a Python
 *    and pyfind_load() loads it: on Linux with RTLD_GLOBAL, so that pythonfmu's binary and the
 *    extension modules both find its symbols; on Windows python3X.dll and then python3.dll, so that
 *    pythonfmu's binary, which imports python3.dll, binds to the one loaded.
 * 2. The interpreter: if it is not initialised, it is started here with its home and program
 *    name set and no signal handlers (the host owns them), and the site folders of the Python
 *    found are added. It is never finalised: pythonfmu sees an initialised Python and leaves it
 *    alone, and the process exit takes it down without running its teardown.
 *
 * Every Python function is looked up at run time in the Python found (pyapi.h declares the few of
 * the stable ABI it calls), so that one build works with any CPython from 3.10 on, needs no Python
 * headers to build, and a missing Python is a message and not a failed load.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "platform.h"
#include "pyapi.h"
#include "pyruntime.h"

#define MESSAGE_SIZE (PYRUNTIME_TRAIL + 2048)

static int running = 0; /* Python was found running or started (by this copy of the runtime) */
static int started = 0; /* ... and it was started here */

static void fail(pyruntime_report report, void *context, const char *format, ...) {
    static char message[MESSAGE_SIZE]; /* under the process lock: a host's thread may have a small stack */
    va_list args;
    va_start(args, format);
    vsnprintf(message, sizeof message, format, args);
    va_end(args);
    report(context, message);
}

#define PY_POINTER(name, result, params) static result(*name##_) params;
PYAPI_FUNCTIONS(PY_POINTER)
PYAPI_START_FUNCTIONS(PY_POINTER)
#define PY_LOOK(name, result, params)                                    \
    if (!(name##_ = (result(*) params)plat_sym(lib, #name)) && !missing) \
        missing = #name;

/* Binds the Python functions in `lib` that every FMU needs, and with `to_start` those that start an
 * interpreter; returns the name of a missing one, or NULL. */
static const char *bind_python(void *lib, int to_start) {
    const char *missing = NULL;
    PYAPI_FUNCTIONS(PY_LOOK)
    if (to_start) {
        PYAPI_START_FUNCTIONS(PY_LOOK)
    }
    return missing;
}

/* The minor version of the running library's "3.X.Y (...)", or -1. */
static int running_minor(const char **full) {
    const char *v = Py_GetVersion_();
    *full = v;
    return !strncmp(v, "3.", 2) ? atoi(v + 2) : -1;
}

int quadfmu_python_exec(const char *code, const char *answer_name, char *answer, size_t size) {
    if (answer && size) answer[0] = 0;
    PyGILState_STATE gil = PyGILState_Ensure_();
    PyObject *globals = PyDict_New_();
    PyObject *compiled = globals ? Py_CompileString_(code, "<quadfmu launcher>", Py_file_input) : NULL;
    PyObject *result = compiled ? PyEval_EvalCode_(compiled, globals, globals) : NULL;
    int rc = result ? 0 : -1;
    if (!result) PyErr_Print_();
    if (result && answer_name) {
        PyObject *value = PyDict_GetItemString_(globals, answer_name); /* borrowed */
        PyObject *text = value ? PyObject_Str_(value) : NULL;
        const char *utf8 = text ? PyUnicode_AsUTF8AndSize_(text, NULL) : NULL;
        if (utf8) snprintf(answer, size, "%s", utf8);
        else rc = -1, PyErr_Print_();
        if (text) Py_DecRef_(text);
    }
    if (result) Py_DecRef_(result);
    if (compiled) Py_DecRef_(compiled);
    if (globals) Py_DecRef_(globals);
    PyGILState_Release_(gil);
    return rc;
}

static void hex(const char *s, char *out, size_t size) {
    size_t k = 0;
    for (; *s && k + 3 < size; s++, k += 2) snprintf(out + k, 3, "%02x", (unsigned char)*s);
    out[k] = 0;
}

/* Puts the candidate's site folders (one per line) first on sys.path, with their .pth files. */
static int add_site_folders(const PyCandidate *c) {
    static char encoded[2 * PYRUNTIME_SITE + 1], code[2 * PYRUNTIME_SITE + 512];
    hex(c->site, encoded, sizeof encoded);
    snprintf(code, sizeof code,
             "import os, site, sys\n"
             "folders = [f for f in os.fsdecode(bytes.fromhex('%s')).splitlines() if os.path.isdir(f)]\n"
             "sys.path[0:0] = [f for f in folders if f not in sys.path]\n"
             "for f in folders:\n"
             "    site.addsitedir(f)\n", encoded);
    return quadfmu_python_exec(code, NULL, NULL, 0);
}

/* Starts the candidate's interpreter, already loaded; returns 0 or -1 after one message. */
static int start(const PyCandidate *c, pyruntime_report report, void *context) {
    /* Py_SetPythonHome and Py_SetProgramName keep the pointers: these strings live for the process */
    wchar_t *home = plat_python_path(c->home), *program = NULL;
    if (!home) home = Py_DecodeLocale_(c->home, NULL);
    if (c->executable[0] && !(program = plat_python_path(c->executable)))
        program = Py_DecodeLocale_(c->executable, NULL);
    if (!home || (c->executable[0] && !program)) {
        fail(report, context, "%s: its home %s or interpreter %s cannot be decoded", c->origin, c->home, c->executable);
        return -1;
    }
    Py_SetPythonHome_(home);
    if (program) Py_SetProgramName_(program);
    Py_InitializeEx_(0); /* 0: no signal handlers, the host owns SIGINT and the others */
    PyEval_SaveThread_(); /* the GIL is taken per call by pythonfmu */
    started = 1;
    if (c->site[0] && add_site_folders(c)) {
        fail(report, context, "%s started, but adding its site folders failed; Python printed why on standard "
             "error", c->origin);
        return -1;
    }
    return 0;
}

static int ensure(const char *resources, pyruntime_report report, void *context) {
    static PyCandidate c; /* under the lock, as are all the search's buffers */
    static PyTrail trail;
    trail.length = 0;
    trail.text[0] = 0;
    const char *full;
    static char path[PYRUNTIME_PATH], error[1024];
    void *lib = pyfind_running(path, sizeof path);
    if (lib) { /* the host is Python, or has loaded it */
        const char *missing = bind_python(lib, 0);
        if (missing) {
            fail(report, context, "the Python in this process has no %s: it is not a CPython 3.%d or newer",
                 missing, PYRUNTIME_OLDEST_MINOR);
            return -1;
        }
        int minor = running_minor(&full);
        if (minor < PYRUNTIME_OLDEST_MINOR) {
            fail(report, context, "this process runs Python %.*s, but the FMU needs CPython 3.%d or newer (the oldest "
                 "its code and pythonfmu's binary run on): run it in a host with a newer Python",
                 (int)strcspn(full, " "), full, PYRUNTIME_OLDEST_MINOR);
            return -1;
        }
        if (Py_IsInitialized_()) return 0;
        /* loaded but not started: start it with the home its folder gives */
        if ((missing = bind_python(lib, 1))) {
            fail(report, context, "this process has loaded Python %.*s without starting it, and that Python has no "
                 "%s to start it with (CPython 3.10 to 3.13 have it)", (int)strcspn(full, " "), full, missing);
            return -1;
        }
        if (!path[0] || !pyfind_library(path, "the Python library this process loaded", &c, &trail)) {
            fail(report, context, "this process has loaded Python %.*s without starting it, and its home was not "
                 "found: %s", (int)strcspn(full, " "), full, trail.length ? trail.text : "its file is not known");
            return -1;
        }
        return start(&c, report, context);
    }
    int found = pyfind(resources, &c, &trail);
    if (trail.length && trail.text[trail.length - 1] == '\n') trail.text[--trail.length] = 0;
    if (found == 2) {
        fail(report, context, "the Python named for this FMU cannot run it: %s. %s", trail.text, PYFIND_FIX);
        return -1;
    }
    if (found == 1) {
        static char list[PYRUNTIME_TRAIL + 512];
        size_t n = 0;
        for (char *line = trail.text, *end; *line && n + 8 < sizeof list; line = *end ? end + 1 : end) {
            end = line + strcspn(line, "\n");
            n += (size_t)snprintf(list + n, sizeof list - n, "\n  - %.*s", (int)(end - line), line);
        }
        fail(report, context, "no Python that can run this FMU was found. Tried, in order:%s\n%s", list, PYFIND_FIX);
        return -1;
    }
    if (!(lib = pyfind_load(&c, error, sizeof error))) {
        fail(report, context, "%s: cannot load it: %s. %s", c.origin, error, PYFIND_FIX);
        return -1;
    }
    const char *missing = bind_python(lib, 1);
    if (missing) {
        fail(report, context, "%s has no %s, which starting it needs (CPython 3.10 to 3.13 have it)", c.origin,
             missing);
        return -1;
    }
    if (running_minor(&full) != c.minor) {
        fail(report, context, "%s is Python %.*s, not 3.%d as its name says", c.origin, (int)strcspn(full, " "), full,
             c.minor);
        return -1;
    }
    return Py_IsInitialized_() ? 0 : start(&c, report, context);
}

int quadfmu_python_start(const char *resources, pyruntime_report report, void *context, int *started_here) {
    plat_process_lock_take();
    int rc = running ? 0 : ensure(resources, report, context);
    if (!rc) running = 1;
    *started_here = started;
    plat_process_lock_give();
    return rc;
}
