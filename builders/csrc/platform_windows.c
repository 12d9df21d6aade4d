/* platform.h for Windows (x86-64, built with mingw-w64 or zig): LoadLibraryExW, SRW locks, a named mutex.
 *
 * The interface's paths are UTF-8 (platform.h); here each becomes UTF-16 for the system's wide functions, so
 * that a folder named in letters outside the ANSI code page (C:\Users\Ζωή, a Chinese user name) loads as any
 * other. A library is loaded with LOAD_WITH_ALTERED_SEARCH_PATH, so that the libraries it imports are looked
 * for in its own folder first; that flag wants backslashes, so the path's slashes are turned.
 */
#include "platform.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <windows.h>

static char last_error[1024];

int plat_to_wide(const char *utf8, wchar_t *out, size_t count) {
    int n = MultiByteToWideChar(CP_UTF8, MB_ERR_INVALID_CHARS, utf8, -1, out, (int)count);
    return n > 0 ? 0 : -1;
}

int plat_to_utf8(const wchar_t *wide, char *out, size_t size) {
    int n = WideCharToMultiByte(CP_UTF8, 0, wide, -1, out, (int)size, NULL, NULL);
    return n > 0 ? 0 : -1;
}

/* `path` as UTF-16 in `out`, or -1 with last_error saying why. */
static int widen(const char *path, wchar_t *out, size_t count) {
    if (plat_to_wide(path, out, count) == 0) return 0;
    snprintf(last_error, sizeof last_error, "the path is not UTF-8 text, or longer than %u characters",
             (unsigned)count - 1);
    return -1;
}

void *plat_open(const char *path, int global) {
    wchar_t native[PLAT_WIDE_PATH];
    if (widen(path, native, PLAT_WIDE_PATH)) return NULL;
    for (wchar_t *p = native; *p; p++)
        if (*p == L'/') *p = L'\\';
    HMODULE lib = LoadLibraryExW(native, NULL, LOAD_WITH_ALTERED_SEARCH_PATH);
    if (!lib) {
        DWORD code = GetLastError();
        wchar_t text[400] = L"";
        char said[800] = "";
        FormatMessageW(FORMAT_MESSAGE_FROM_SYSTEM | FORMAT_MESSAGE_IGNORE_INSERTS, NULL, code, 0, text,
                       sizeof text / sizeof *text, NULL);
        text[wcscspn(text, L"\r\n")] = 0;
        if (plat_to_utf8(text, said, sizeof said)) said[0] = 0;
        snprintf(last_error, sizeof last_error, "LoadLibraryEx error %lu%s%s", (unsigned long)code, said[0] ? ": " : "",
                 said);
    }
    return (void *)lib;
}

void *plat_sym(void *lib, const char *name) { return (void *)GetProcAddress((HMODULE)lib, name); }

void plat_close(void *lib) { FreeLibrary((HMODULE)lib); }

const char *plat_error(void) { return last_error; }

int plat_module_path(const void *symbol, char *out, size_t size) {
    HMODULE module;
    wchar_t wide[PLAT_WIDE_PATH];
    if (!GetModuleHandleExW(GET_MODULE_HANDLE_EX_FLAG_FROM_ADDRESS | GET_MODULE_HANDLE_EX_FLAG_UNCHANGED_REFCOUNT,
                            (LPCWSTR)symbol, &module))
        return -1;
    DWORD n = GetModuleFileNameW(module, wide, PLAT_WIDE_PATH);
    return n == 0 || n >= PLAT_WIDE_PATH ? -1 : plat_to_utf8(wide, out, size);
}

FILE *plat_fopen(const char *path, const char *mode) {
    wchar_t wide[PLAT_WIDE_PATH], wmode[16];
    if (plat_to_wide(path, wide, PLAT_WIDE_PATH) || plat_to_wide(mode, wmode, 16)) return NULL;
    return _wfopen(wide, wmode);
}

int plat_getenv(const char *name, char *out, size_t size) {
    enum { LONGEST = 32767 }; /* the longest value an environment variable can have, in wide characters */
    wchar_t wname[256], *value = malloc((LONGEST + 1) * sizeof *value);
    int found = value && !plat_to_wide(name, wname, 256);
    if (found) {
        DWORD n = GetEnvironmentVariableW(wname, value, LONGEST + 1);
        found = n > 0 && n <= LONGEST && plat_to_utf8(value, out, size) == 0;
    }
    free(value);
    return found;
}

wchar_t *plat_python_path(const char *path) {
    int n = MultiByteToWideChar(CP_UTF8, MB_ERR_INVALID_CHARS, path, -1, NULL, 0);
    wchar_t *wide = n > 0 ? malloc((size_t)n * sizeof *wide) : NULL;
    if (wide && plat_to_wide(path, wide, (size_t)n)) {
        free(wide);
        return NULL;
    }
    return wide;
}

static int ascii(const char *text) {
    for (const unsigned char *p = (const unsigned char *)text; *p; p++)
        if (*p >= 0x80) return 0;
    return 1;
}

int plat_plain_path(const char *path, char *out, size_t size) {
    if (ascii(path)) {
        if (strlen(path) + 1 > size) return -1;
        memcpy(out, path, strlen(path) + 1);
        return 0;
    }
    wchar_t wide[PLAT_WIDE_PATH], brief[PLAT_WIDE_PATH];
    if (widen(path, wide, PLAT_WIDE_PATH)) return -1;
    DWORD n = GetShortPathNameW(wide, brief, PLAT_WIDE_PATH);
    if (!n || n >= PLAT_WIDE_PATH) {
        snprintf(last_error, sizeof last_error, "it has no short (8.3) name (GetShortPathName error %lu)",
                 (unsigned long)GetLastError());
        return -1;
    }
    if (plat_to_utf8(brief, out, size) || !ascii(out)) {
        snprintf(last_error, sizeof last_error, "its short name keeps letters outside ASCII: this volume makes no "
                 "8.3 names (fsutil 8dot3name query)");
        return -1;
    }
    return 0;
}

/* The Visual C++ runtime DLLs an FMU may carry, in the order they import each other (builders/bundle.py writes
 * the same names). */
static const wchar_t *const RUNTIME_DLLS[] = {L"vcruntime140.dll", L"vcruntime140_1.dll", L"msvcp140.dll"};

int plat_load_runtime(const char *folder) { /* called under the launcher's lock: static, for a host's small stack */
    static wchar_t wide[PLAT_WIDE_PATH], full[PLAT_WIDE_PATH + 32];
    if (widen(folder, wide, PLAT_WIDE_PATH)) return -1;
    for (size_t k = 0; k < sizeof RUNTIME_DLLS / sizeof *RUNTIME_DLLS; k++) {
        if (GetModuleHandleW(RUNTIME_DLLS[k])) continue; /* the host's or the system's, loaded already */
        wcscpy(full, wide); /* fits: wide has at most PLAT_WIDE_PATH characters, a name fewer than 32 */
        wcscat(full, L"\\");
        wcscat(full, RUNTIME_DLLS[k]);
        for (wchar_t *p = full; *p; p++)
            if (*p == L'/') *p = L'\\';
        if (GetFileAttributesW(full) == INVALID_FILE_ATTRIBUTES) continue; /* not carried: the host's or none */
        if (!LoadLibraryExW(full, NULL, LOAD_WITH_ALTERED_SEARCH_PATH)) {
            char name[64] = "";
            plat_to_utf8(RUNTIME_DLLS[k], name, sizeof name);
            snprintf(last_error, sizeof last_error, "the FMU's %s beside its launcher does not load (LoadLibraryEx "
                     "error %lu)", name, (unsigned long)GetLastError());
            return -1;
        }
    }
    return 0;
}

static DWORD attributes(const char *path) {
    wchar_t wide[PLAT_WIDE_PATH];
    return plat_to_wide(path, wide, PLAT_WIDE_PATH) ? INVALID_FILE_ATTRIBUTES : GetFileAttributesW(wide);
}

int plat_is_file(const char *path) {
    DWORD a = attributes(path);
    return a != INVALID_FILE_ATTRIBUTES && !(a & FILE_ATTRIBUTE_DIRECTORY);
}

int plat_is_dir(const char *path) {
    DWORD a = attributes(path);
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
    HANDLE m = CreateMutexA(NULL, FALSE, name); /* the same mutex from every copy of this code; an ASCII name */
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
