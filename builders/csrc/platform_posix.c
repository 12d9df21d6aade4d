/* platform.h for POSIX systems (Linux; darwin would need only its own pyfind): dlopen, pthread, stat. */
#define _GNU_SOURCE 1
#include "platform.h"

#include <dlfcn.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

void *plat_open(const char *path, int global) { return dlopen(path, RTLD_NOW | (global ? RTLD_GLOBAL : RTLD_LOCAL)); }

void *plat_sym(void *lib, const char *name) { return dlsym(lib, name); }

void plat_close(void *lib) { dlclose(lib); }

const char *plat_error(void) {
    const char *e = dlerror();
    return e ? e : "unknown error";
}

int plat_module_path(const void *symbol, char *out, size_t size) {
    Dl_info info;
    if (!dladdr(symbol, &info) || !info.dli_fname || strlen(info.dli_fname) + 1 > size) return -1;
    memcpy(out, info.dli_fname, strlen(info.dli_fname) + 1);
    return 0;
}

FILE *plat_fopen(const char *path, const char *mode) { return fopen(path, mode); }

int plat_getenv(const char *name, char *out, size_t size) {
    const char *value = getenv(name);
    if (!value || !value[0] || strlen(value) + 1 > size) return 0;
    memcpy(out, value, strlen(value) + 1);
    return 1;
}

int plat_plain_path(const char *path, char *out, size_t size) {
    if (strlen(path) + 1 > size) return -1;
    memcpy(out, path, strlen(path) + 1); /* bytes, as every POSIX program reads them */
    return 0;
}

wchar_t *plat_python_path(const char *path) { return NULL; } /* Py_DecodeLocale decodes as Python will */

int plat_load_runtime(const char *folder) { return 0; } /* the system's C and C++ runtimes are the FMU's */

int plat_is_file(const char *path) {
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

int plat_is_dir(const char *path) {
    struct stat st;
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

const char *plat_last_separator(const char *path) { return strrchr(path, '/'); }

extern void *__dso_handle;
extern int __cxa_atexit(void (*handler)(void *), void *argument, void *dso);
extern void __cxa_finalize(void *dso);

static void call(void *handler) { ((void (*)(void))handler)(); }

int plat_at_exit(void (*handler)(void)) { return __cxa_atexit(call, (void *)handler, &__dso_handle); }

/* Runs this binary's handlers when it is unloaded. gcc's crtbegin.o does so too (a second call finds
 * nothing left); zig's start files do not, and a handler left behind would be called at exit from
 * code no longer mapped. */
__attribute__((destructor)) static void unloaded(void) { __cxa_finalize(&__dso_handle); }

static pthread_mutex_t own = PTHREAD_MUTEX_INITIALIZER, process = PTHREAD_MUTEX_INITIALIZER;

void plat_lock_take(void) { pthread_mutex_lock(&own); }
void plat_lock_give(void) { pthread_mutex_unlock(&own); }
void plat_process_lock_take(void) { pthread_mutex_lock(&process); }
void plat_process_lock_give(void) { pthread_mutex_unlock(&process); }
