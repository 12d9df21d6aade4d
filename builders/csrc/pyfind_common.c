/* What finding a Python shares on every system: the trail of what was tried, whether a candidate
 * fits, the paths seen and the minors to try (pyruntime.h). */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "platform.h"
#include "pyruntime.h"

void pytrail_add(PyTrail *trail, const char *format, ...) {
    if (trail->length + 8 >= sizeof trail->text) return;
    va_list args;
    va_start(args, format);
    int n = vsnprintf(trail->text + trail->length, sizeof trail->text - trail->length, format, args);
    va_end(args);
    if (n < 0) return;
    trail->length += (size_t)n < sizeof trail->text - trail->length ? (size_t)n : sizeof trail->text - trail->length - 1;
    if (trail->length + 1 < sizeof trail->text) trail->text[trail->length++] = '\n';
    trail->text[trail->length] = 0;
}

int pyfind_seen(PySeen *seen, const char *key) {
    for (int k = 0; k < seen->count; k++)
        if (!strcmp(seen->paths[k], key)) return 1;
    if (seen->count < PYFIND_SEEN_MAX) snprintf(seen->paths[seen->count++], PYRUNTIME_PATH, "%s", key);
    return 0;
}

int pyfind_minors(int first, int out[]) {
    int n = 0;
    if (first >= PYRUNTIME_OLDEST_MINOR) out[n++] = first;
    for (int m = PYFIND_NEWEST_MINOR; m >= PYRUNTIME_OLDEST_MINOR; m--)
        if (m != first) out[n++] = m;
    return n;
}

/* Whether the standard library is at `stdlib`: a folder with os.py and encodings, or a zip of it. */
static int has_stdlib(const char *stdlib) {
    size_t n = strlen(stdlib);
    if (n > 4 && !strcmp(stdlib + n - 4, ".zip")) return plat_is_file(stdlib);
    char os_py[PYRUNTIME_PATH + 8], encodings[PYRUNTIME_PATH + 32];
    snprintf(os_py, sizeof os_py, "%s/os.py", stdlib);
    snprintf(encodings, sizeof encodings, "%s/encodings/__init__.py", stdlib);
    return plat_is_file(os_py) && plat_is_file(encodings);
}

int pyfind_fits(const PyCandidate *c, PyTrail *trail, const char *absent) {
    if (c->minor < PYRUNTIME_OLDEST_MINOR) {
        pytrail_add(trail, "%s: Python 3.%d is older than 3.%d, the oldest the FMU's code and pythonfmu's binary "
                    "run on", c->origin, c->minor, PYRUNTIME_OLDEST_MINOR);
        return 0;
    }
    if (!plat_is_file(c->libpython)) {
        pytrail_add(trail, "%s: Python 3.%d, but its shared library %s is not there%s", c->origin, c->minor,
                    c->libpython, absent);
        return 0;
    }
    if (c->stable[0] && !plat_is_file(c->stable)) {
        pytrail_add(trail, "%s: Python 3.%d, but its stable-ABI library %s, which pythonfmu's binary imports, is not "
                    "there", c->origin, c->minor, c->stable);
        return 0;
    }
    if (!has_stdlib(c->stdlib)) {
        pytrail_add(trail, "%s: Python 3.%d (%s), but its standard library is not in %s (no os.py and encodings "
                    "there)", c->origin, c->minor, c->libpython, c->stdlib);
        return 0;
    }
    return 1;
}

int pyfind_override(const char *file, char *out, size_t size, char *origin, size_t origin_size) {
    FILE *f = plat_fopen(file, "r");
    if (!f) return 0;
    int got = fgets(out, (int)size, f) != NULL;
    fclose(f);
    out[strcspn(out, "\r\n")] = 0;
    snprintf(origin, origin_size, "the override file %s", file);
    return got && out[0];
}
