/* Starting the Python runtime of a pythonfmu FMU inside a host that may not be Python.
 *
 * See pystart.c (and pyruntime.h, the process-wide start it calls). Its functions: pystart_launch(), which every FMI launcher calls before it forwards
 * its first call to pythonfmu's binary, and the three it is made of: pystart_ensure() (start Python
 * and load the binary), pystart_uri_to_path() and pystart_library_folder(). Two X-macros bind the
 * forwarded calls.
 */
#ifndef QUADFMU_PYSTART_H
#define QUADFMU_PYSTART_H

#include <stddef.h>

#include "platform.h"

/* Receives one complete message about why Python could not be started. */
typedef void (*pystart_report)(void *context, const char *message);

/* Makes sure that this process runs a Python that can run the FMU in `resources` (pyruntime.h),
 * and that the FMU's requirements import: first it loads the Visual C++ runtime DLLs the FMU carries
 * beside `library` (plat_load_runtime). Then loads `library` (pythonfmu's binary) and returns
 * its handle, after passing which Python runs it to `note` (when not NULL). On failure returns NULL
 * after passing one message, naming what is missing and how to fix it, to `report`. */
void *pystart_ensure(const char *resources, const char *library, pystart_report report, pystart_report note,
                     void *context);

/* The folder of a file URI (file:///a/b, file:/a/b, file://localhost/a/b, %-escapes decoded)
 * into `out`; returns 0, or -1 when it is not a local file URI or does not fit. */
int pystart_uri_to_path(const char *uri, char *out, size_t size);

/* What the launcher hands pythonfmu's binary `binary` for the resources folder `resources`, into `out`: `given`
 * (the host's URI or path) where the binary opens it as it is, else a name it opens. pythonfmu 0.7 decodes no
 * %-escape of a URI but %20, and both binaries open files by narrow names, which on Windows are in the ANSI
 * code page: a folder with other letters is handed by its short name (plat_plain_path). With `uri`, the result
 * is a file URI (FMI 2.0), else a path that ends as `given` ends (FMI 3.0). 0, or -1 after one message to
 * `report`. */
int pystart_pythonfmu_location(const char *resources, const char *given, int uri, const char *binary, char *out,
                               size_t size, pystart_report report, void *context);

/* The folder that holds the shared library containing `symbol`, into `out`; returns 0 or -1. */
int pystart_library_folder(const void *symbol, char *out, size_t size);

/* For a launcher's X-macro list of forwarded calls X(name, params, args): a pointer real_<name> per
 * call, and, inside a function `const char *bind(void *lib)`, its lookup in the binary `lib`. */
#define PYSTART_POINTER(name, params, args) static name##TYPE *real_##name;
#define PYSTART_BIND(name, params, args) \
    if (!(real_##name = (name##TYPE *)plat_sym(lib, #name))) return #name;

/* What every launcher does before it forwards its first call: finds `binary` (pythonfmu's or
 * pythonfmu3's) in the folder of the launcher that holds `symbol`, makes sure Python runs
 * (pystart_ensure, which passes which Python that is to `note` once per launcher) and, until `*bound`
 * is set, binds the forwarded functions with `bind`, which returns the name of a missing one or NULL.
 * Returns the binary's handle, or NULL after one message to `report`. */
void *pystart_launch(const char *resources, const void *symbol, const char *binary, const char *(*bind)(void *),
                     int *bound, pystart_report report, pystart_report note, void *context);

#endif
