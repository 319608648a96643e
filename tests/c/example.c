/* railsim C ABI example and check (plain C99): one fixed run in both precisions, with a
 * snapshot/disturb/restore in the middle, and the garbage a rig could pass. The same
 * source runs on the host (gcc) and on a Cortex-M4F under QEMU (arm-none-eabi-gcc,
 * newlib + semihosting). tests/c/run.sh compares the "hash" lines with the Rust run of
 * the same scenario (`cargo run -p railsim-ffi --example reference`). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "railsim.h"

/* Caller-provided memory: static, no heap. 32 KiB each covers the f64 simulation. */
#define MEM_WORDS 4096
typedef union {
    uint64_t u;
    double d;
    void *p;
} word;
static word mem_a[MEM_WORDS];
static word mem_b[MEM_WORDS];
static word snap[512];
static uint8_t blob[8192];
/* railsim_settle's scratch memory (railsim_settle_work_size(), 28 KB). */
#define SETTLE_WORDS 3600
static word settle_work[SETTLE_WORDS];

static int failures;

static void expect(railsim_status got, railsim_status want, const char *what, int line) {
    if (got != want) {
        printf("FAIL line %d: %s: got %s, want %s\n", line, what, railsim_error_name((int32_t)got),
               railsim_error_name((int32_t)want));
        failures++;
    }
}
#define EXPECT(expr, want) expect((expr), (want), #expr, __LINE__)
#define OK(expr) EXPECT(expr, RAILSIM_OK)

static const double DT = 2e-4;
#define STEPS 400 /* REFERENCE_STEPS */

/* The reference inputs (ffi/src/lib.rs, reference_inputs). */
static railsim_inputs reference_inputs(void) {
    railsim_inputs in;
    memset(&in, 0, sizeof in);
    in.speed = 30.0;
    in.torque[0] = -300.0;
    in.torque[1] = -300.0;
    in.torque[2] = 200.0;
    in.torque[3] = 200.0;
    in.use_friction = 0;
    in.body_loads[0][0] = 500.0;
    in.body_loads[0][1] = 2000.0;
    in.body_loads[0][4] = 100.0;
    in.body_loads[2][4] = -50.0;
    return in;
}

static railsim_sim *create(word *mem, uint32_t precision, uint64_t seed) {
    OK(railsim_create_preset(mem, sizeof mem_a, precision, RAILSIM_VEHICLE_MANCHESTER, 6, seed, DT,
                             30.0));
    return (railsim_sim *)mem;
}

static uint64_t hash_now(railsim_sim *sim) {
    uint64_t h = RAILSIM_FNV_OFFSET;
    OK(railsim_output_hash(sim, &h));
    return h;
}

/* Manchester vehicle, FRA 6, seed 42, 400 steps of 0.2 ms; FNV-1a over the 146 outputs
 * after every step. Steps 1-200 one by one; then a snapshot, 37 steps at another speed,
 * a restore; steps 201-400 by advance_to(k dt). */
static uint64_t run(uint32_t precision) {
    railsim_sim *sim = create(mem_a, precision, 42);
    railsim_inputs in = reference_inputs();
    uint64_t h = RAILSIM_FNV_OFFSET;
    int k;
    OK(railsim_set_inputs(sim, &in));
    for (k = 1; k <= STEPS / 2; k++) {
        OK(railsim_step(sim, 1));
        OK(railsim_output_hash(sim, &h));
    }
    OK(railsim_snapshot(sim, snap, railsim_snapshot_size()));
    OK(railsim_set_speed(sim, 45.0));
    OK(railsim_step(sim, 37));
    OK(railsim_restore(sim, snap, railsim_snapshot_size()));
    for (k = STEPS / 2 + 1; k <= STEPS; k++) {
        OK(railsim_advance_to(sim, k * DT));
        OK(railsim_output_hash(sim, &h));
    }
    OK(railsim_drop(sim));
    return h;
}

/* Snapshot words (ffi/src/lib.rs): 6 header words (checksum at word 5), the 111 state
 * values, the step counter, the position, the last and the held inputs (31 words each,
 * speed first). */
#define SNAP_STATE 6
#define SNAP_STEPS 117
#define SNAP_LAST_INPUTS 119
#define SNAP_HELD_INPUTS 150

static void put_word(uint8_t *s, unsigned w, uint64_t v) {
    int k;
    for (k = 0; k < 8; k++) s[8 * w + k] = (uint8_t)(v >> (8 * k));
}

static uint64_t double_bits(double d) {
    uint64_t u;
    memcpy(&u, &d, sizeof u);
    return u;
}

/* Recomputes the checksum as the library does (FNV-1a 64 over every byte but the
 * checksum's own), so a crafted snapshot gets past the integrity check and only the
 * content validation stands between it and the simulation. */
static void reseal(uint8_t *s, size_t n) {
    uint64_t h = RAILSIM_FNV_OFFSET;
    size_t i;
    for (i = 0; i < n; i++) {
        if (i < 40 || i >= 48) {
            h ^= s[i];
            h *= 0x00000100000001b3ull;
        }
    }
    put_word(s, 5, h);
}

/* Restores `good` with word `w` replaced by `v` (checksum recomputed): must be refused. */
static void crafted(railsim_sim *sim, const word *good, unsigned w, uint64_t v, int line) {
    static word bad[512];
    memcpy(bad, good, railsim_snapshot_size());
    put_word((uint8_t *)bad, w, v);
    reseal((uint8_t *)bad, railsim_snapshot_size());
    expect(railsim_restore(sim, bad, railsim_snapshot_size()), RAILSIM_ERR_SNAPSHOT,
           "railsim_restore(crafted snapshot)", line);
}

/* Garbage in: an error code, and the simulation stays where it was. */
static void robustness(void) {
    railsim_sim *sim = create(mem_a, RAILSIM_F64, 42);
    railsim_inputs in = reference_inputs(), bad;
    size_t size = railsim_sim_size(RAILSIM_F64), len = 0;
    double out[RAILSIM_N_CHANNELS], x = 0.0;
    uint64_t before, n = 0;
    word *misaligned = (word *)((char *)mem_b + 4);
    static word good[512], outw[RAILSIM_N_CHANNELS + 1];
    double *mis_d = (double *)((char *)outw + 4);

    OK(railsim_set_inputs(sim, &in));
    OK(railsim_step(sim, 10));
    before = hash_now(sim);

    bad = in;
    bad.speed = NAN;
    EXPECT(railsim_set_inputs(sim, &bad), RAILSIM_ERR_ARGUMENT);
    bad = in;
    bad.speed = -3.0;
    EXPECT(railsim_set_inputs(sim, &bad), RAILSIM_ERR_ARGUMENT);
    bad = in;
    bad.use_friction = 1; /* all zero */
    EXPECT(railsim_set_inputs(sim, &bad), RAILSIM_ERR_ARGUMENT);
    EXPECT(railsim_set_inputs(sim, NULL), RAILSIM_ERR_NULL);
    EXPECT(railsim_set_speed(sim, NAN), RAILSIM_ERR_ARGUMENT);
    EXPECT(railsim_advance_to(sim, 10.5 * DT), RAILSIM_ERR_NOT_ON_GRID);
    EXPECT(railsim_advance_to(sim, 9 * DT), RAILSIM_ERR_IN_THE_PAST);
    EXPECT(railsim_output(sim, RAILSIM_N_CHANNELS, &x), RAILSIM_ERR_INDEX);
    EXPECT(railsim_outputs(sim, out, RAILSIM_N_CHANNELS - 1), RAILSIM_ERR_BUFFER_SIZE);
    EXPECT(railsim_snapshot(sim, snap, railsim_snapshot_size() - 1), RAILSIM_ERR_BUFFER_SIZE);
    EXPECT(railsim_step(NULL, 1), RAILSIM_ERR_NULL);

    /* Creation failures into the live simulation's memory leave it alone. */
    EXPECT(railsim_create_preset(mem_a, size, RAILSIM_F64, 0, 6, 42, -DT, 30.0),
           RAILSIM_ERR_ARGUMENT);
    EXPECT(railsim_create_preset(mem_a, size, RAILSIM_F64, 0, 6, 42, NAN, 30.0),
           RAILSIM_ERR_ARGUMENT);
    EXPECT(railsim_create_preset(mem_a, size - 1, RAILSIM_F64, 0, 6, 42, DT, 30.0),
           RAILSIM_ERR_BUFFER_SIZE);
    EXPECT(railsim_create_preset(NULL, size, RAILSIM_F64, 0, 6, 42, DT, 30.0), RAILSIM_ERR_NULL);
    EXPECT(railsim_create_preset(misaligned, size, RAILSIM_F64, 0, 6, 42, DT, 30.0),
           RAILSIM_ERR_ALIGNMENT);
    EXPECT(railsim_create_preset(mem_a, size, RAILSIM_F64, 9, 6, 42, DT, 30.0), RAILSIM_ERR_PRESET);
    EXPECT(railsim_create_preset(mem_a, size, 48, 0, 6, 42, DT, 30.0), RAILSIM_ERR_PRECISION);
    EXPECT(railsim_create_preset(mem_a, size, RAILSIM_F64, 0, 6, 42, 0.05, 30.0),
           RAILSIM_ERR_TIME_STEP);

    /* Blobs: the preset's blob builds the same simulation; a flipped bit does not. */
    OK(railsim_preset_blob(blob, sizeof blob, 0, 6, 42, DT, 30.0, &len));
    blob[len / 2] ^= 0x08;
    EXPECT(railsim_create_blob(mem_a, size, RAILSIM_F64, blob, len), RAILSIM_ERR_BLOB_CORRUPT);
    EXPECT(railsim_create_blob(mem_a, size, RAILSIM_F64, blob, 7), RAILSIM_ERR_BLOB_CORRUPT);
    EXPECT(railsim_create_blob(mem_a, size, RAILSIM_F64, NULL, len), RAILSIM_ERR_NULL);
    blob[len / 2] ^= 0x08;
    OK(railsim_create_blob(mem_b, size, RAILSIM_F64, blob, len));
    OK(railsim_set_inputs((railsim_sim *)mem_b, &in));
    OK(railsim_step((railsim_sim *)mem_b, 10));
    if (hash_now((railsim_sim *)mem_b) != before) {
        printf("FAIL: blob simulation differs from the preset simulation\n");
        failures++;
    }

    /* Crafted snapshots with valid checksums (issue 17, items 1-2): the contents are
     * validated, refused with RAILSIM_ERR_SNAPSHOT, and nothing changes. The resealed
     * original is the control: it restores. */
    OK(railsim_snapshot(sim, good, railsim_snapshot_size()));
    crafted(sim, good, SNAP_STEPS, UINT64_MAX, __LINE__);
    crafted(sim, good, SNAP_STEPS, (1ull << 53) + 1, __LINE__);
    crafted(sim, good, SNAP_STATE, double_bits(1e300), __LINE__);
    crafted(sim, good, SNAP_STATE, double_bits(INFINITY), __LINE__);
    crafted(sim, good, SNAP_STATE + 4, double_bits(3.0), __LINE__); /* carbody yaw 3 rad */
    crafted(sim, good, SNAP_LAST_INPUTS, double_bits(300.0), __LINE__);
    crafted(sim, good, SNAP_HELD_INPUTS, double_bits(1e300), __LINE__);
    crafted(sim, good, SNAP_HELD_INPUTS, double_bits(-1.0), __LINE__);
    memcpy(snap, good, railsim_snapshot_size());
    reseal((uint8_t *)snap, railsim_snapshot_size());
    OK(railsim_restore(sim, snap, railsim_snapshot_size()));

    /* Issue 17, item 3: a dt that rounds to 0 in f32 (or is below RAILSIM_MIN_DT). */
    EXPECT(railsim_create_preset(mem_b, sizeof mem_b, RAILSIM_F32, 0, 6, 42, 1e-300, 20.0),
           RAILSIM_ERR_ARGUMENT);
    EXPECT(railsim_create_preset(mem_b, sizeof mem_b, RAILSIM_F64, 0, 6, 42, 1e-300, 20.0),
           RAILSIM_ERR_ARGUMENT);
    EXPECT(railsim_create_preset(mem_b, sizeof mem_b, RAILSIM_F32, 0, 6, 42,
                                 RAILSIM_MIN_DT / 2, 20.0),
           RAILSIM_ERR_ARGUMENT);
    EXPECT(railsim_preset_blob(blob, sizeof blob, 0, 6, 42, 1e-300, 30.0, &len),
           RAILSIM_ERR_ARGUMENT);
    OK(railsim_create_preset(mem_b, sizeof mem_b, RAILSIM_F32, 0, 6, 42, RAILSIM_MIN_DT, 20.0));

    /* Issue 17, item 4: pointers misaligned for their type are refused, never used. */
    EXPECT(railsim_outputs(sim, mis_d, RAILSIM_N_CHANNELS), RAILSIM_ERR_ALIGNMENT);
    EXPECT(railsim_output(sim, 0, mis_d), RAILSIM_ERR_ALIGNMENT);
    EXPECT(railsim_time(sim, mis_d), RAILSIM_ERR_ALIGNMENT);
    EXPECT(railsim_steps(sim, (uint64_t *)mis_d), RAILSIM_ERR_ALIGNMENT);
    EXPECT(railsim_output_hash(sim, (uint64_t *)mis_d), RAILSIM_ERR_ALIGNMENT);
    EXPECT(railsim_set_inputs(sim, (const railsim_inputs *)mis_d), RAILSIM_ERR_ALIGNMENT);
    OK(railsim_outputs(sim, &outw[0].d, RAILSIM_N_CHANNELS));

    /* Issue 17, item 5: one validation path for set_inputs and set_speed (-1e-300 is
     * negative in f32 too, though it rounds to -0); a time on the grid before the
     * current one is in the past, negative times included. */
    {
        railsim_sim *s32 = create(mem_b, RAILSIM_F32, 42);
        bad = in;
        bad.speed = -1e-300;
        EXPECT(railsim_set_inputs(s32, &bad), RAILSIM_ERR_ARGUMENT);
        EXPECT(railsim_set_speed(s32, -1e-300), RAILSIM_ERR_ARGUMENT);
        EXPECT(railsim_set_inputs(sim, &bad), RAILSIM_ERR_ARGUMENT);
        EXPECT(railsim_set_speed(sim, -1e-300), RAILSIM_ERR_ARGUMENT);
        bad.speed = 200.0;
        OK(railsim_set_inputs(s32, &bad));
        OK(railsim_set_speed(s32, 200.0));
        EXPECT(railsim_set_speed(s32, 200.00001), RAILSIM_ERR_ARGUMENT);
        EXPECT(railsim_advance_to(s32, -DT), RAILSIM_ERR_IN_THE_PAST);
        EXPECT(railsim_advance_to(sim, -DT), RAILSIM_ERR_IN_THE_PAST);
        EXPECT(railsim_advance_to(sim, -1e6 * DT), RAILSIM_ERR_IN_THE_PAST);
        EXPECT(railsim_advance_to(sim, -10.5 * DT), RAILSIM_ERR_NOT_ON_GRID);
    }

    /* A snapshot of another simulation (seed 43) is refused. */
    create(mem_b, RAILSIM_F64, 43);
    OK(railsim_snapshot((railsim_sim *)mem_b, snap, railsim_snapshot_size()));
    EXPECT(railsim_restore(sim, snap, railsim_snapshot_size()), RAILSIM_ERR_FOREIGN_SNAPSHOT);
    ((uint8_t *)snap)[300] ^= 1;
    EXPECT(railsim_restore(sim, snap, railsim_snapshot_size()), RAILSIM_ERR_SNAPSHOT);

    /* railsim_settle's arguments: nothing changes on an error. */
    {
        uint32_t it = 7;
        size_t ws = railsim_settle_work_size();
        EXPECT(railsim_settle(sim, NULL, ws, &it), RAILSIM_ERR_NULL);
        EXPECT(railsim_settle(sim, (char *)settle_work + 4, ws, &it), RAILSIM_ERR_ALIGNMENT);
        EXPECT(railsim_settle(sim, settle_work, ws - 1, &it), RAILSIM_ERR_BUFFER_SIZE);
        EXPECT(railsim_settle(sim, settle_work, ws, (uint32_t *)((char *)outw + 2)),
               RAILSIM_ERR_ALIGNMENT);
        EXPECT(railsim_settle(NULL, settle_work, ws, &it), RAILSIM_ERR_NULL);
        if (it != 7) {
            printf("FAIL: a refused settle wrote its iterations\n");
            failures++;
        }
    }

    if (hash_now(sim) != before) {
        printf("FAIL: garbage changed the simulation\n");
        failures++;
    }
    OK(railsim_steps(sim, &n));
    if (n != 10) {
        printf("FAIL: %llu steps after garbage, want 10\n", (unsigned long long)n);
        failures++;
    }
    OK(railsim_drop(sim));
    EXPECT(railsim_step(sim, 1), RAILSIM_ERR_NOT_A_SIMULATION);
}

/* railsim_settle on the preset's tangent at step 0 (irregularities faded in from zero)
 * at a constant speed: already in equilibrium, 0 iterations, and the run after it is the
 * run without it, bit for bit. Under the reference inputs' torques and body loads the
 * equilibrium is elsewhere: it takes Newton iterations. */
static void settle_on_tangent(void) {
    railsim_sim *a = create(mem_a, RAILSIM_F64, 42), *b = create(mem_b, RAILSIM_F64, 42);
    railsim_inputs in = reference_inputs();
    uint32_t it = 99;
    memset(&in, 0, sizeof in);
    in.speed = 30.0;
    OK(railsim_set_inputs(a, &in));
    OK(railsim_set_inputs(b, &in));
    OK(railsim_settle(a, settle_work, sizeof settle_work, &it));
    OK(railsim_step(a, 50));
    OK(railsim_step(b, 50));
    if (it != 0 || hash_now(a) != hash_now(b)) {
        printf("FAIL: settle on tangent: %u iterations, hashes %s\n", (unsigned)it,
               hash_now(a) == hash_now(b) ? "equal" : "differ");
        failures++;
    }
    OK(railsim_drop(a));
    OK(railsim_drop(b));
    a = create(mem_a, RAILSIM_F64, 42);
    in = reference_inputs();
    OK(railsim_set_inputs(a, &in));
    OK(railsim_settle(a, settle_work, sizeof settle_work, &it));
    if (it == 0) {
        printf("FAIL: settle under torques and body loads took no iteration\n");
        failures++;
    }
    OK(railsim_drop(a));
}

int main(void) {
    uint64_t h64, h32;
    if (railsim_sim_size(RAILSIM_F64) > sizeof mem_a || railsim_sim_align() > sizeof(word) ||
        railsim_snapshot_size() > sizeof snap || railsim_settle_work_size() > sizeof settle_work ||
        railsim_settle_work_align() > sizeof(word)) {
        printf("FAIL: static buffers too small\n");
        return 1;
    }
    printf("sizes f32 %u f64 %u align %u snapshot %u\n", (unsigned)railsim_sim_size(RAILSIM_F32),
           (unsigned)railsim_sim_size(RAILSIM_F64), (unsigned)railsim_sim_align(),
           (unsigned)railsim_snapshot_size());
    printf("channel 3 %s [%s], channel 21 %s [%s]\n", railsim_channel_name(3),
           railsim_channel_unit(3), railsim_channel_name(21), railsim_channel_unit(21));
    h64 = run(RAILSIM_F64);
    h32 = run(RAILSIM_F32);
    robustness();
    settle_on_tangent();
    printf("robustness %s\n", failures ? "FAILED" : "ok");
    printf("hash f64 %016llx\n", (unsigned long long)h64);
    printf("hash f32 %016llx\n", (unsigned long long)h32);
    return failures ? 1 : 0;
}
