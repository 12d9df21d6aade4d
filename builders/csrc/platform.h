/* The seam between the FMUs' C code and the operating system: libraries, files, locks, names.
 *
 * The FMI logic (the launchers, pystart.c, pyruntime.c, fmi_host.c) is written once against this
 * interface. Each operating system has one file that implements it: platform_posix.c (Linux, and
 * later darwin) and platform_windows.c (Windows, built with mingw-w64). How a Python is found is the
 * other per-system part: pyfind_posix.c and pyfind_windows.c.
 */
#ifndef QUADFMU_PLATFORM_H
#define QUADFMU_PLATFORM_H

#include <stddef.h>
#include <stdio.h>
#include <wchar.h>

#ifdef _WIN32
#define PLAT_PYTHONFMU_BINARY "pythonfmu-export.dll" /* pythonfmu's binary, beside the launcher */
#define PLAT_DRIVE_LETTERS 1 /* file:///C:/a/b names C:/a/b */
/* what pythonfmu's binary imports besides Windows itself, for the message when it does not load */
#define PLAT_PYTHONFMU_NEEDS                                                                               \
    " (it imports python3.dll, loaded before it, and pythonfmu 0.7's FMI 2.0 binary also the Microsoft Visual " \
    "C++ runtime: MSVCP140.dll, VCRUNTIME140.dll and VCRUNTIME140_1.dll, from its redistributable)"
#else
#define PLAT_PYTHONFMU_BINARY "libpythonfmu-export.so"
#define PLAT_DRIVE_LETTERS 0
#define PLAT_PYTHONFMU_NEEDS ""
#endif

/* Every path and name in this interface is UTF-8 text: what FMI 3.0 passes, what a file URI decodes to, and
 * what Python's os.fsdecode reads on Windows and on a Linux with a UTF-8 locale. On Windows the seam turns it
 * into UTF-16 for the system's wide (...W) functions, so a folder named in any script loads. */

/* Loads the shared library at `path` (its symbols visible to libraries loaded later when `global`,
 * where the system has such a thing); NULL on failure, with plat_error() saying why. */
void *plat_open(const char *path, int global);

/* The address of `name` in `lib`, or NULL. */
void *plat_sym(void *lib, const char *name);

/* Unloads a library plat_open() loaded. */
void plat_close(void *lib);

/* Why the last plat_open() failed, as text. */
const char *plat_error(void);

/* The full path of the shared library (or program) that holds `symbol`, into `out`; 0 or -1. */
int plat_module_path(const void *symbol, char *out, size_t size);

/* fopen() of the UTF-8 `path`. */
FILE *plat_fopen(const char *path, const char *mode);

/* The environment variable `name` as UTF-8 into `out`: 1 when it is set, not empty and fits, else 0. */
int plat_getenv(const char *name, char *out, size_t size);

/* The UTF-8 `path` as the wide string Python's Py_SetPythonHome and Py_SetProgramName take, allocated for the
 * life of the process; NULL where the system's own decoding is Python's (POSIX: Py_DecodeLocale does it). */
wchar_t *plat_python_path(const char *path);

#ifdef _WIN32
/* UTF-8 to UTF-16 into `out` (`count` wide characters), and back (`size` bytes): 0, or -1 where it does not fit
 * or is not valid text. */
int plat_to_wide(const char *utf8, wchar_t *out, size_t count);
int plat_to_utf8(const wchar_t *wide, char *out, size_t size);
#define PLAT_WIDE_PATH 8192 /* the longest path the seam passes to the wide functions, in wide characters */
#endif

/* A name of the existing `path` that a program reading narrow paths in the ANSI code page opens, into `out`:
 * `path` itself where it is ASCII (on POSIX, always), else on Windows its short (8.3) name. -1 where there is
 * none, with plat_error() saying why. pythonfmu's binaries open their resources so (std::ifstream of a
 * std::string). */
int plat_plain_path(const char *path, char *out, size_t size);

/* Loads from `folder` each Visual C++ runtime DLL that an FMU may carry beside its launcher (quadfmu build
 * --bundle-python) and that this process has not loaded under its name yet: by its full path, whatever the host's
 * DLL search order and PATH, so that pythonfmu's binary and the FMU's own Python bind to it when they load. A DLL
 * of that name loaded already (the host's, the system's) is left as it is. 0, or -1 with plat_error() saying which
 * did not load. Nothing to do on POSIX. */
int plat_load_runtime(const char *folder);

/* Whether `path` is a regular file; whether it is a folder. */
int plat_is_file(const char *path);
int plat_is_dir(const char *path);

/* The last path separator in `path` ('/' or, on Windows, '\\' too), or NULL. */
const char *plat_last_separator(const char *path);

/* Runs `handler` when this binary is unloaded or the process exits, whichever comes first, before the
 * handlers registered earlier (and the destructors of libraries loaded earlier). On Linux this is
 * __cxa_atexit with this binary's DSO handle, what gcc's atexit() in a shared library compiles to, and
 * what zig's glibc stubs do not do for atexit() itself. */
int plat_at_exit(void (*handler)(void));

/* The lock of this binary's own state (each launcher, the runtime library): a mutex with no set-up. */
void plat_lock_take(void);
void plat_lock_give(void);

/* The lock around starting Python that every FMU of the project in this process shares, whichever
 * copy of the code takes it. On Linux the runtime library is shared by soname, so a lock of its
 * own is the process's; on Windows each launcher has the runtime linked in, so it is a mutex named
 * after the process. */
void plat_process_lock_take(void);
void plat_process_lock_give(void);

#endif
