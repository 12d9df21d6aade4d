/* The Python runtime of the project's FMUs, one per process: libquadfmu-python.so.1.
 *
 * Every FMU the project builds ships this library beside its launcher, and its launcher names it
 * by its soname (DT_NEEDED, found through RUNPATH $ORIGIN). The dynamic loader maps a soname once
 * per process, whichever FMU's copy it found first, and it maps it under its own lock: so all the
 * FMUs in a process share one copy of this library, and with it one lock around starting Python,
 * whatever threads of the host instantiate them. The interface below is therefore frozen for the
 * soname's version: a change to it needs a new soname.
 *
 * pyfind.c finds a Python (pyfind()); pyruntime.c loads and starts it (quadfmu_python_start()).
 */
#ifndef QUADFMU_PYRUNTIME_H
#define QUADFMU_PYRUNTIME_H

#include <stddef.h>

#define PYRUNTIME_SONAME "libquadfmu-python.so.1"
#define PYRUNTIME_PATH 4096
#define PYRUNTIME_SITE 16384
#define PYRUNTIME_TRAIL 8192
#define PYRUNTIME_OLDEST_MINOR 10 /* CPython 3.10: the oldest the FMUs' code and binaries run on */

/* Receives one complete message about why Python could not be started. */
typedef void (*pyruntime_report)(void *context, const char *message);

/* Makes sure that this process runs a CPython 3.10 or newer, started once per process: the
 * host's own when the host is Python, else one found by pyfind() for the FMU whose resources
 * folder is `resources`. Sets *started_here to whether this library started it. Returns 0, or
 * -1 after passing one message (what was tried and found, and how to fix it) to `report`. */
__attribute__((visibility("default"))) int quadfmu_python_start(const char *resources, pyruntime_report report,
                                                                void *context, int *started_here);

/* A Python that may run the FMU, as pyfind() found it. */
typedef struct {
    int minor;                      /* 3.<minor> */
    char libpython[PYRUNTIME_PATH]; /* the shared library to load */
    char home[PYRUNTIME_PATH];      /* sys.base_prefix */
    char stdlib[PYRUNTIME_PATH];    /* folder holding os.py */
    char executable[PYRUNTIME_PATH];/* its interpreter, or empty where only the library was found */
    char site[PYRUNTIME_SITE];      /* site folders to add, one per line (may be empty) */
    char origin[2 * PYRUNTIME_PATH]; /* where it was found, for messages */
} PyCandidate;

/* What the search tried, one line per attempt, for the message when nothing fits. */
typedef struct {
    char text[PYRUNTIME_TRAIL];
    size_t length;
} PyTrail;

/* Finds a Python for the FMU in `resources`, in this order: the interpreter the user names
 * (QUADFMU_PYTHON, else the file $XDG_CONFIG_HOME/quadfmu/python, default ~/.config/...), the one
 * recorded in resources/python.cfg, then the machine's own (python3.X and python3 on the PATH and
 * what their sysconfig says, `ldconfig -p`, the usual library folders). Returns 0 with `found`
 * filled, 1 when nothing fits, or 2 when the interpreter the user named cannot be used (a named
 * interpreter is used or refused, never passed over). `trail` says what was tried. */
int pyfind(const char *resources, PyCandidate *found, PyTrail *trail);

/* The candidate of the libpython at `path` (its prefix and stdlib by its folder); 1 when it fits. */
int pyfind_library(const char *path, const char *origin, PyCandidate *found, PyTrail *trail);

/* Runs Python `code` (file input) in fresh globals under the GIL of the running interpreter. When
 * `answer_name` is given, copies that global's str value into `answer`. Returns 0, or -1 after
 * Python printed the error on standard error. */
__attribute__((visibility("default"))) int quadfmu_python_exec(const char *code, const char *answer_name,
                                                               char *answer, size_t size);

/* Appends one formatted line to `trail`. */
void pytrail_add(PyTrail *trail, const char *format, ...) __attribute__((format(printf, 2, 3)));

#endif
