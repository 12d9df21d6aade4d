/* A libcosim host with no Python in it: runs an SSP system with libcosim's C API (libcosimc).
 *
 * usage: cosim_host SSP_DIR STOP STEP SAMPLE SLAVE VARIABLE...
 *
 * Loads the system in SSP_DIR (an extracted .ssp) with a fixed step of STEP seconds, simulates to
 * STOP and prints a CSV row every SAMPLE seconds: the time, then the Real VARIABLEs of SLAVE.
 * Exit status 0 on success, 1 when libcosim reports an error (its message on standard error).
 * Built by the tests against the libcosimc.so that libcosimpy ships; the few declarations it
 * needs from libcosimc's cosim.h are written out below.
 */
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SLAVE_NAME_MAX_SIZE 1024
typedef int64_t cosim_time_point;
typedef int64_t cosim_duration;
typedef uint32_t cosim_value_reference;
typedef int cosim_slave_index;
typedef struct cosim_execution_s cosim_execution;
typedef struct cosim_observer_s cosim_observer;
typedef struct {
    char name[SLAVE_NAME_MAX_SIZE];
    cosim_slave_index index;
} cosim_slave_info;
typedef struct {
    char name[SLAVE_NAME_MAX_SIZE];
    cosim_value_reference reference;
    int type, causality, variability;
} cosim_variable_description;

int cosim_log_set_output_level(int);
cosim_execution *cosim_ssp_fixed_step_execution_create(const char *, bool, cosim_time_point, cosim_duration);
size_t cosim_execution_get_num_slaves(cosim_execution *);
int cosim_execution_get_slave_infos(cosim_execution *, cosim_slave_info[], size_t);
int cosim_slave_get_num_variables(cosim_execution *, cosim_slave_index);
int cosim_slave_get_variables(cosim_execution *, cosim_slave_index, cosim_variable_description[], size_t);
cosim_observer *cosim_last_value_observer_create(void);
int cosim_execution_add_observer(cosim_execution *, cosim_observer *);
int cosim_execution_simulate_until(cosim_execution *, cosim_time_point); /* 1 when it got there */
int cosim_observer_slave_get_real(cosim_observer *, cosim_slave_index, const cosim_value_reference[], size_t,
                                  double[]);
int cosim_observer_destroy(cosim_observer *);
int cosim_execution_destroy(cosim_execution *);
const char *cosim_last_error_message(void);

static int fail(const char *what) {
    fprintf(stderr, "cosim_host: %s: %s\n", what, cosim_last_error_message());
    return 1;
}

int main(int argc, char **argv) {
    if (argc < 7) {
        fprintf(stderr, "usage: cosim_host SSP_DIR STOP STEP SAMPLE SLAVE VARIABLE...\n");
        return 2;
    }
    double stop = atof(argv[2]), step = atof(argv[3]), sample = atof(argv[4]);
    const char *slave_name = argv[5];
    int nvar = argc - 6;
    cosim_log_set_output_level(3); /* warnings and worse */
    cosim_execution *ex = cosim_ssp_fixed_step_execution_create(argv[1], true, 0, (cosim_duration)(step * 1e9 + 0.5));
    if (!ex) return fail("loading the SSP");
    size_t nslaves = cosim_execution_get_num_slaves(ex);
    cosim_slave_info *infos = calloc(nslaves, sizeof *infos);
    cosim_slave_index slave = -1;
    if (cosim_execution_get_slave_infos(ex, infos, nslaves)) return fail("slave infos");
    for (size_t i = 0; i < nslaves; i++)
        if (!strcmp(infos[i].name, slave_name)) slave = infos[i].index;
    if (slave < 0) {
        fprintf(stderr, "cosim_host: no slave %s\n", slave_name);
        return 2;
    }
    int n = cosim_slave_get_num_variables(ex, slave);
    cosim_variable_description *vars = calloc((size_t)n, sizeof *vars);
    cosim_slave_get_variables(ex, slave, vars, (size_t)n);
    cosim_value_reference *refs = calloc((size_t)nvar, sizeof *refs);
    for (int j = 0; j < nvar; j++) {
        int found = 0;
        for (int k = 0; k < n; k++)
            if (!strcmp(vars[k].name, argv[6 + j])) refs[j] = vars[k].reference, found = 1;
        if (!found) {
            fprintf(stderr, "cosim_host: %s has no variable %s\n", slave_name, argv[6 + j]);
            return 2;
        }
    }
    cosim_observer *obs = cosim_last_value_observer_create();
    if (cosim_execution_add_observer(ex, obs)) return fail("adding the observer");
    double *values = calloc((size_t)nvar, sizeof *values);
    long samples = (long)(stop / sample + 0.5);
    for (long k = 1; k <= samples; k++) {
        if (cosim_execution_simulate_until(ex, (cosim_time_point)(k * sample * 1e9 + 0.5)) != 1) return fail("simulating");
        if (cosim_observer_slave_get_real(obs, slave, refs, (size_t)nvar, values)) return fail("reading");
        printf("%.9g", k * sample);
        for (int j = 0; j < nvar; j++) printf(",%.17g", values[j]);
        printf("\n");
    }
    fflush(stdout);
    cosim_observer_destroy(obs);
    cosim_execution_destroy(ex);
    free(values), free(refs), free(vars), free(infos);
    return 0;
}
