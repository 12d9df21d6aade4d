/* Finding a Python that can run the FMU on Linux, on a machine that may not be the one that built it.
 *
 * See pyruntime.h for the order. A candidate fits when it is CPython 3.10 or newer (not a
 * free-threaded build, which has no stable ABI), its shared libpython exists, and its standard
 * library is where it says. An interpreter is asked what its sysconfig says (LIBDIR, INSTSONAME,
 * base prefix, stdlib, site folders) by running it once; a library found alone (ldconfig, the usual
 * folders) gives its prefix by its folder: <prefix>/lib[64][/<triplet>]/libpython3.X.so.1.0.
 *
 * It runs under the process-wide lock of pyruntime.c, so its large buffers are static: a host's
 * thread may have a small stack.
 */
#define _GNU_SOURCE 1
#include <dlfcn.h>
#include <errno.h>
#include <spawn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "platform.h"
#include "pyruntime.h"

extern char **environ;

const char PYFIND_FIX[] = "Install CPython 3.10 or newer with its shared library (on Debian and Ubuntu: apt-get "
                          "install libpython3.11), or name an interpreter with QUADFMU_PYTHON=/path/to/python3 "
                          "(docs/fmus.md, \"Taking an FMU to another machine\")";

#define OUTPUT_SIZE (PYRUNTIME_SITE + 4 * PYRUNTIME_PATH)
#define LISTING_SIZE (1 << 20) /* ldconfig -p: 40 kB on a desktop Debian; what does not fit is skipped */

static void copy(char *dest, size_t size, const char *src) { snprintf(dest, size, "%s", src); }

/* Whether `path` (resolved) was looked at already; remembers it if not. */
static int seen_before(PySeen *seen, const char *path) {
    char real[PYRUNTIME_PATH];
    return pyfind_seen(seen, realpath(path, real) ? real : path);
}

/* The minor version X of a file named libpython3.X.so[...], or -1 (also for 3.Xt and 3.Xd). */
static int library_minor(const char *path) {
    const char *name = strrchr(path, '/');
    name = name ? name + 1 : path;
    if (strncmp(name, "libpython3.", 11)) return -1;
    char *end;
    long minor = strtol(name + 11, &end, 10);
    return end != name + 11 && !strncmp(end, ".so", 3) ? (int)minor : -1;
}

/* Runs `argv` and reads its standard output into `out`; returns its exit status, or -1. */
static int run(char *const argv[], char *out, size_t size) {
    int fds[2];
    if (pipe(fds)) return -1;
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", 1 /* O_WRONLY */, 0);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
    pid_t pid;
    int failed = posix_spawn(&pid, argv[0], &actions, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&actions);
    close(fds[1]);
    size_t length = 0;
    if (!failed) {  /* read to the end, keeping what fits: a writer blocked on a full pipe never exits */
        char spill[4096];
        ssize_t n;
        for (;;) {
            int full = length + 1 >= size;
            n = full ? read(fds[0], spill, sizeof spill) : read(fds[0], out + length, size - 1 - length);
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) break;
            if (!full) length += (size_t)n;
        }
    }
    out[length] = 0;
    close(fds[0]);
    if (failed) return -1;
    int status;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR) return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/* What an interpreter says of itself; in Python 2 and 3 alike, so that an old one is named. */
static const char QUERY[] =
    "import sys, sysconfig, site\n"
    "v, w = sysconfig.get_config_var, sys.stdout.write\n"
    "w('major=%d\\nminor=%d\\n' % sys.version_info[:2])\n"
    "w('libdir=%s\\nsoname=%s\\n' % (v('LIBDIR') or '', v('INSTSONAME') or v('LDLIBRARY') or ''))\n"
    "w('home=%s\\nstdlib=%s\\n' % (getattr(sys, 'base_prefix', sys.prefix), sysconfig.get_path('stdlib')))\n"
    "w('executable=%s\\nnogil=%s\\n' % (sys.executable, v('Py_GIL_DISABLED') or 0))\n"
    "u = [site.getusersitepackages()] if site.ENABLE_USER_SITE else []\n"
    "for f in site.getsitepackages() + u: w('site=%s\\n' % f)\n";

/* Asks the interpreter `exe` what it is; returns whether it fits (else says why in `trail`). */
static int ask(const char *exe, const char *origin, PyCandidate *c, PyTrail *trail, PySeen *seen) {
    static char out[OUTPUT_SIZE], libdir[PYRUNTIME_PATH], soname[PYRUNTIME_PATH];
    libdir[0] = soname[0] = 0;
    int major = 0, nogil = 0;
    char *argv[] = {(char *)exe, "-E", "-c", (char *)QUERY, NULL};
    memset(c, 0, sizeof *c);
    c->minor = -1;
    snprintf(c->origin, sizeof c->origin, "%.4000s (%.4000s)", origin, exe);
    if (!plat_is_file(exe)) {
        pytrail_add(trail, "%s: no such file", c->origin);
        return 0;
    }
    if (run(argv, out, sizeof out) != 0) {
        pytrail_add(trail, "%s: did not run or did not answer", c->origin);
        return 0;
    }
    size_t site = 0;
    char *rest = NULL;
    for (char *line = strtok_r(out, "\n", &rest); line; line = strtok_r(NULL, "\n", &rest)) {
        char *value = strchr(line, '=');
        if (!value) continue;
        *value++ = 0;
        if (!strcmp(line, "major")) major = atoi(value);
        else if (!strcmp(line, "minor")) c->minor = atoi(value);
        else if (!strcmp(line, "libdir")) copy(libdir, sizeof libdir, value);
        else if (!strcmp(line, "soname")) copy(soname, sizeof soname, value);
        else if (!strcmp(line, "home")) copy(c->home, sizeof c->home, value);
        else if (!strcmp(line, "stdlib")) copy(c->stdlib, sizeof c->stdlib, value);
        else if (!strcmp(line, "executable")) copy(c->executable, sizeof c->executable, value);
        else if (!strcmp(line, "nogil")) nogil = atoi(value);
        else if (!strcmp(line, "site") && site + strlen(value) + 2 < sizeof c->site)
            site += (size_t)snprintf(c->site + site, sizeof c->site - site, "%s\n", value);
    }
    if (major != 3) {
        pytrail_add(trail, "%s: Python %d, not Python 3", c->origin, major);
        return 0;
    }
    if (nogil) {
        pytrail_add(trail, "%s: a free-threaded build of Python 3.%d, which has no stable ABI for pythonfmu's "
                    "binary", c->origin, c->minor);
        return 0;
    }
    if (!strstr(soname, ".so")) {
        pytrail_add(trail, "%s: Python 3.%d built without a shared libpython (%s); build it with --enable-shared",
                    c->origin, c->minor, soname[0] ? soname : "none");
        return 0;
    }
    snprintf(c->libpython, sizeof c->libpython, "%s/%s", libdir, soname);
    if (seen_before(seen, c->libpython)) return 0;
    char absent[128];
    snprintf(absent, sizeof absent, " (an interpreter linked statically needs its libpython package, e.g. apt-get "
             "install libpython3.%d)", c->minor);
    return pyfind_fits(c, trail, absent);
}

/* The candidate of a library found alone: its prefix and stdlib by its folder. */
static int library(const char *path, const char *origin, PyCandidate *c, PyTrail *trail, PySeen *seen) {
    if (seen_before(seen, path)) return 0;
    memset(c, 0, sizeof *c);
    c->minor = library_minor(path);
    copy(c->libpython, sizeof c->libpython, path);
    snprintf(c->origin, sizeof c->origin, "%s (%s)", origin, path);
    char prefix[PYRUNTIME_PATH];
    copy(prefix, sizeof prefix, path);
    char *slash = strrchr(prefix, '/');
    if (slash) *slash = 0;                                         /* the library's folder */
    slash = strrchr(prefix, '/');
    if (slash && strstr(slash, "-linux-")) *slash = 0, slash = strrchr(prefix, '/'); /* /<triplet> */
    if (slash && (!strcmp(slash, "/lib") || !strcmp(slash, "/lib64"))) *slash = 0;
    copy(c->home, sizeof c->home, prefix[0] ? prefix : "/");
    snprintf(c->stdlib, sizeof c->stdlib, "%.4000s/lib/python3.%d", c->home, c->minor);
    return pyfind_fits(c, trail, "");
}

int pyfind_library(const char *path, const char *origin, PyCandidate *found, PyTrail *trail) {
    static PySeen seen;
    seen.count = 0;
    return library(path, origin, found, trail, &seen);
}

/* `name` in a folder of the PATH, into `out`; returns 0 or -1. */
static int on_path(const char *name, char *out, size_t size) {
    const char *path = getenv("PATH");
    if (!path) return -1;
    while (*path) {
        size_t n = strcspn(path, ":");
        snprintf(out, size, "%.*s/%s", (int)n, path, name);
        if (n && plat_is_file(out) && access(out, X_OK) == 0) return 0;
        path += n + (path[n] == ':');
    }
    return -1;
}

/* The runtime recorded in resources/python.cfg (empty where it is missing), and its minor version. */
static void recorded(const char *resources, PyCandidate *c, int *minor) {
    char path[PYRUNTIME_PATH + 16], line[PYRUNTIME_PATH + 32];
    snprintf(path, sizeof path, "%s/python.cfg", resources);
    memset(c, 0, sizeof *c);
    *minor = -1;
    FILE *f = fopen(path, "r");
    if (!f) return;
    size_t site = 0;
    while (fgets(line, sizeof line, f)) {
        line[strcspn(line, "\r\n")] = 0;
        char *eq = strchr(line, '=');
        if (line[0] == '#' || !eq) continue;
        char *key = line, *value = eq + 1, *end = eq;
        while (end > key && end[-1] == ' ') end--;
        *end = 0;
        while (*value == ' ') value++;
        if (!strcmp(key, "version") && !strncmp(value, "3.", 2)) *minor = atoi(value + 2);
        else if (!strcmp(key, "libpython")) copy(c->libpython, sizeof c->libpython, value);
        else if (!strcmp(key, "home")) copy(c->home, sizeof c->home, value);
        else if (!strcmp(key, "stdlib")) copy(c->stdlib, sizeof c->stdlib, value);
        else if (!strcmp(key, "executable")) copy(c->executable, sizeof c->executable, value);
        else if (!strcmp(key, "site") && site + strlen(value) + 2 < sizeof c->site)
            site += (size_t)snprintf(c->site + site, sizeof c->site - site, "%s\n", value);
    }
    fclose(f);
    c->minor = *minor;
}

/* The interpreter the user names: QUADFMU_PYTHON, else the first line of the override file. */
static int named(char *out, size_t size, char *origin, size_t origin_size) {
    const char *env = getenv("QUADFMU_PYTHON");
    if (env && env[0]) {
        copy(out, size, env);
        copy(origin, origin_size, "QUADFMU_PYTHON");
        return 1;
    }
    char file[PYRUNTIME_PATH];
    const char *config = getenv("XDG_CONFIG_HOME"), *home = getenv("HOME");
    if (config && config[0]) snprintf(file, sizeof file, "%s/quadfmu/python", config);
    else if (home && home[0]) snprintf(file, sizeof file, "%s/.config/quadfmu/python", home);
    else return 0;
    return pyfind_override(file, out, size, origin, origin_size);
}

int pyfind(const char *resources, PyCandidate *found, PyTrail *trail) {
    static PySeen seen;
    static char path[PYRUNTIME_PATH], origin[PYRUNTIME_PATH + 32], listing[LISTING_SIZE];
    seen.count = 0;
    if (named(path, sizeof path, origin, sizeof origin)) {
        int ok = library_minor(path) >= 0 ? library(path, origin, found, trail, &seen)
                                           : ask(path, origin, found, trail, &seen);
        if (ok) return 0;
        if (!trail->length) pytrail_add(trail, "%s: %s is the same Python as another candidate", origin, path);
        return 2;
    }
    pytrail_add(trail, "QUADFMU_PYTHON: not set, and no override file");

    int minor;
    recorded(resources, found, &minor);
    if (found->libpython[0]) {
        snprintf(found->origin, sizeof found->origin, "recorded in python.cfg (%s)", found->libpython);
        seen_before(&seen, found->libpython);
        if (pyfind_fits(found, trail, " (the FMU was built on another machine, or that Python has moved)")) return 0;
    } else {
        pytrail_add(trail, "recorded: %s/python.cfg is missing or names no libpython", resources);
    }

    int order[PYFIND_NEWEST_MINOR + 2], count = pyfind_minors(minor, order);
    char missing[1024] = "";
    size_t m = 0;
    for (int k = 0; k <= count + 1; k++) {  /* python3.X for each minor, then python3 and python */
        char name[32];
        if (k < count) snprintf(name, sizeof name, "python3.%d", order[k]);
        else copy(name, sizeof name, k == count ? "python3" : "python");
        if (on_path(name, path, sizeof path)) {
            if (m + strlen(name) + 3 < sizeof missing) m += (size_t)snprintf(missing + m, sizeof missing - m, "%s%s",
                                                                              m ? ", " : "", name);
            continue;
        }
        snprintf(origin, sizeof origin, "%s on the PATH", name);
        if (ask(path, origin, found, trail, &seen)) return 0;
    }
    if (m) pytrail_add(trail, "not on the PATH: %s", missing);

    const char *ldconfig = plat_is_file("/sbin/ldconfig") ? "/sbin/ldconfig" : "/usr/sbin/ldconfig";
    char *argv[] = {(char *)ldconfig, "-p", NULL};
    if (run(argv, listing, sizeof listing) == 0) {
        int listed = 0;
        size_t before = trail->length;
        for (int k = 0; k < count; k++) {  /* in the order of the minors */
            char want[64];
            snprintf(want, sizeof want, "libpython3.%d.so.1.0 ", order[k]);
            for (char *at = strstr(listing, want); at; at = strstr(at + 1, want)) {
                char *arrow = strstr(at, "=> "), *eol = strchr(at, '\n');
                if (!arrow || (eol && arrow > eol)) continue;
                snprintf(path, sizeof path, "%.*s", (int)((eol ? eol : arrow + strlen(arrow)) - arrow - 3), arrow + 3);
                listed++;
                if (library(path, "ldconfig -p", found, trail, &seen)) return 0;
            }
        }
        if (trail->length == before && listed)
            pytrail_add(trail, "ldconfig -p: %d libpython3.X, each tried above", listed);
        else if (!listed)
            pytrail_add(trail, "ldconfig -p: no libpython3.%d to 3.%d", PYRUNTIME_OLDEST_MINOR, PYFIND_NEWEST_MINOR);
    } else {
        pytrail_add(trail, "ldconfig -p: %s did not run", ldconfig);
    }

    static const char *const folders[] = {"/usr/lib/x86_64-linux-gnu", "/usr/lib64", "/usr/lib", "/usr/local/lib",
                                          "/usr/local/lib64"};
    int looked = 0;
    for (size_t f = 0; f < sizeof folders / sizeof *folders; f++)
        for (int k = 0; k < count; k++) {
            snprintf(path, sizeof path, "%s/libpython3.%d.so.1.0", folders[f], order[k]);
            if (!plat_is_file(path)) continue;
            looked = 1;
            if (library(path, "the usual library folders", found, trail, &seen)) return 0;
        }
    if (!looked)
        pytrail_add(trail, "the usual library folders (/usr/lib/x86_64-linux-gnu, /usr/lib64, /usr/lib, "
                    "/usr/local/lib, /usr/local/lib64): no libpython3.%d to 3.%d", PYRUNTIME_OLDEST_MINOR, PYFIND_NEWEST_MINOR);
    return 1;
}

void *pyfind_running(char *path, size_t size) {
    void *symbol = dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    if (!symbol) return NULL;
    if (plat_module_path(symbol, path, size)) path[0] = 0;
    return dlopen(NULL, RTLD_NOW); /* the process's global scope: the host's Python or one loaded global */
}

void *pyfind_load(const PyCandidate *c, char *error, size_t size) {
    void *lib = dlopen(c->libpython, RTLD_NOW | RTLD_GLOBAL); /* global: pythonfmu's binary and extensions see it */
    if (!lib) snprintf(error, size, "%s", dlerror());
    return lib;
}
