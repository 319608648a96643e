/* A scenario's parameter blob (`railsim blob SCENARIO -o FILE`) run through the C ABI
 * exactly as `railsim run` runs it: the same constant speed, the start equilibrium
 * (railsim_settle, as `run.initial = "equilibrium"`), `steps` fixed steps, the
 * output hash fed every `every` steps and after the last. tests/c/run.sh compares the
 * printed hash with `railsim run --json` of the same scenario: a custom vehicle (a
 * vehicle file) reaches a rig with the same bits.
 * Usage: blob_run BLOB SPEED_M_S STEPS EVERY */
#include <stdio.h>
#include <stdlib.h>

#include "railsim.h"

#define MEM_WORDS 8192
static union {
    uint64_t u;
    double d;
    void *p;
} mem[MEM_WORDS];
static uint8_t blob[65536];
static union {
    uint64_t u;
    double d;
} work[4096];

int main(int argc, char **argv) {
    if (argc != 5) {
        fprintf(stderr, "usage: %s BLOB SPEED_M_S STEPS EVERY\n", argv[0]);
        return 2;
    }
    FILE *f = fopen(argv[1], "rb");
    if (!f) {
        perror(argv[1]);
        return 2;
    }
    size_t len = fread(blob, 1, sizeof blob, f);
    fclose(f);
    double speed = strtod(argv[2], NULL);
    unsigned long long steps = strtoull(argv[3], NULL, 10);
    unsigned long long every = strtoull(argv[4], NULL, 10);
    if (railsim_sim_size(RAILSIM_F64) > sizeof mem) {
        fprintf(stderr, "memory too small\n");
        return 1;
    }
    railsim_sim *sim = (railsim_sim *)mem;
    railsim_status s = railsim_create_blob(mem, sizeof mem, RAILSIM_F64, blob, len);
    if (s != RAILSIM_OK) {
        printf("create_blob: %s\n", railsim_error_name((int32_t)s));
        return 1;
    }
    if ((s = railsim_set_speed(sim, speed)) != RAILSIM_OK) {
        printf("set_speed: %s\n", railsim_error_name((int32_t)s));
        return 1;
    }
    uint32_t iterations = 0;
    if (railsim_settle_work_size() > sizeof work || railsim_settle_work_align() > sizeof work[0]) {
        fprintf(stderr, "settle work area too small\n");
        return 1;
    }
    if ((s = railsim_settle(sim, work, sizeof work, &iterations)) != RAILSIM_OK) {
        printf("settle: %s\n", railsim_error_name((int32_t)s));
        return 1;
    }
    fprintf(stderr, "settle: %u Newton iterations\n", (unsigned)iterations);
    uint64_t h = RAILSIM_FNV_OFFSET;
    for (unsigned long long k = 1; k <= steps; k++) {
        if ((s = railsim_step(sim, 1)) != RAILSIM_OK) {
            printf("step %llu: %s\n", k, railsim_error_name((int32_t)s));
            return 1;
        }
        if (k % every == 0 || k == steps) {
            if ((s = railsim_output_hash(sim, &h)) != RAILSIM_OK) {
                printf("output_hash: %s\n", railsim_error_name((int32_t)s));
                return 1;
            }
        }
    }
    printf("hash %016llx\n", (unsigned long long)h);
    railsim_drop(sim);
    return 0;
}
