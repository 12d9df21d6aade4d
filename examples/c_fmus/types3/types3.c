/* An output of every FMI 3.0 type, arrays included, as an FMI 3.0 co-simulation FMU that can ask to end
 * the simulation. After n steps, at time t:
 *
 *   y64 = t (Float64)         y32 = t / 2 (Float32)      i8 = -(n mod 100)       u8 = 7 n mod 256
 *   i16 = -300 n              u16 = 1000 n mod 65536     i32 = -100000 n         u32 = 3000000000 + n
 *   i64 = -5000000000 n - 1   u64 = 10^19 + n            b = n is odd (Boolean)  s = "step <n>" (String)
 *   bin = the 3 bytes n, 0xab, 255 - n (Binary)          e = n mod 3 + 1 (an enumeration on Int64)
 *   ya[k] = (k + 1) ua[k] + t for k = 0, 1, 2 (Float64 array of 3, from the input array ua)
 *   ia[i][j] = 10 n + 2 i + j (Int32 array of 2x2)
 *
 * The parameter terminate_at makes the first step that reaches it set terminateSimulation. Value
 * references: 0 time, 1 y64, 2 y32, 3 i8, 4 u8, 5 i16, 6 u16, 7 i32, 8 u32, 9 i64, 10 u64, 11 b, 12 s,
 * 13 bin, 14 e, 15 ua, 16 ya, 17 ia, 18 terminate_at.
 */
#include "fmi3Functions.h"
#include "../common/fmi3_trivial.h"

typedef struct {
    TEST_FMU3_FIELDS;
    double ua[3], terminate_at;
    long long n;
    char s[32];
    unsigned char bin[3];
} Types;

static void texts(Types *k) {
    snprintf(k->s, sizeof k->s, "step %lld", k->n);
    k->bin[0] = (unsigned char)k->n;
    k->bin[1] = 0xab;
    k->bin[2] = (unsigned char)(255 - k->n);
}

TEST_FMU3_REFUSE(Types)

fmi3Instance fmi3InstantiateCoSimulation(TEST_FMU3_INSTANTIATE_PARAMS) {
    TEST_FMU3_NEW_INSTANCE(Types, k);
    k->terminate_at = 1e300;
    texts(k);
    return k;
}
TEST_FMU3_ENTER_INITIALIZATION(Types)
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { return fmi3OK; }

/* The getters of the scalar integer types: one case each. */
#define TYPES_GET(T, NAME, VR, EXPR)                                                                        \
    fmi3Status fmi3Get##NAME(fmi3Instance c, const fmi3ValueReference vr[], size_t n, T v[], size_t nv) {   \
        Types *k = c;                                                                                     \
        for (size_t i = 0; i < n; i++) {                                                                  \
            if (vr[i] != VR) return refuse(k, "fmi3Get" #NAME, vr[i]);                                    \
            v[i] = (T)(EXPR);                                                                             \
        }                                                                                                 \
        return fmi3OK;                                                                                    \
    }
TYPES_GET(fmi3Int8, Int8, 3, -(k->n % 100))
TYPES_GET(fmi3UInt8, UInt8, 4, (7 * k->n) % 256)
TYPES_GET(fmi3Int16, Int16, 5, -300 * k->n)
TYPES_GET(fmi3UInt16, UInt16, 6, (1000 * k->n) % 65536)
TYPES_GET(fmi3UInt32, UInt32, 8, 3000000000ULL + (unsigned long long)k->n)
TYPES_GET(fmi3UInt64, UInt64, 10, 10000000000000000000ULL + (unsigned long long)k->n)
TYPES_GET(fmi3Float32, Float32, 2, k->time / 2.0)
TYPES_GET(fmi3Boolean, Boolean, 11, k->n % 2 == 1)

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 v[], size_t nv) {
    Types *k = c;
    size_t at = 0;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 0 || vr[i] == 1) v[at++] = k->time;
        else if (vr[i] == 18) v[at++] = k->terminate_at;
        else if (vr[i] == 15) for (int e = 0; e < 3; e++) v[at++] = k->ua[e];
        else if (vr[i] == 16) for (int e = 0; e < 3; e++) v[at++] = (e + 1) * k->ua[e] + k->time;
        else return refuse(k, "fmi3GetFloat64", vr[i]);
    }
    return at == nv ? fmi3OK : refuse(k, "fmi3GetFloat64 (nValues)", vr[0]);
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float64 v[], size_t nv) {
    Types *k = c;
    size_t at = 0;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 18) k->terminate_at = v[at++];
        else if (vr[i] == 15) for (int e = 0; e < 3; e++) k->ua[e] = v[at++];
        else return refuse(k, "fmi3SetFloat64", vr[i]);
    }
    return at == nv ? fmi3OK : refuse(k, "fmi3SetFloat64 (nValues)", vr[0]);
}
fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Int32 v[], size_t nv) {
    Types *k = c;
    size_t at = 0;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 7) v[at++] = (fmi3Int32)(-100000 * k->n);
        else if (vr[i] == 17) for (int e = 0; e < 4; e++) v[at++] = (fmi3Int32)(10 * k->n + e);
        else return refuse(k, "fmi3GetInt32", vr[i]);
    }
    return at == nv ? fmi3OK : refuse(k, "fmi3GetInt32 (nValues)", vr[0]);
}
fmi3Status fmi3GetInt64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Int64 v[], size_t nv) {
    Types *k = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 9) v[i] = -5000000000LL * k->n - 1;
        else if (vr[i] == 14) v[i] = k->n % 3 + 1;
        else return refuse(k, "fmi3GetInt64", vr[i]);
    }
    return fmi3OK;
}
fmi3Status fmi3GetString(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3String v[], size_t nv) {
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != 12) return refuse(c, "fmi3GetString", vr[i]);
        v[i] = ((Types *)c)->s;
    }
    return fmi3OK;
}
fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t n, size_t sizes[], fmi3Binary v[],
                         size_t nv) {
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != 13) return refuse(c, "fmi3GetBinary", vr[i]);
        v[i] = ((Types *)c)->bin;
        sizes[i] = 3;
    }
    return fmi3OK;
}

/* Every other setter: nothing else is settable. */
#define TYPES_NO_SET(T, NAME) TEST_FMU3_NO_SET(T, NAME)
TYPES_NO_SET(fmi3Float32, Float32)
TYPES_NO_SET(fmi3Int8, Int8)
TYPES_NO_SET(fmi3UInt8, UInt8)
TYPES_NO_SET(fmi3Int16, Int16)
TYPES_NO_SET(fmi3UInt16, UInt16)
TYPES_NO_SET(fmi3Int32, Int32)
TYPES_NO_SET(fmi3UInt32, UInt32)
TYPES_NO_SET(fmi3Int64, Int64)
TYPES_NO_SET(fmi3UInt64, UInt64)
TYPES_NO_SET(fmi3Boolean, Boolean)
TYPES_NO_SET(fmi3String, String)
fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const size_t sizes[],
                         const fmi3Binary v[], size_t nv) {
    return n ? refuse(c, "fmi3SetBinary", vr[0]) : fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noSetPrior,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                      fmi3Float64 *lastSuccessfulTime) {
    Types *k = c;
    k->n += 1;
    k->time = t + h;
    texts(k);
    *eventHandlingNeeded = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = k->time;
    *terminateSimulation = k->time >= k->terminate_at - 1e-12;
    if (*terminateSimulation) TEST_FMU3_SAY(k, fmi3OK, "reached terminate_at: the simulation should end here");
    return fmi3OK;
}

#define TEST_FMU3_HAS_TYPES
#define TEST_FMU3_HAS_WIDTHS
#include "../common/fmi3_unsupported.h"
