/* platform.h for Windows (x86-64, built with mingw-w64): LoadLibraryEx, SRW locks, a named mutex.
 *
 * Paths are the host's narrow strings (the ANSI code page), as FMI 2.0 and 3.0 hosts pass them. A
 * library is loaded with LOAD_WITH_ALTERED_SEARCH_PATH, so that the libraries it imports are looked
 * for in its own folder first; that flag wants backslashes, so the path's slashes are turned.
 */
#include "platform.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <windows.h>

static char last_error[512];

void *plat_open(const char *path, int global) {
    char native[MAX_PATH * 4];
    if (strlen(path) + 1 > sizeof native) {
        snprintf(last_error, sizeof last_error, "the path is longer than %u characters", (unsigned)sizeof native);
        return NULL;
    }
    strcpy(native, path);
    for (char *p = native; *p; p++)
        if (*p == '/') *p = '\\';
    HMODULE lib = LoadLibraryExA(native, NULL, LOAD_WITH_ALTERED_SEARCH_PATH);
    if (!lib) {
        DWORD code = GetLastError();
        char text[400] = "";
        FormatMessageA(FORMAT_MESSAGE_FROM_SYSTEM | FORMAT_MESSAGE_IGNORE_INSERTS, NULL, code, 0, text, sizeof text,
                       NULL);
        text[strcspn(text, "\r\n")] = 0;
        snprintf(last_error, sizeof last_error, "LoadLibraryEx error %lu%s%s", (unsigned long)code, text[0] ? ": " : "",
                 text);
    }
    return (void *)lib;
}

void *plat_sym(void *lib, const char *name) { return (void *)GetProcAddress((HMODULE)lib, name); }

void plat_close(void *lib) { FreeLibrary((HMODULE)lib); }

const char *plat_error(void) { return last_error; }

int plat_module_path(const void *symbol, char *out, size_t size) {
    HMODULE module;
    if (!GetModuleHandleExA(GET_MODULE_HANDLE_EX_FLAG_FROM_ADDRESS | GET_MODULE_HANDLE_EX_FLAG_UNCHANGED_REFCOUNT,
                            (LPCSTR)symbol, &module))
        return -1;
    DWORD n = GetModuleFileNameA(module, out, (DWORD)size);
    return n == 0 || n >= size ? -1 : 0;
}

int plat_is_file(const char *path) {
    DWORD a = GetFileAttributesA(path);
    return a != INVALID_FILE_ATTRIBUTES && !(a & FILE_ATTRIBUTE_DIRECTORY);
}

int plat_is_dir(const char *path) {
    DWORD a = GetFileAttributesA(path);
    return a != INVALID_FILE_ATTRIBUTES && (a & FILE_ATTRIBUTE_DIRECTORY);
}

const char *plat_last_separator(const char *path) {
    const char *slash = strrchr(path, '/'), *back = strrchr(path, '\\');
    return slash > back ? slash : back;
}

int plat_at_exit(void (*handler)(void)) { return atexit(handler); } /* a DLL's: run when it is unloaded */

static SRWLOCK own = SRWLOCK_INIT;

void plat_lock_take(void) { AcquireSRWLockExclusive(&own); }
void plat_lock_give(void) { ReleaseSRWLockExclusive(&own); }

static HANDLE process_mutex;

void plat_process_lock_take(void) {
    char name[64];
    snprintf(name, sizeof name, "Local\\quadfmu-python-%lu", (unsigned long)GetCurrentProcessId());
    HANDLE m = CreateMutexA(NULL, FALSE, name); /* the same mutex from every copy of this code */
    if (m) WaitForSingleObject(m, INFINITE);
    process_mutex = m;  /* written under the mutex */
}

void plat_process_lock_give(void) {
    HANDLE m = process_mutex;
    if (!m) return;
    process_mutex = NULL;
    ReleaseMutex(m);
    CloseHandle(m);
}
