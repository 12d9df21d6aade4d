/* Finding a Python that can run the FMU on Windows (pyruntime.h gives the order).
 *
 * Every rule names a folder that holds a CPython: python3X.dll, python3.dll (the stable ABI, which
 * pythonfmu's binary imports) and the standard library (Lib\os.py, or python3X.zip in the
 * embeddable distribution). A folder is judged by its files alone, never by running its python.exe:
 * the minor version by the DLL's name, 32-bit by the DLL's PE header, free-threaded by the "t" of
 * python3Xt.dll. A free-threaded build has no stable ABI, and the FMU's binaries are 64-bit.
 *
 * It runs under the process-wide lock of pyruntime.c, so its large buffers are static. Paths are UTF-8, turned
 * into UTF-16 for the system's wide functions (platform.h), the registry's and the environment's included.
 */
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <windows.h>

#include "platform.h"
#include "pyruntime.h"

const char PYFIND_FIX[] = "Install CPython 3.10 or newer for Windows x64 (python.org's installer registers it), or "
                          "name one with QUADFMU_PYTHON=C:\\path\\to\\python.exe, or unzip Python's embeddable "
                          "package into %APPDATA%\\quadfmu\\python, or build the FMU with `quadfmu build "
                          "--bundle-python` so that it carries its own (docs/fmus.md, \"Windows\")";

static void copy(char *dest, size_t size, const char *src) { snprintf(dest, size, "%s", src); }

/* The machine field of a PE file's header (IMAGE_FILE_MACHINE_AMD64, _I386...), or 0. */
static unsigned pe_machine(const char *path) {
    FILE *f = plat_fopen(path, "rb");
    if (!f) return 0;
    unsigned char dos[64], pe[6];
    unsigned machine = 0;
    if (fread(dos, 1, sizeof dos, f) == sizeof dos && dos[0] == 'M' && dos[1] == 'Z') {
        long offset = (long)(dos[60] | dos[61] << 8 | dos[62] << 16 | (unsigned long)dos[63] << 24);
        if (!fseek(f, offset, SEEK_SET) && fread(pe, 1, sizeof pe, f) == sizeof pe && !memcmp(pe, "PE\0\0", 4))
            machine = pe[4] | pe[5] << 8;
    }
    fclose(f);
    return machine;
}

/* The newest python3X.dll (or, with `threaded`, python3Xt.dll) in `folder`: its minor, or -1. */
static int newest_dll(const char *folder, int threaded) {
    char pattern[PYRUNTIME_PATH + 16], name[MAX_PATH * 4];
    wchar_t wide[PLAT_WIDE_PATH];
    snprintf(pattern, sizeof pattern, "%s\\python3*.dll", folder);
    if (plat_to_wide(pattern, wide, PLAT_WIDE_PATH)) return -1;
    WIN32_FIND_DATAW data;
    HANDLE find = FindFirstFileW(wide, &data);
    int best = -1;
    if (find == INVALID_HANDLE_VALUE) return -1;
    do {
        char *end;
        if (plat_to_utf8(data.cFileName, name, sizeof name)) continue;
        long minor = strtol(name + 7, &end, 10); /* python3<minor>[t].dll */
        if (end == name + 7) continue;
        if (!_stricmp(end, threaded ? "t.dll" : ".dll") && minor > best) best = (int)minor;
    } while (FindNextFileW(find, &data));
    FindClose(find);
    return best;
}

/* The candidate of the Python installed in `where` (a folder, or a file in it); 1 when it fits. */
static int folder(const char *where, const char *origin, PyCandidate *c, PyTrail *trail, PySeen *seen) {
    char full[PYRUNTIME_PATH], key[PYRUNTIME_PATH];
    memset(c, 0, sizeof *c);
    c->minor = -1;
    snprintf(c->origin, sizeof c->origin, "%.4000s (%.4000s)", origin, where);
    wchar_t wide[PLAT_WIDE_PATH], absolute[PLAT_WIDE_PATH];
    DWORD n_full = plat_to_wide(where, wide, PLAT_WIDE_PATH) ? 0 : GetFullPathNameW(wide, PLAT_WIDE_PATH, absolute, NULL);
    if (!n_full || n_full >= PLAT_WIDE_PATH || plat_to_utf8(absolute, full, sizeof full)) copy(full, sizeof full, where);
    if (plat_is_file(full)) *(char *)plat_last_separator(full) = 0; /* python.exe or python3.dll: its folder */
    else if (!plat_is_dir(full)) {
        pytrail_add(trail, "%s: no such file or folder", c->origin);
        return 0;
    }
    size_t n = strlen(full);
    while (n > 3 && (full[n - 1] == '\\' || full[n - 1] == '/')) full[--n] = 0;
    copy(key, sizeof key, full);
    for (char *p = key; *p; p++) /* one folder, however it is spelled */
        *p = *p == '/' ? '\\' : (char)tolower((unsigned char)*p);
    if (pyfind_seen(seen, key)) return 0;
    int minor = newest_dll(full, 0);
    if (minor < 0) {
        int threaded = newest_dll(full, 1);
        if (threaded >= 0)
            pytrail_add(trail, "%s: a free-threaded build of Python 3.%d (python3%dt.dll), which has no stable ABI "
                        "for pythonfmu's binary", c->origin, threaded, threaded);
        else
            pytrail_add(trail, "%s: no python3X.dll in %s", c->origin, full);
        return 0;
    }
    c->minor = minor;
    copy(c->home, sizeof c->home, full);
    snprintf(c->libpython, sizeof c->libpython, "%.4000s\\python3%d.dll", full, minor);
    snprintf(c->stable, sizeof c->stable, "%.4000s\\python3.dll", full);
    snprintf(c->executable, sizeof c->executable, "%.4000s\\python.exe", full);
    if (!plat_is_file(c->executable)) c->executable[0] = 0;
    unsigned machine = pe_machine(c->libpython);
    if (machine != IMAGE_FILE_MACHINE_AMD64) {
        pytrail_add(trail, "%s: Python 3.%d is %s, but the FMU's binaries are 64-bit (x86-64)", c->origin, minor,
                    machine == IMAGE_FILE_MACHINE_I386 ? "32-bit" : "not an x86-64 build");
        return 0;
    }
    snprintf(c->stdlib, sizeof c->stdlib, "%.4000s\\Lib", full);
    char os_py[PYRUNTIME_PATH + 16];
    snprintf(os_py, sizeof os_py, "%s\\os.py", c->stdlib);
    if (!plat_is_file(os_py)) snprintf(c->stdlib, sizeof c->stdlib, "%.4000s\\python3%d.zip", full, minor);
    return pyfind_fits(c, trail, "");
}

int pyfind_library(const char *path, const char *origin, PyCandidate *found, PyTrail *trail) {
    static PySeen seen;
    seen.count = 0;
    return folder(path, origin, found, trail, &seen);
}

/* The FMU's own Python (quadfmu build --bundle-python): the folder `python` beside this launcher, in
 * binaries\<platform>; or, for an FMU that lies in the resources of another (a part of a container FMU,
 * resources\<part>\), the one beside the container's binary, which all its parts share. 1 when one fits. */
static int own(PyCandidate *c, PyTrail *trail, PySeen *seen) {
    static char launcher[PYRUNTIME_PATH], path[PYRUNTIME_PATH + 64];
    if (plat_module_path((const void *)&pyfind, launcher, sizeof launcher)) {
        pytrail_add(trail, "the FMU's own Python: the launcher's folder is not known");
        return 0;
    }
    char *cut = (char *)plat_last_separator(launcher); /* <fmu>\binaries\<platform>\<model>.dll */
    if (cut) *cut = 0;
    snprintf(path, sizeof path, "%s\\python", launcher);
    if (plat_is_dir(path)) return folder(path, "the FMU's own Python", c, trail, seen);
    for (int up = 0; up < 3 && cut; up++) /* <platform>, binaries, <part>: the folder that holds the FMU */
        if ((cut = (char *)plat_last_separator(launcher))) *cut = 0;
    const char *name = cut ? plat_last_separator(launcher) : NULL;
    if (name && !_stricmp(name + 1, "resources")) {
        *(char *)name = 0; /* the container's own folder */
        static const char *const platforms[] = {"win64", "x86_64-windows"}; /* its FMI 2.0 or 3.0 binaries */
        for (int k = 0; k < 2; k++) {
            snprintf(path, sizeof path, "%s\\binaries\\%s\\python", launcher, platforms[k]);
            if (plat_is_dir(path)) return folder(path, "the Python of the FMU that holds this FMU", c, trail, seen);
        }
    }
    pytrail_add(trail, "the FMU's own Python: none in it (`quadfmu build --bundle-python` puts one in)");
    return 0;
}

/* The folder the user names: QUADFMU_PYTHON, else %APPDATA%\quadfmu\python (a folder holding a
 * Python, or a file whose first line names one). */
static int named(char *out, size_t size, char *origin, size_t origin_size) {
    static char env[PYRUNTIME_PATH], appdata[PYRUNTIME_PATH];
    if (plat_getenv("QUADFMU_PYTHON", env, sizeof env)) {
        copy(out, size, env);
        copy(origin, origin_size, "QUADFMU_PYTHON");
        return 1;
    }
    if (!plat_getenv("APPDATA", appdata, sizeof appdata)) return 0;
    char file[PYRUNTIME_PATH];
    snprintf(file, sizeof file, "%s\\quadfmu\\python", appdata);
    if (plat_is_dir(file)) {
        copy(out, size, file);
        copy(origin, origin_size, "the folder %APPDATA%\\quadfmu\\python");
        return 1;
    }
    return pyfind_override(file, out, size, origin, origin_size);
}

/* The Pythons that PEP 514 registers under `root`, newest first; 1 when one fits. */
static int registry(HKEY root, const char *root_name, PyCandidate *c, PyTrail *trail, PySeen *seen) {
    HKEY core;
    if (RegOpenKeyExW(root, L"Software\\Python\\PythonCore", 0, KEY_READ | KEY_WOW64_64KEY, &core) != ERROR_SUCCESS) {
        pytrail_add(trail, "the registry: no %s\\Software\\Python\\PythonCore", root_name);
        return 0;
    }
    char tags[32][64];
    int count = 0;
    for (DWORD k = 0; count < 32; k++) {
        wchar_t tag[64];
        DWORD length = sizeof tag / sizeof *tag;
        if (RegEnumKeyExW(core, k, tag, &length, NULL, NULL, NULL, NULL) != ERROR_SUCCESS) break;
        if (!plat_to_utf8(tag, tags[count], sizeof tags[count])) count++;
    }
    int order[PYFIND_NEWEST_MINOR + 2], minors = pyfind_minors(-1, order), fitted = 0;
    for (int m = 0; m < minors + 1 && !fitted; m++) /* by minor, newest first; then tags of no minor we know */
        for (int t = 0; t < count && !fitted; t++) {
            char *end;
            long minor = strncmp(tags[t], "3.", 2) ? -1 : strtol(tags[t] + 2, &end, 10);
            if (m < minors ? minor != order[m] : minor >= PYRUNTIME_OLDEST_MINOR && minor <= PYFIND_NEWEST_MINOR)
                continue;
            char origin[256], path[PYRUNTIME_PATH];
            snprintf(origin, sizeof origin, "the registry %s\\Software\\Python\\PythonCore\\%s", root_name, tags[t]);
            HKEY tag;
            char install[96];
            static wchar_t winstall[96], wpath[PLAT_WIDE_PATH];
            snprintf(install, sizeof install, "%s\\InstallPath", tags[t]);
            DWORD size = sizeof wpath;
            if (plat_to_wide(install, winstall, 96) ||
                RegOpenKeyExW(core, winstall, 0, KEY_READ | KEY_WOW64_64KEY, &tag) != ERROR_SUCCESS) {
                pytrail_add(trail, "%s: no InstallPath", origin);
                continue;
            }
            LSTATUS got = RegGetValueW(tag, NULL, NULL, RRF_RT_REG_SZ, NULL, wpath, &size);
            RegCloseKey(tag);
            if (got != ERROR_SUCCESS || plat_to_utf8(wpath, path, sizeof path)) {
                pytrail_add(trail, "%s: no InstallPath", origin);
                continue;
            }
            if (strstr(tags[t], "-32") || strstr(tags[t], "-arm")) {
                pytrail_add(trail, "%s (%s): a %s Python, but the FMU's binaries are 64-bit (x86-64)", origin, path,
                            strstr(tags[t], "-32") ? "32-bit" : "ARM");
                continue;
            }
            if (minor < PYRUNTIME_OLDEST_MINOR) {
                pytrail_add(trail, "%s (%s): Python %s is older than 3.%d, the oldest the FMU's code and pythonfmu's "
                            "binary run on", origin, path, tags[t], PYRUNTIME_OLDEST_MINOR);
                continue;
            }
            fitted = folder(path, origin, c, trail, seen);
        }
    RegCloseKey(core);
    return fitted;
}

/* python.exe, then python3.dll, in the folders of the PATH; 1 when one fits. */
static int on_path(PyCandidate *c, PyTrail *trail, PySeen *seen) {
    static char path[3 * 32768], file[PYRUNTIME_PATH]; /* the longest PATH, as UTF-8 */
    if (!plat_getenv("PATH", path, sizeof path)) {
        pytrail_add(trail, "the PATH: not set");
        return 0;
    }
    static const char *const names[] = {"python.exe", "python3.dll"};
    int any = 0;
    for (int k = 0; k < 2; k++)
        for (char *dir = path, *end; *dir; dir = *end ? end + 1 : end) {
            end = dir + strcspn(dir, ";");
            if (end == dir) continue;
            snprintf(file, sizeof file, "%.*s\\%s", (int)(end - dir), dir, names[k]);
            if (!plat_is_file(file)) continue;
            any = 1;
            char origin[64];
            snprintf(origin, sizeof origin, "%s on the PATH", names[k]);
            if (folder(file, origin, c, trail, seen)) return 1;
        }
    if (!any) pytrail_add(trail, "the PATH: no python.exe or python3.dll in its folders");
    return 0;
}

int pyfind(const char *resources, PyCandidate *found, PyTrail *trail) {
    static PySeen seen;
    static char path[PYRUNTIME_PATH], origin[PYRUNTIME_PATH + 64];
    seen.count = 0;
    if (own(found, trail, &seen)) return 0;
    if (named(path, sizeof path, origin, sizeof origin)) {
        if (folder(path, origin, found, trail, &seen)) return 0;
        return 2;
    }
    pytrail_add(trail, "QUADFMU_PYTHON: not set, and no %%APPDATA%%\\quadfmu\\python");
    if (registry(HKEY_CURRENT_USER, "HKCU", found, trail, &seen)) return 0;
    if (registry(HKEY_LOCAL_MACHINE, "HKLM", found, trail, &seen)) return 0;
    if (on_path(found, trail, &seen)) return 0;
    return 1;
}

void *pyfind_running(char *path, size_t size) {
    for (int m = PYFIND_NEWEST_MINOR; m >= 0; m--) {
        char name[32];
        snprintf(name, sizeof name, "python3%d.dll", m);
        HMODULE lib = GetModuleHandleA(name);
        if (!lib) continue;
        static wchar_t wide[PLAT_WIDE_PATH];
        DWORD n = GetModuleFileNameW(lib, wide, PLAT_WIDE_PATH);
        if (n == 0 || n >= PLAT_WIDE_PATH || plat_to_utf8(wide, path, size)) {
            path[0] = 0;
            return lib;
        }
        char stable[PYRUNTIME_PATH + 16]; /* pythonfmu's binary imports python3.dll: have the one beside it */
        snprintf(stable, sizeof stable, "%s", path);
        char *separator = (char *)plat_last_separator(stable);
        if (separator && !GetModuleHandleA("python3.dll")) {
            strcpy(separator + 1, "python3.dll");
            plat_open(stable, 0);
        }
        return lib;
    }
    return NULL;
}

void *pyfind_load(const PyCandidate *c, char *error, size_t size) {
    /* python3.dll forwards to python3X.dll, and the forwarded functions resolve once that is loaded */
    void *lib = plat_open(c->libpython, 0);
    if (!lib || !plat_open(c->stable, 0)) {
        snprintf(error, size, "%s", plat_error());
        return NULL;
    }
    return lib;
}
