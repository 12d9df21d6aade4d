/* Arrays sized by structural parameters, as an FMI 3.0 co-simulation FMU.
 *
 * The structural parameters n (1 to 8) and m (1 to 4) are set in Configuration Mode only; setting
 * them elsewhere is refused. They size the parameter gain[n] (k + 1 by default, reset when n changes),
 * the input u[n], and the outputs, at time t:
 *
 *   y[k] = gain[k] u[k] + (k + 1) t      z[i][j] = 10 i + j + t (n x m, row-major)      total = sum of y
 *
 * Value references: 0 time, 1 n, 2 m, 3 gain, 4 u, 5 y, 6 z, 7 total.
 */
#include "fmi3Functions.h"
#include "../common/fmi3_trivial.h"

#define N_MAX 8
#define M_MAX 4

typedef struct {
    TEST_FMU3_FIELDS;
    size_t n, m;
    int configuring;
    double gain[N_MAX], u[N_MAX];
} Sized;

TEST_FMU3_REFUSE(Sized)

static void defaults(Sized *k) {
    for (size_t i = 0; i < N_MAX; i++) {
        k->gain[i] = (double)(i + 1);
        k->u[i] = 0.0;
    }
}

static double y_of(const Sized *k, size_t i) { return k->gain[i] * k->u[i] + (double)(i + 1) * k->time; }

fmi3Instance fmi3InstantiateCoSimulation(TEST_FMU3_INSTANTIATE_PARAMS) {
    TEST_FMU3_NEW_INSTANCE(Sized, k);
    k->n = 3;
    k->m = 2;
    defaults(k);
    return k;
}
fmi3Status fmi3Reset(fmi3Instance c) {
    Sized *k = c;
    k->n = 3;
    k->m = 2;
    k->time = 0.0;
    k->configuring = 0;
    defaults(k);
    return fmi3OK;
}
fmi3Status fmi3EnterConfigurationMode(fmi3Instance c) { ((Sized *)c)->configuring = 1; return fmi3OK; }
fmi3Status fmi3ExitConfigurationMode(fmi3Instance c) { ((Sized *)c)->configuring = 0; return fmi3OK; }
TEST_FMU3_ENTER_INITIALIZATION(Sized)
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { return fmi3OK; }

fmi3Status fmi3GetUInt64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3UInt64 v[], size_t nv) {
    Sized *k = c;
    if (nv != n) return refuse(k, "fmi3GetUInt64 (nValues)", n ? vr[0] : 0);
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 1) v[i] = k->n;
        else if (vr[i] == 2) v[i] = k->m;
        else return refuse(k, "fmi3GetUInt64", vr[i]);
    }
    return fmi3OK;
}
fmi3Status fmi3SetUInt64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3UInt64 v[], size_t nv) {
    Sized *k = c;
    if (nv != n) return refuse(k, "fmi3SetUInt64 (nValues)", n ? vr[0] : 0);
    for (size_t i = 0; i < n; i++) {
        if (!k->configuring) {
            TEST_FMU3_SAY(k, fmi3Error, "n and m are structural parameters: set them in Configuration Mode");
            return fmi3Error;
        }
        if (vr[i] == 1 && v[i] >= 1 && v[i] <= N_MAX) {
            if (v[i] != k->n) defaults(k);
            k->n = (size_t)v[i];
        } else if (vr[i] == 2 && v[i] >= 1 && v[i] <= M_MAX) {
            k->m = (size_t)v[i];
        } else {
            TEST_FMU3_SAY(k, fmi3Error, "n must be 1 to 8 and m 1 to 4");
            return fmi3Error;
        }
    }
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 v[], size_t nv) {
    Sized *k = c;
    size_t at = 0;
    for (size_t r = 0; r < n; r++) {
        size_t need = vr[r] == 6 ? k->n * k->m : (vr[r] >= 3 && vr[r] <= 5) ? k->n : 1;
        if (at + need > nv) return refuse(k, "fmi3GetFloat64 (nValues)", vr[r]);
        if (vr[r] == 0) v[at++] = k->time;
        else if (vr[r] == 3) for (size_t i = 0; i < k->n; i++) v[at++] = k->gain[i];
        else if (vr[r] == 4) for (size_t i = 0; i < k->n; i++) v[at++] = k->u[i];
        else if (vr[r] == 5) for (size_t i = 0; i < k->n; i++) v[at++] = y_of(k, i);
        else if (vr[r] == 6) {
            for (size_t i = 0; i < k->n; i++)
                for (size_t j = 0; j < k->m; j++) v[at++] = 10.0 * (double)i + (double)j + k->time;
        } else if (vr[r] == 7) {
            double total = 0.0;
            for (size_t i = 0; i < k->n; i++) total += y_of(k, i);
            v[at++] = total;
        } else return refuse(k, "fmi3GetFloat64", vr[r]);
    }
    return at == nv ? fmi3OK : refuse(k, "fmi3GetFloat64 (nValues)", n ? vr[0] : 0);
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float64 v[], size_t nv) {
    Sized *k = c;
    size_t at = 0;
    for (size_t r = 0; r < n; r++) {
        if (at + k->n > nv) return refuse(k, "fmi3SetFloat64 (nValues)", vr[r]);
        if (vr[r] == 3) for (size_t i = 0; i < k->n; i++) k->gain[i] = v[at++];
        else if (vr[r] == 4) for (size_t i = 0; i < k->n; i++) k->u[i] = v[at++];
        else return refuse(k, "fmi3SetFloat64", vr[r]);
    }
    return at == nv ? fmi3OK : refuse(k, "fmi3SetFloat64 (nValues)", n ? vr[0] : 0);
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noSetPrior,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                      fmi3Float64 *lastSuccessfulTime) {
    Sized *k = c;
    k->time = t + h;
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = k->time;
    return fmi3OK;
}

/* Nothing else is settable or readable. */
#define SIZED_NO(T, NAME) TEST_FMU3_NO_GET(T, NAME) TEST_FMU3_NO_SET(T, NAME)
SIZED_NO(fmi3Float32, Float32)
SIZED_NO(fmi3Int8, Int8)
SIZED_NO(fmi3UInt8, UInt8)
SIZED_NO(fmi3Int16, Int16)
SIZED_NO(fmi3UInt16, UInt16)
SIZED_NO(fmi3Int32, Int32)
SIZED_NO(fmi3UInt32, UInt32)
SIZED_NO(fmi3Int64, Int64)
SIZED_NO(fmi3Boolean, Boolean)
SIZED_NO(fmi3String, String)
fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t n, size_t sizes[], fmi3Binary v[],
                         size_t nv) {
    return n ? refuse(c, "fmi3GetBinary", vr[0]) : fmi3OK;
}
fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const size_t sizes[],
                         const fmi3Binary v[], size_t nv) {
    return n ? refuse(c, "fmi3SetBinary", vr[0]) : fmi3OK;
}

#define TEST_FMU3_HAS_TYPES
#define TEST_FMU3_HAS_WIDTHS
#define TEST_FMU3_HAS_RESET
#define TEST_FMU3_HAS_CONFIGURATION
#include "../common/fmi3_unsupported.h"
