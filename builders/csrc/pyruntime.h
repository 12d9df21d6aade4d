/* The Python runtime of the project's FMUs, one per process: libquadfmu-python.so.1 on Linux.
 *
 * On Linux every FMU the project builds ships this library beside its launcher, and its launcher names it
 * by its soname (DT_NEEDED, found through RUNPATH $ORIGIN). The dynamic loader maps a soname once
 * per process, whichever FMU's copy it found first, and it maps it under its own lock: so all the
 * FMUs in a process share one copy of this library, and with it one lock around starting Python,
 * whatever threads of the host instantiate them. The interface below is therefore frozen for the
 * soname's version: a change to it needs a new soname.
 *
 * On Windows the runtime is linked into each launcher (a DLL the host loads may import nothing that
 * is not in the system's folders, since hosts load it from a folder that is not searched for its
 * imports); the process-wide lock is then a named mutex (platform.h), and whether Python runs is
 * asked of Python itself.
 *
 * pyfind_posix.c and pyfind_windows.c find a Python (pyfind()) and load it (pyfind_load());
 * pyfind_common.c has what both share; pyruntime.c starts it (quadfmu_python_start()).
 */
#ifndef QUADFMU_PYRUNTIME_H
#define QUADFMU_PYRUNTIME_H

#include <stddef.h>

#ifdef _WIN32
#define PYRUNTIME_API /* linked into the launcher: not exported */
#else
#define PYRUNTIME_API __attribute__((visibility("default")))
#endif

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
PYRUNTIME_API int quadfmu_python_start(const char *resources, pyruntime_report report, void *context,
                                       int *started_here);

/* A Python that may run the FMU, as pyfind() found it. */
typedef struct {
    int minor;                      /* 3.<minor> */
    char libpython[PYRUNTIME_PATH]; /* the shared library to load (Windows: python3X.dll) */
    char stable[PYRUNTIME_PATH];    /* Windows: its python3.dll, which pythonfmu's binary imports */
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

/* Finds a Python for the FMU in `resources`; returns 0 with `found` filled, 1 when nothing fits, or
 * 2 when the interpreter the user named cannot be used (a named interpreter is used or refused,
 * never passed over). `trail` says what was tried. The order:
 * - Linux: the interpreter the user names (QUADFMU_PYTHON, else the file
 *   $XDG_CONFIG_HOME/quadfmu/python, default ~/.config/...), the one recorded in
 *   resources/python.cfg, then the machine's own (python3.X and python3 on the PATH and what their
 *   sysconfig says, `ldconfig -p`, the usual library folders).
 * - Windows: the FMU's own (binaries\<platform>\python, or its container's); QUADFMU_PYTHON (a
 *   python.exe, python3.dll or install folder), else the one named in %APPDATA%\quadfmu\python; the
 *   PEP 514 registry (HKCU, then HKLM); python.exe and python3.dll on the PATH. */
int pyfind(const char *resources, PyCandidate *found, PyTrail *trail);

/* The candidate of the libpython at `path` (its prefix and stdlib by its folder); 1 when it fits. */
int pyfind_library(const char *path, const char *origin, PyCandidate *found, PyTrail *trail);

/* How to get a Python the FMU can run, for the end of the message when none was found. */
extern const char PYFIND_FIX[];

/* A Python library already in this process, or NULL; its file into `path` (empty where unknown). */
void *pyfind_running(char *path, size_t size);

/* Loads the candidate's Python so that its functions can be looked up (and, on Linux, seen by
 * pythonfmu's binary); NULL on failure, with the reason in `error`. */
void *pyfind_load(const PyCandidate *c, char *error, size_t size);

/* Runs Python `code` (file input) in fresh globals under the GIL of the running interpreter. When
 * `answer_name` is given, copies that global's str value into `answer`. Returns 0, or -1 after
 * Python printed the error on standard error. */
PYRUNTIME_API int quadfmu_python_exec(const char *code, const char *answer_name, char *answer, size_t size);

/* Appends one formatted line to `trail`. */
void pytrail_add(PyTrail *trail, const char *format, ...) __attribute__((format(printf, 2, 3)));

/* Whether candidate `c` fits: CPython 3.10 or newer, its library there, its standard library
 * there; if not, says why in `trail` (prefixed by its origin); `absent` follows the message of a
 * missing library. */
int pyfind_fits(const PyCandidate *c, PyTrail *trail, const char *absent);

/* The paths looked at already in one search, so that one Python is tried once. */
#define PYFIND_SEEN_MAX 64
typedef struct {
    char paths[PYFIND_SEEN_MAX][PYRUNTIME_PATH];
    int count;
} PySeen;

/* Whether `key` was looked at already; remembers it if not. */
int pyfind_seen(PySeen *seen, const char *key);

/* The Python named by the first line of the override file `file`, into `out`, and where it was named,
 * into `origin`; 1 when the file names one. */
int pyfind_override(const char *file, char *out, size_t size, char *origin, size_t origin_size);

/* The minors to try into `out`: `first` (when 3.10 or newer), then newest to oldest; their count. */
int pyfind_minors(int first, int out[]);
#define PYFIND_NEWEST_MINOR 20 /* names tried, newest first: 3.20 .. 3.10 */

#endif
