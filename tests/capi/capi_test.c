/* The C ABI from C99: every entry point, its error paths, and the guarantees engines rely on. */
#if !defined(_WIN32)
#define _POSIX_C_SOURCE 200112L /* pthreads */
#include <pthread.h>
#endif
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "loopfield_bake.h"

static int failures = 0;

#define CHECK(cond)                                                                \
    do {                                                                           \
        if (!(cond)) {                                                             \
            fprintf(stderr, "%s:%d: CHECK failed: %s (last error: %s)\n", __FILE__, \
                    __LINE__, #cond, lf_last_error());                             \
            ++failures;                                                            \
        }                                                                          \
    } while (0)
#define CHECK_RESULT(call, expected)                                                             \
    do {                                                                                         \
        lf_result r_ = (call);                                                                   \
        if (r_ != (expected)) {                                                                  \
            fprintf(stderr, "%s:%d: %s returned %s, expected %s (last error: %s)\n", __FILE__, \
                    __LINE__, #call, lf_result_string(r_), #expected, lf_last_error());          \
            ++failures;                                                                          \
        }                                                                                        \
    } while (0)
#define CHECK_OK(call) CHECK_RESULT(call, LF_OK)

enum { NX = 12, NY = 10, NZ = 16, FRAMES = 14, VOXELS = NX * NY * NZ, K = 8 };

static float input[FRAMES * VOXELS * 3];

/* A smooth field that changes with time and never repeats within FRAMES. */
static void make_input(void) {
    int f, x, y, z;
    for (f = 0; f < FRAMES; ++f)
        for (z = 0; z < NZ; ++z)
            for (y = 0; y < NY; ++y)
                for (x = 0; x < NX; ++x) {
                    float* v = &input[3 * ((size_t)f * VOXELS + x + NX * (y + NY * z))];
                    v[0] = (float)sin(0.3 * x + 0.21 * f) * 0.5f;
                    v[1] = (float)cos(0.2 * y - 0.13 * f) * 0.5f;
                    v[2] = 1.0f + 0.3f * (float)sin(0.25 * z + 0.17 * f);
                }
}

/* IEEE binary16 bits to float (normal numbers, zero and subnormals). */
static float half_to_float(uint16_t h) {
    const int exponent = (h >> 10) & 0x1f, mantissa = h & 0x3ff;
    const float sign = (h & 0x8000) ? -1.0f : 1.0f;
    if (exponent == 0) return sign * (float)ldexp(mantissa, -24);
    return sign * (float)ldexp(1024 + mantissa, exponent - 25);
}

static lf_grid test_grid(void) {
    lf_grid g;
    g.dims[0] = NX;
    g.dims[1] = NY;
    g.dims[2] = NZ;
    g.origin[0] = -0.6;
    g.origin[1] = -0.5;
    g.origin[2] = 0.0;
    g.voxel_size = 0.1;
    return g;
}

static const double flowline[6] = {0.0, 0.0, 0.05, 0.0, 0.0, 1.55};

/* The paper's staggered loop (the tests below check its exact frames). */
static lf_bake_options staggered_options(void) {
    lf_bake_options o;
    lf_bake_options_default(&o);
    o.overlap = LF_OVERLAP_AVERAGE;
    o.fill = LF_FILL_NEAREST;
    o.seam_blend = 0;
    o.step = 1.0;
    o.keep_variance = 0;
    o.loop = K;
    o.flowline = flowline;
    o.flowline_count = 2;
    o.blocks = 4;
    o.block_size = 6;
    o.threads = 2;
    return o;
}

static lf_encode_options raw_encoding(void) {
    lf_encode_options e;
    lf_encode_options_default(&e);
    e.codec = LF_CODEC_RAW;
    e.brick = 8;
    e.frames_per_group = 4;
    return e;
}

static void test_versions_and_results(void) {
    uint32_t v = lf_version();
    CHECK(LF_VERSION_GET_MAJOR(v) == LF_VERSION_MAJOR);
    CHECK(LF_VERSION_GET_MINOR(v) == LF_VERSION_MINOR);
    CHECK(LF_VERSION_GET_PATCH(v) == LF_VERSION_PATCH);
    CHECK(strcmp(lf_result_string(LF_OK), "LF_OK") == 0);
    CHECK(strcmp(lf_result_string(LF_ERROR_CANCELLED), "LF_ERROR_CANCELLED") == 0);
    CHECK(strcmp(lf_result_string(LF_ERROR_INTERNAL), "LF_ERROR_INTERNAL") == 0);
    CHECK(strcmp(lf_result_string(-1), "LF_ERROR_UNKNOWN") == 0);
    CHECK(strcmp(lf_result_string(1000), "LF_ERROR_UNKNOWN") == 0);
    CHECK(lf_last_error() != NULL);
}

static void test_wrong_version_and_sizes(void) {
    lf_grid g = test_grid();
    lf_sequence s = (lf_sequence)1; /* must be reset to NULL on failure */
    CHECK_RESULT(lf_sequence_from_memory(LF_MAKE_VERSION(LF_VERSION_MAJOR + 1, 0, 0), &g, 24.0, input,
                                         sizeof input / sizeof input[0], FRAMES, LF_BUFFER_BORROW, &s),
                 LF_ERROR_VERSION_MISMATCH);
    CHECK(s == NULL);
    CHECK(strstr(lf_last_error(), "lf_sequence_from_memory") != NULL);
    CHECK(strstr(lf_last_error(), "version") != NULL);
    CHECK_RESULT(lf_sequence_from_memory(LF_MAKE_VERSION(LF_VERSION_MAJOR, LF_VERSION_MINOR + 1, 0), &g, 24.0, input,
                                         sizeof input / sizeof input[0], FRAMES, LF_BUFFER_BORROW, &s),
                 LF_ERROR_VERSION_MISMATCH);
    /* A success clears the message. */
    CHECK_OK(lf_sequence_from_memory(LF_HEADER_VERSION, &g, 24.0, input, sizeof input / sizeof input[0], FRAMES,
                                     LF_BUFFER_BORROW, &s));
    CHECK(lf_last_error()[0] == '\0');
    {
        lf_bake_options o = staggered_options();
        lf_bake_plan_info info;
        info.size = sizeof info;
        o.size = sizeof o - 4;
        CHECK_RESULT(lf_bake_plan(s, &o, &info), LF_ERROR_STRUCT_SIZE);
        CHECK(strstr(lf_last_error(), "lf_bake_options.size") != NULL);
        o = staggered_options();
        info.size = 3;
        CHECK_RESULT(lf_bake_plan(s, &o, &info), LF_ERROR_STRUCT_SIZE);
        info.size = sizeof info;
        CHECK_OK(lf_bake_plan(s, &o, &info));
        CHECK(info.loop == K);
        CHECK(info.required_frames == 4 + K - 1);
        CHECK(info.block_count == 4);
        /* A caller built against the first release's struct (ending at user_data) gets the paper's
           loop in the fields added since, even where this header's defaults differ. */
        o = staggered_options();
        o.overlap = LF_OVERLAP_SMOOTH;
        o.fill = LF_FILL_BLEND;
        o.keep_variance = 1;
        o.seam_blend = 3; /* past the old size: ignored */
        o.size = (uint32_t)offsetof(lf_bake_options, overlap);
        CHECK_OK(lf_bake_plan(s, &o, &info));
        CHECK(info.required_frames == 4 + K - 1);
        o.size = sizeof o;
        CHECK_OK(lf_bake_plan(s, &o, &info));
        CHECK(info.required_frames == 4 + K - 1 + 3);
        /* The second release's struct (ending at project) gets this header's defaults after it. */
        o.phase = LF_PHASE_FLOW; /* past the old size: ignored */
        o.size = (uint32_t)offsetof(lf_bake_options, phase);
        CHECK_OK(lf_bake_plan(s, &o, &info));
        CHECK(info.start == 0 && info.step == 1.0);
        /* The start searched in the input: the plan says which; a first-release info struct
           (ending at cover_groups) is filled that far. */
        o = staggered_options();
        o.search_start = 1;
        CHECK_OK(lf_bake_plan(s, &o, &info));
        CHECK(info.start >= 0 && info.required_frames <= FRAMES);
        info.size = (uint32_t)offsetof(lf_bake_plan_info, start);
        info.start = -7;
        CHECK_OK(lf_bake_plan(s, &o, &info));
        CHECK(info.start == -7 && info.loop == K);
        info.size = sizeof info;
        o.placement = 2;
        CHECK_RESULT(lf_bake_plan(s, &o, &info), LF_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(lf_last_error(), "lf_bake_options.placement is 2") != NULL);
    }
    CHECK_OK(lf_sequence_release(s));
}

static void test_null_arguments(void) {
    lf_grid g = test_grid();
    lf_sequence s = NULL;
    lf_field f = NULL;
    float out[3];
    const float xyz[3] = {0, 0, 0};
    int32_t n = 0;
    CHECK_RESULT(lf_bake_options_default(NULL), LF_ERROR_NULL_POINTER);
    CHECK_RESULT(lf_encode_options_default(NULL), LF_ERROR_NULL_POINTER);
    CHECK_RESULT(lf_field_options_default(NULL), LF_ERROR_NULL_POINTER);
    CHECK_RESULT(lf_input_options_default(NULL), LF_ERROR_NULL_POINTER);
    CHECK_RESULT(lf_sequence_from_memory(LF_HEADER_VERSION, NULL, 24.0, input, 1, 1, 0, &s), LF_ERROR_NULL_POINTER);
    CHECK_RESULT(lf_sequence_from_memory(LF_HEADER_VERSION, &g, 24.0, NULL, 1, 1, 0, &s), LF_ERROR_NULL_POINTER);
    CHECK_RESULT(lf_sequence_from_memory(LF_HEADER_VERSION, &g, 24.0, input, 1, 1, 0, NULL), LF_ERROR_NULL_POINTER);
    CHECK_RESULT(lf_sequence_open(LF_HEADER_VERSION, NULL, NULL, &s), LF_ERROR_NULL_POINTER);
    CHECK_RESULT(lf_sequence_get_frame_count(NULL, &n), LF_ERROR_NULL_POINTER);
    CHECK(strstr(lf_last_error(), "sequence is NULL") != NULL);
    CHECK_RESULT(lf_bake(NULL, NULL, NULL, &f), LF_ERROR_NULL_POINTER);
    CHECK_RESULT(lf_sample(NULL, 0.0, xyz, out), LF_ERROR_NULL_POINTER);
    CHECK_RESULT(lf_sample_batch(NULL, 0.0, xyz, 1, out), LF_ERROR_NULL_POINTER);
    {
        lf_sampler sampler = (lf_sampler)1; /* a failed create sets *out to NULL */
        CHECK_RESULT(lf_sampler_create(NULL, NULL, &sampler), LF_ERROR_NULL_POINTER);
        CHECK(sampler == NULL);
        CHECK_RESULT(lf_sampler_sample(NULL, 0.0, xyz, out), LF_ERROR_NULL_POINTER);
        CHECK_RESULT(lf_sampler_sample_batch(NULL, 0.0, xyz, 1, out), LF_ERROR_NULL_POINTER);
        CHECK_OK(lf_sampler_release(NULL));
    }
    {
        lf_player player = (lf_player)1; /* a failed create sets *out to NULL */
        CHECK_RESULT(lf_player_create(NULL, &player), LF_ERROR_NULL_POINTER);
        CHECK(player == NULL);
        CHECK_RESULT(lf_player_decode_frame(NULL, 0, out, 3), LF_ERROR_NULL_POINTER);
        CHECK_RESULT(lf_player_decode_frame_half(NULL, 0, NULL, 3), LF_ERROR_NULL_POINTER);
        CHECK_OK(lf_player_release(NULL));
    }
    CHECK_RESULT(lf_field_open(LF_HEADER_VERSION, NULL, NULL, &f), LF_ERROR_NULL_POINTER);
    CHECK_RESULT(lf_field_save(NULL, "x.lfld"), LF_ERROR_NULL_POINTER);
    CHECK_RESULT(lf_field_retain(NULL), LF_ERROR_NULL_POINTER);
    CHECK_OK(lf_field_release(NULL));
    CHECK_OK(lf_sequence_release(NULL));
}

static void test_bad_input(void) {
    lf_grid g = test_grid();
    lf_sequence s = NULL;
    CHECK_RESULT(lf_sequence_from_memory(LF_HEADER_VERSION, &g, 24.0, input, 100, FRAMES, LF_BUFFER_COPY, &s),
                 LF_ERROR_BUFFER_TOO_SMALL);
    CHECK(strstr(lf_last_error(), "float_count is 100") != NULL);
    {
        /* 2^24 frames of 2^40 voxels: 3 * 2^64 floats, which wraps to 0 in size_t unless checked. */
        lf_grid huge = test_grid();
        huge.dims[0] = 1 << 14;
        huge.dims[1] = 1 << 14;
        huge.dims[2] = 1 << 12;
        CHECK_RESULT(lf_sequence_from_memory(LF_HEADER_VERSION, &huge, 24.0, input, 1, 1 << 24, LF_BUFFER_BORROW, &s),
                     LF_ERROR_BUFFER_TOO_SMALL);
        CHECK(s == NULL);
        CHECK(strstr(lf_last_error(), "float_count is 1, 16777216 frames") != NULL);
        CHECK(strstr(lf_last_error(), "need more than") != NULL);
    }
    CHECK_RESULT(lf_sequence_from_memory(LF_HEADER_VERSION, &g, 24.0, input, sizeof input / sizeof input[0], FRAMES, 7,
                                         &s),
                 LF_ERROR_INVALID_ARGUMENT);
    g.voxel_size = -1.0;
    CHECK_RESULT(lf_sequence_from_memory(LF_HEADER_VERSION, &g, 24.0, input, sizeof input / sizeof input[0], FRAMES,
                                         LF_BUFFER_COPY, &s),
                 LF_ERROR_INVALID_ARGUMENT);
    g = test_grid();
    CHECK_RESULT(lf_sequence_from_memory(LF_HEADER_VERSION, &g, 0.0, input, sizeof input / sizeof input[0], FRAMES,
                                         LF_BUFFER_COPY, &s),
                 LF_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(lf_last_error(), "fps") != NULL);
    CHECK_RESULT(lf_sequence_open(LF_HEADER_VERSION, "/nonexistent/frames.npy", NULL, &s), LF_ERROR_IO);
    {
        /* A NaN is refused on copy, naming the frame. */
        float* bad = (float*)malloc(sizeof input);
        memcpy(bad, input, sizeof input);
        bad[3 * VOXELS * 2 + 7] = NAN;
        CHECK_RESULT(lf_sequence_from_memory(LF_HEADER_VERSION, &g, 24.0, bad, sizeof input / sizeof input[0], FRAMES,
                                             LF_BUFFER_COPY, &s),
                     LF_ERROR_INVALID_INPUT);
        CHECK(strstr(lf_last_error(), "frame 2") != NULL);
        free(bad);
    }
    {
        /* Too few frames for the plan: both numbers named. */
        lf_bake_options o = staggered_options();
        lf_sequence few = NULL;
        lf_field f = NULL;
        CHECK_OK(lf_sequence_from_memory(LF_HEADER_VERSION, &g, 24.0, input, sizeof input / sizeof input[0], 5,
                                         LF_BUFFER_BORROW, &few));
        CHECK_RESULT(lf_bake(few, &o, NULL, &f), LF_ERROR_INVALID_INPUT);
        CHECK(strstr(lf_last_error(), "needs 11 input frames") != NULL);
        CHECK(f == NULL);
        o.schedule = 9;
        CHECK_RESULT(lf_bake(few, &o, NULL, &f), LF_ERROR_INVALID_ARGUMENT);
        o = staggered_options();
        o.flowline_count = 0;
        CHECK_RESULT(lf_bake(few, &o, NULL, &f), LF_ERROR_INVALID_ARGUMENT);
        CHECK_OK(lf_sequence_release(few));
    }
}

typedef struct {
    int32_t calls;
    int32_t cancel_at;
} progress_state;

static int32_t LF_CALL on_progress(void* user, int32_t done, int32_t total) {
    progress_state* p = (progress_state*)user;
    ++p->calls;
    (void)total;
    return p->cancel_at > 0 && done >= p->cancel_at;
}

static int32_t LF_CALL load_from_input(void* user, int32_t index, float* out, uint64_t count) {
    (void)user;
    if (index == 13) return 42; /* a frame the engine fails to load */
    memcpy(out, &input[(size_t)index * VOXELS * 3], count * sizeof(float));
    return 0;
}

/* What lf_field_open checks, and when (loopfield.h): a byte flipped in a unit's payload opens
   with verify 0 and fails at that unit's first decode; with verify 1 the open fails, naming the
   unit. A first-release lf_field_options (16 bytes, ending before verify) is still accepted. And
   a file read at open (map 0, the default) stays usable when it is emptied afterwards. */
static void test_verify_at_open(const char* tmp, lf_field f) {
    const void* image = NULL;
    uint64_t n = 0;
    unsigned char* bytes;
    char flipped[1024], intact[1024];
    lf_field g = NULL;
    lf_field_options fo;
    lf_sampler sampler = NULL;
    FILE* file;
    float* frame = (float*)malloc(sizeof(float) * VOXELS * 3);
    int k, failed_decodes = 0;

    CHECK_OK(lf_field_get_asset(f, &image, &n));
    bytes = (unsigned char*)malloc((size_t)n);
    CHECK(bytes != NULL && frame != NULL && n > 64);
    if (!bytes || !frame || n <= 64) {
        free(bytes);
        free(frame);
        return;
    }
    memcpy(bytes, image, (size_t)n);
    bytes[n / 2] ^= 0x5a; /* mid-file: inside a unit's payload */
    snprintf(flipped, sizeof flipped, "%s/capi_c_test_flipped.lfld", tmp);
    snprintf(intact, sizeof intact, "%s/capi_c_test_intact.lfld", tmp);
    file = fopen(flipped, "wb");
    CHECK(file != NULL);
    if (file) {
        CHECK(fwrite(bytes, 1, (size_t)n, file) == (size_t)n);
        fclose(file);
    }
    CHECK_OK(lf_field_save(f, intact));

    /* Defaults: verify 0, map 0. */
    CHECK_OK(lf_field_options_default(&fo));
    CHECK(fo.size == sizeof fo && fo.verify == 0 && fo.map == 0);

    /* verify 0: opens; the corrupt unit fails its first decode, naming the unit. */
    CHECK_OK(lf_field_open(LF_HEADER_VERSION, flipped, NULL, &g));
    for (k = 0; g && k < K; ++k) {
        lf_result r = lf_field_decode_frame(g, k, frame, VOXELS * 3);
        if (r != LF_OK) {
            CHECK(r == LF_ERROR_INVALID_ASSET);
            CHECK(strstr(lf_last_error(), "checksum mismatch") != NULL);
            CHECK(strstr(lf_last_error(), "unit ") != NULL);
            ++failed_decodes;
        }
    }
    CHECK(failed_decodes > 0);
    CHECK_OK(lf_field_release(g));
    g = NULL;

    /* verify 1: the open fails, naming the file and the unit; mapped or read alike, from memory too. */
    fo.verify = 1;
    g = (lf_field)1;
    CHECK_RESULT(lf_field_open(LF_HEADER_VERSION, flipped, &fo, &g), LF_ERROR_INVALID_ASSET);
    CHECK(g == NULL);
    CHECK(strstr(lf_last_error(), "lf_field_open") != NULL);
    CHECK(strstr(lf_last_error(), flipped) != NULL);
    CHECK(strstr(lf_last_error(), "unit ") != NULL && strstr(lf_last_error(), "checksum mismatch") != NULL);
    fo.map = 1;
    CHECK_RESULT(lf_field_open(LF_HEADER_VERSION, flipped, &fo, &g), LF_ERROR_INVALID_ASSET);
    CHECK_RESULT(lf_field_open_memory(LF_HEADER_VERSION, bytes, n, LF_BUFFER_COPY, &fo, &g), LF_ERROR_INVALID_ASSET);
    CHECK(g == NULL);
    /* An intact asset passes verify, mapped and read. */
    CHECK_OK(lf_field_open(LF_HEADER_VERSION, intact, &fo, &g));
    CHECK_OK(lf_field_release(g));
    fo.map = 0;
    CHECK_OK(lf_field_open(LF_HEADER_VERSION, intact, &fo, &g));
    CHECK_OK(lf_field_release(g));
    g = NULL;

    /* The first release's struct: 16 bytes; verify and map past its end are not read. */
    fo.size = (uint32_t)offsetof(lf_field_options, verify);
    CHECK(fo.size == 16);
    fo.verify = 1;
    CHECK_OK(lf_field_open(LF_HEADER_VERSION, flipped, &fo, &g));
    CHECK_OK(lf_sampler_create(g, &fo, &sampler));
    CHECK_OK(lf_sampler_release(sampler));
    CHECK_OK(lf_field_release(g));
    g = NULL;
    fo.size = (uint32_t)offsetof(lf_field_options, verify) + 4; /* no release had this size */
    CHECK_RESULT(lf_field_open(LF_HEADER_VERSION, intact, &fo, &g), LF_ERROR_STRUCT_SIZE);
    CHECK(strstr(lf_last_error(), "lf_field_options.size is 20") != NULL);

    /* Read at open (the default): emptying the file afterwards changes nothing the field reads. */
    CHECK_OK(lf_field_open(LF_HEADER_VERSION, intact, NULL, &g));
    file = fopen(intact, "wb"); /* truncated to 0 bytes under the open field */
    CHECK(file != NULL);
    if (file) fclose(file);
    for (k = 0; g && k < K; ++k) CHECK_OK(lf_field_decode_frame(g, k, frame, VOXELS * 3));
    CHECK_OK(lf_field_release(g));

    remove(flipped);
    remove(intact);
    free(bytes);
    free(frame);
}

static void test_bake_sample_and_assets(const char* tmp) {
    lf_grid g = test_grid();
    lf_sequence s = NULL, looped = NULL, decoded = NULL, from_callback = NULL;
    lf_field f = NULL, f2 = NULL, f3 = NULL, from_callback_field = NULL;
    lf_bake_options o = staggered_options();
    lf_encode_options e = raw_encoding();
    progress_state progress = {0, 0};
    lf_field_info info;
    char path[1024];
    float* frame = (float*)malloc(sizeof(float) * VOXELS * 3);
    float* frame2 = (float*)malloc(sizeof(float) * VOXELS * 3);
    uint16_t* half = (uint16_t*)malloc(sizeof(uint16_t) * VOXELS * 3);

    CHECK_OK(lf_sequence_from_memory(LF_HEADER_VERSION, &g, 30.0, input, sizeof input / sizeof input[0], FRAMES,
                                     LF_BUFFER_BORROW, &s));
    o.progress = on_progress;
    o.user_data = &progress;
    CHECK_OK(lf_bake(s, &o, &e, &f));
    CHECK(progress.calls == K);

    /* Cancelling stops the bake with no field. */
    progress.calls = 0;
    progress.cancel_at = 3;
    CHECK_RESULT(lf_bake(s, &o, &e, &f2), LF_ERROR_CANCELLED);
    CHECK(f2 == NULL);
    CHECK(progress.calls == 3);
    /* A stop asked for by the last frame's callback still cancels, with no field or sequence. */
    progress.calls = 0;
    progress.cancel_at = K;
    CHECK_RESULT(lf_bake(s, &o, &e, &f2), LF_ERROR_CANCELLED);
    CHECK(f2 == NULL && progress.calls == K);
    progress.calls = 0;
    CHECK_RESULT(lf_bake_to_sequence(s, &o, &looped), LF_ERROR_CANCELLED);
    CHECK(looped == NULL && progress.calls == K);
    o.progress = NULL;

    info.size = sizeof info;
    CHECK_OK(lf_field_get_info(f, &info));
    CHECK(info.frame_count == K);
    CHECK(info.fps == 30.0);
    CHECK(info.grid.dims[0] == NX && info.grid.dims[1] == NY && info.grid.dims[2] == NZ);
    CHECK(info.grid.voxel_size == 0.1);
    CHECK(info.bounds_min[0] == -0.6 && fabs(info.bounds_max[2] - 1.6) < 1e-12);
    CHECK(info.codec == LF_CODEC_RAW);
    CHECK(info.max_rel_error == 0.0);
    CHECK(info.dense_bytes == (uint64_t)K * VOXELS * 12);
    CHECK(info.border == LF_BORDER_CLAMP);
    {
        const char* json = NULL;
        CHECK_OK(lf_field_get_provenance(f, &json));
        CHECK(json && strstr(json, "\"staggered\"") != NULL);
    }

    /* Raw codec: the decoded field is the dense bake exactly. */
    CHECK_OK(lf_bake_to_sequence(s, &o, &looped));
    {
        int32_t k, n = 0;
        CHECK_OK(lf_sequence_get_frame_count(looped, &n));
        CHECK(n == K);
        for (k = 0; k < K; ++k) {
            CHECK_OK(lf_field_decode_frame(f, k, frame, (uint64_t)VOXELS * 3));
            CHECK_OK(lf_sequence_read_frame(looped, k, frame2, (uint64_t)VOXELS * 3));
            CHECK(memcmp(frame, frame2, sizeof(float) * VOXELS * 3) == 0);
        }
    }
    CHECK_RESULT(lf_field_decode_frame(f, K, frame, (uint64_t)VOXELS * 3), LF_ERROR_OUT_OF_RANGE);
    CHECK_RESULT(lf_field_decode_frame(f, -1, frame, (uint64_t)VOXELS * 3), LF_ERROR_OUT_OF_RANGE);
    CHECK_RESULT(lf_field_decode_frame(f, 0, frame, (uint64_t)VOXELS * 3 - 1), LF_ERROR_BUFFER_TOO_SMALL);
    CHECK_OK(lf_field_decode_frame_half(f, 1, half, (uint64_t)VOXELS * 3));
    CHECK_RESULT(lf_field_decode_frame_half(f, 1, half, 2), LF_ERROR_BUFFER_TOO_SMALL);
    CHECK_OK(lf_field_decode_frame(f, 1, frame, (uint64_t)VOXELS * 3));
    {
        int i, bad = 0;
        for (i = 0; i < VOXELS * 3; ++i)
            if (fabsf(half_to_float(half[i]) - frame[i]) > 1e-3f * (1.0f + fabsf(frame[i]))) ++bad;
        CHECK(bad == 0);
    }

    /* Sampling: at a voxel centre and integer t, the frame's value; periodic in K; batch == single. */
    {
        const int x = 3, y = 4, z = 5;
        const float p[3] = {(float)(-0.6 + (x + 0.5) * 0.1), (float)(-0.5 + (y + 0.5) * 0.1), (float)((z + 0.5) * 0.1)};
        float v[3], w[3], batch[6], points[6];
        CHECK_OK(lf_field_decode_frame(f, 2, frame, (uint64_t)VOXELS * 3));
        CHECK_OK(lf_sample(f, 2.0, p, v));
        CHECK(fabs(v[0] - frame[3 * (x + NX * (y + NY * z))]) < 1e-5);
        CHECK(fabs(v[2] - frame[3 * (x + NX * (y + NY * z)) + 2]) < 1e-5);
        CHECK_OK(lf_sample(f, 2.0 + 3 * K, p, w));
        CHECK(memcmp(v, w, sizeof v) == 0);
        CHECK_OK(lf_sample(f, 2.0 - K, p, w));
        CHECK(memcmp(v, w, sizeof v) == 0);
        memcpy(points, p, sizeof p);
        memcpy(points + 3, p, sizeof p);
        points[3] += 0.037f;
        CHECK_OK(lf_sample_batch(f, 2.0, points, 2, batch));
        CHECK(memcmp(batch, v, sizeof v) == 0);
        CHECK_OK(lf_sample(f, 2.0, points + 3, w));
        CHECK(memcmp(batch + 3, w, sizeof w) == 0);
        CHECK_OK(lf_sample_batch(f, 2.0, NULL, 0, NULL));
        CHECK_RESULT(lf_sample_batch(f, 2.0, NULL, 1, batch), LF_ERROR_NULL_POINTER);
        CHECK_RESULT(lf_sample(f, NAN, p, v), LF_ERROR_INVALID_ARGUMENT);
        CHECK_RESULT(lf_sample(f, INFINITY, p, v), LF_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(lf_last_error(), "t is inf") != NULL);
        /* A non-finite point is the caller's argument, named by its index; the batch gives NaN for it. */
        {
            float bad[3];
            memcpy(bad, p, sizeof bad);
            bad[1] = NAN;
            CHECK_RESULT(lf_sample(f, 2.0, bad, w), LF_ERROR_INVALID_ARGUMENT);
            CHECK(strstr(lf_last_error(), "lf_sample: xyz[1] is nan") != NULL);
            bad[1] = p[1];
            bad[2] = -INFINITY;
            CHECK_RESULT(lf_sample(f, 2.0, bad, w), LF_ERROR_INVALID_ARGUMENT);
            CHECK(strstr(lf_last_error(), "xyz[2] is -inf") != NULL);
            points[4] = INFINITY;
            CHECK_OK(lf_sample_batch(f, 2.0, points, 2, batch));
            CHECK(memcmp(batch, v, sizeof v) == 0);
            CHECK(isnan(batch[3]) && isnan(batch[4]) && isnan(batch[5]));
        }
        /* A sampler of the caller's own: its options, its checks, the field's values. */
        {
            lf_sampler sampler = NULL;
            lf_field_options zero_border;
            const float outside[3] = {100.0f, 100.0f, 100.0f};
            float u[3];
            CHECK_OK(lf_field_options_default(&zero_border));
            zero_border.border = LF_BORDER_ZERO;
            CHECK_OK(lf_sampler_create(f, &zero_border, &sampler));
            CHECK_OK(lf_sampler_sample(sampler, 2.0, p, u));
            CHECK(memcmp(u, v, sizeof v) == 0);
            CHECK_OK(lf_sampler_sample(sampler, 2.0, outside, u));
            CHECK(u[0] == 0.0f && u[1] == 0.0f && u[2] == 0.0f);
            CHECK_RESULT(lf_sampler_sample(sampler, NAN, p, u), LF_ERROR_INVALID_ARGUMENT);
            CHECK(strstr(lf_last_error(), "lf_sampler_sample: t is nan") != NULL);
            CHECK_RESULT(lf_sampler_sample_batch(sampler, 2.0, NULL, 1, batch), LF_ERROR_NULL_POINTER);
            CHECK_OK(lf_sampler_release(sampler));
            zero_border.border = 7;
            CHECK_RESULT(lf_sampler_create(f, &zero_border, &sampler), LF_ERROR_INVALID_ARGUMENT);
            CHECK(sampler == NULL);
        }
    }

    /* Save, open from a path and from memory (copied and borrowed): the same asset bytes. */
    snprintf(path, sizeof path, "%s/capi_c_test.lfld", tmp);
    CHECK_OK(lf_field_save(f, path));
    test_verify_at_open(tmp, f);
    CHECK_OK(lf_field_open(LF_HEADER_VERSION, path, NULL, &f2));
    {
        const void *a = NULL, *b = NULL;
        uint64_t na = 0, nb = 0;
        lf_field_options fo;
        CHECK_OK(lf_field_get_asset(f, &a, &na));
        CHECK_OK(lf_field_get_asset(f2, &b, &nb));
        CHECK(na == nb && na > 0 && memcmp(a, b, (size_t)na) == 0);
        lf_field_options_default(&fo);
        fo.border = LF_BORDER_ZERO;
        CHECK_OK(lf_field_open_memory(LF_HEADER_VERSION, a, na, LF_BUFFER_BORROW, &fo, &f3));
        info.size = sizeof info;
        CHECK_OK(lf_field_get_info(f3, &info));
        CHECK(info.border == LF_BORDER_ZERO);
        {
            const float far_away[3] = {100.f, 100.f, 100.f};
            float v[3] = {1, 1, 1};
            CHECK_OK(lf_sample(f3, 0.5, far_away, v));
            CHECK(v[0] == 0.f && v[1] == 0.f && v[2] == 0.f);
            CHECK_OK(lf_sample(f2, 0.5, far_away, v));
            CHECK(v[2] != 0.f); /* clamped */
        }
        CHECK_OK(lf_field_release(f3));
        f3 = NULL;
        /* Truncated images and garbage are refused. */
        CHECK_RESULT(lf_field_open_memory(LF_HEADER_VERSION, a, na / 2, LF_BUFFER_COPY, NULL, &f3),
                     LF_ERROR_INVALID_ASSET);
        CHECK(f3 == NULL);
        CHECK_RESULT(lf_field_open_memory(LF_HEADER_VERSION, input, 4096, LF_BUFFER_COPY, NULL, &f3),
                     LF_ERROR_INVALID_ASSET);
        CHECK_RESULT(lf_field_open_memory(LF_HEADER_VERSION, (const char*)a + 1, na - 1, LF_BUFFER_BORROW, NULL, &f3),
                     LF_ERROR_INVALID_ARGUMENT);
        fo.size = 0;
        CHECK_RESULT(lf_field_open_memory(LF_HEADER_VERSION, a, na, LF_BUFFER_COPY, &fo, &f3), LF_ERROR_STRUCT_SIZE);
        fo = (lf_field_options){0};
        lf_field_options_default(&fo);
        fo.border = 5;
        CHECK_RESULT(lf_field_open_memory(LF_HEADER_VERSION, a, na, LF_BUFFER_COPY, &fo, &f3),
                     LF_ERROR_INVALID_ARGUMENT);
    }
    CHECK_RESULT(lf_field_open(LF_HEADER_VERSION, "/nonexistent/x.lfld", NULL, &f3), LF_ERROR_IO);
    CHECK(strstr(lf_last_error(), "/nonexistent/x.lfld") != NULL);
    CHECK(strstr(lf_last_error(), "No such file or directory") != NULL); /* the system's reason is kept */
    CHECK(f3 == NULL);
    {
        /* A file that opens but holds no asset is the asset's fault, not I/O. */
        FILE* garbage;
        snprintf(path, sizeof path, "%s/capi_c_test_garbage.lfld", tmp);
        garbage = fopen(path, "wb");
        CHECK(garbage != NULL);
        if (garbage) {
            fwrite(input, sizeof(float), 1024, garbage);
            fclose(garbage);
        }
        CHECK_RESULT(lf_field_open(LF_HEADER_VERSION, path, NULL, &f3), LF_ERROR_INVALID_ASSET);
        CHECK(strstr(lf_last_error(), path) != NULL);
        CHECK(f3 == NULL);
        /* A path through a regular file fails to open: I/O, with the system's reason. */
        strncat(path, "/inside.lfld", sizeof path - strlen(path) - 1);
        CHECK_RESULT(lf_field_open(LF_HEADER_VERSION, path, NULL, &f3), LF_ERROR_IO);
        CHECK(strstr(lf_last_error(), "Not a directory") != NULL);
        snprintf(path, sizeof path, "%s/capi_c_test_garbage.lfld", tmp);
        remove(path);
    }
    CHECK_RESULT(lf_field_save(f, "/nonexistent/dir/x.lfld"), LF_ERROR_IO);

    /* Retain / release: the field lives until the last release. */
    CHECK_OK(lf_field_retain(f2));
    CHECK_OK(lf_field_release(f2));
    info.size = sizeof info;
    CHECK_OK(lf_field_get_info(f2, &info));
    CHECK_OK(lf_field_release(f2));

    /* Metrics: the field's decoded frames against the input it read. */
    CHECK_OK(lf_sequence_from_field(f, &decoded));
    {
        lf_metrics m, dense;
        m.size = sizeof m;
        dense.size = sizeof dense;
        CHECK_OK(lf_measure_loop(decoded, s, 0, 4 + K - 1, 1, &m));
        CHECK_OK(lf_measure_loop(looped, s, 0, 4 + K - 1, 1, &dense));
        CHECK(m.seam_ratio > 0 && m.seam_ratio == dense.seam_ratio); /* raw codec: the same frames */
        CHECK(m.energy_retention > 0.5 && m.energy_retention < 1.5);
        CHECK(m.seam_excess > 0 && m.step_prominence > 0 && m.detail > 0 && m.high_k > 0);
        CHECK(m.input_step_rms_max >= m.input_step_rms_median && m.seam_excess == dense.seam_excess);
        CHECK(m.divergence_interior_ratio > 0 && m.divergence_faces_ratio > 0);
        CHECK(m.divergence_faces_ratio == dense.divergence_faces_ratio);
        {   /* the struct as it shipped second, up to input_step_rms_max: filled up to there */
            lf_metrics second;
            memset(&second, 0xab, sizeof second);
            second.size = (uint32_t)offsetof(lf_metrics, divergence_interior_ratio);
            CHECK_OK(lf_measure_loop(decoded, s, 0, 4 + K - 1, 1, &second));
            CHECK(second.input_step_rms_max == m.input_step_rms_max);
            CHECK(memcmp(&second.divergence_interior_ratio, "\xab\xab\xab\xab\xab\xab\xab\xab", 8) == 0);
        }
        CHECK_RESULT(lf_measure_loop(decoded, s, 0, 99, 1, &m), LF_ERROR_INVALID_ARGUMENT);
        m.size = 1;
        CHECK_RESULT(lf_measure_loop(decoded, s, 0, 0, 1, &m), LF_ERROR_STRUCT_SIZE);
        m.size = (uint32_t)offsetof(lf_metrics, seam_excess) + 8;
        CHECK_RESULT(lf_measure_loop(decoded, s, 0, 0, 1, &m), LF_ERROR_STRUCT_SIZE);
    }
    /* A caller built against the struct as first shipped: its fields are filled, nothing past them. */
    {
        struct {
            struct {
                uint32_t size;
                double seam_ratio;
                int32_t worst_step;
                double voxel_peak_ratio, energy_retention, fluctuation_retention, fluctuation_retention_worst,
                    divergence_ratio, input_step_rms_median;
            } m;
            unsigned char guard[64];
        } old;
        lf_metrics now;
        size_t i;
        int guard_intact = 1;
        CHECK(sizeof old.m == offsetof(lf_metrics, seam_excess));
        memset(&old, 0xab, sizeof old);
        old.m.size = (uint32_t)sizeof old.m;
        now.size = sizeof now;
        CHECK_OK(lf_measure_loop(decoded, s, 0, 4 + K - 1, 1, (lf_metrics*)(void*)&old));
        CHECK_OK(lf_measure_loop(decoded, s, 0, 4 + K - 1, 1, &now));
        CHECK(old.m.size == sizeof old.m && old.m.seam_ratio == now.seam_ratio && old.m.worst_step == now.worst_step);
        CHECK(old.m.divergence_ratio == now.divergence_ratio && old.m.input_step_rms_median == now.input_step_rms_median);
        for (i = 0; i < sizeof old.guard; ++i) guard_intact &= old.guard[i] == 0xab;
        CHECK(guard_intact);
    }

    /* Frames from a callback: the same bake; a failing callback is reported as such. */
    CHECK_OK(lf_sequence_from_callback(LF_HEADER_VERSION, &g, 30.0, FRAMES, load_from_input, NULL, &from_callback));
    CHECK_OK(lf_bake(from_callback, &o, &e, &from_callback_field));
    {
        const void *a = NULL, *b = NULL;
        uint64_t na = 0, nb = 0;
        CHECK_OK(lf_field_get_asset(f, &a, &na));
        CHECK_OK(lf_field_get_asset(from_callback_field, &b, &nb));
        CHECK(na == nb && memcmp(a, b, (size_t)na) == 0);
        CHECK_RESULT(lf_sequence_read_frame(from_callback, 13, frame, (uint64_t)VOXELS * 3), LF_ERROR_CALLBACK);
        CHECK(strstr(lf_last_error(), "returned 42 for frame 13") != NULL);
        CHECK_RESULT(lf_sequence_read_frame(from_callback, 14, frame, (uint64_t)VOXELS * 3), LF_ERROR_OUT_OF_RANGE);
    }

    /* Sequences save as .npy and read back bit-exact. */
    {
        lf_sequence back = NULL;
        int32_t n = 0;
        snprintf(path, sizeof path, "%s/capi_c_test_loop.npy", tmp);
        CHECK_OK(lf_sequence_save(looped, path));
        CHECK_OK(lf_sequence_open(LF_HEADER_VERSION, path, NULL, &back));
        CHECK_OK(lf_sequence_get_frame_count(back, &n));
        CHECK(n == K);
        CHECK_OK(lf_sequence_read_frame(back, K - 1, frame, (uint64_t)VOXELS * 3));
        CHECK_OK(lf_sequence_read_frame(looped, K - 1, frame2, (uint64_t)VOXELS * 3));
        CHECK(memcmp(frame, frame2, sizeof(float) * VOXELS * 3) == 0);
        CHECK_OK(lf_sequence_release(back));
    }

    /* lf_encode of the dense loop gives the bake's field except for provenance; same frames. */
    {
        lf_field encoded = NULL;
        CHECK_OK(lf_encode(looped, &e, &encoded));
        CHECK_OK(lf_field_decode_frame(encoded, 5, frame, (uint64_t)VOXELS * 3));
        CHECK_OK(lf_field_decode_frame(f, 5, frame2, (uint64_t)VOXELS * 3));
        CHECK(memcmp(frame, frame2, sizeof(float) * VOXELS * 3) == 0);
        e.tolerance = 2.0;
        e.codec = LF_CODEC_PRED;
        CHECK_RESULT(lf_encode(looped, &e, &f3), LF_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(lf_last_error(), "tolerance") != NULL);
        CHECK_OK(lf_field_release(encoded));
    }

    /* A player gives lf_field_decode_frame's frames, in order and out of it, and keeps its field alive. */
    {
        lf_field pred = NULL;
        lf_player player = NULL;
        lf_encode_options pe = raw_encoding();
        int32_t i;
        pe.codec = LF_CODEC_PRED;
        pe.tolerance = 0.01;
        CHECK_OK(lf_encode(looped, &pe, &pred));
        CHECK_OK(lf_player_create(pred, &player));
        for (i = 0; player && i < 3 * K; ++i) {
            const int32_t k = i < 2 * K ? i % K : (7 * i) % K; /* twice round the loop, then jumps */
            CHECK_OK(lf_player_decode_frame(player, k, frame, (uint64_t)VOXELS * 3));
            CHECK_OK(lf_field_decode_frame(pred, k, frame2, (uint64_t)VOXELS * 3));
            CHECK(memcmp(frame, frame2, sizeof(float) * VOXELS * 3) == 0);
        }
        CHECK_OK(lf_field_decode_frame(pred, 3, frame2, (uint64_t)VOXELS * 3));
        CHECK_OK(lf_field_release(pred));
        CHECK_OK(lf_player_decode_frame(player, 3, frame, (uint64_t)VOXELS * 3));
        CHECK(memcmp(frame, frame2, sizeof(float) * VOXELS * 3) == 0);
        CHECK_OK(lf_player_decode_frame_half(player, 1, half, (uint64_t)VOXELS * 3));
        CHECK_RESULT(lf_player_decode_frame(player, K, frame, (uint64_t)VOXELS * 3), LF_ERROR_OUT_OF_RANGE);
        CHECK_RESULT(lf_player_decode_frame(player, 0, frame, (uint64_t)VOXELS * 3 - 1), LF_ERROR_BUFFER_TOO_SMALL);
        CHECK_RESULT(lf_player_decode_frame_half(player, 0, half, 2), LF_ERROR_BUFFER_TOO_SMALL);
        CHECK_RESULT(lf_player_decode_frame(player, 0, NULL, (uint64_t)VOXELS * 3), LF_ERROR_NULL_POINTER);
        CHECK_OK(lf_player_release(player));
    }

    CHECK_OK(lf_field_release(from_callback_field));
    CHECK_OK(lf_sequence_release(from_callback));
    CHECK_OK(lf_sequence_release(decoded));
    CHECK_OK(lf_sequence_release(looped));
    CHECK_OK(lf_field_release(f));
    CHECK_OK(lf_sequence_release(s));
    free(frame);
    free(frame2);
    free(half);
}

#if !defined(_WIN32)
/* Concurrent sampling: 4 threads sample one field at 5 times each, in different orders,
 * and must get exactly the single-threaded results. */
enum { POINTS = 5000, TIMES = 5, THREADS = 4 };
static const double sample_times[TIMES] = {0.0, 1.25, 3.5, 6.75, -2.5};
static float points[POINTS * 3];
static float reference[TIMES][POINTS * 3];

typedef struct {
    lf_field field;
    int index;
    int mismatches;
    int errors;
} sampler_thread;

static void* sample_concurrently(void* arg) {
    sampler_thread* st = (sampler_thread*)arg;
    float* out = (float*)malloc(sizeof(float) * POINTS * 3);
    int round, i;
    for (round = 0; round < 3 * TIMES; ++round) {
        const int k = (round + st->index) % TIMES;
        if (lf_sample_batch(st->field, sample_times[k], points, POINTS, out) != LF_OK) ++st->errors;
        if (memcmp(out, reference[k], sizeof(float) * POINTS * 3) != 0) ++st->mismatches;
    }
    for (i = 0; i < POINTS; i += 97) {
        float v[3];
        if (lf_sample(st->field, sample_times[2], &points[3 * i], v) != LF_OK) ++st->errors;
        if (memcmp(v, &reference[2][3 * i], sizeof v) != 0) ++st->mismatches;
    }
    /* The same through a sampler of this thread's own (no lock): the same values. */
    {
        lf_sampler sampler = NULL;
        if (lf_sampler_create(st->field, NULL, &sampler) != LF_OK) ++st->errors;
        for (round = 0; sampler && round < 2 * TIMES; ++round) {
            const int k = (round + st->index) % TIMES;
            if (lf_sampler_sample_batch(sampler, sample_times[k], points, POINTS, out) != LF_OK) ++st->errors;
            if (memcmp(out, reference[k], sizeof(float) * POINTS * 3) != 0) ++st->mismatches;
        }
        for (i = 0; sampler && i < POINTS; i += 89) {
            float v[3];
            if (lf_sampler_sample(sampler, sample_times[3], &points[3 * i], v) != LF_OK) ++st->errors;
            if (memcmp(v, &reference[3][3 * i], sizeof v) != 0) ++st->mismatches;
        }
        if (lf_sampler_release(sampler) != LF_OK) ++st->errors;
    }
    free(out);
    return NULL;
}

static void test_concurrent_sampling(void) {
    lf_grid g = test_grid();
    lf_sequence s = NULL;
    lf_field f = NULL;
    lf_bake_options o = staggered_options();
    lf_encode_options e;
    sampler_thread st[THREADS];
    pthread_t threads[THREADS];
    uint32_t rng = 12345u;
    int i, k;
    lf_encode_options_default(&e);
    e.brick = 4; /* many small units: threads decode different ones at once */
    CHECK_OK(lf_sequence_from_memory(LF_HEADER_VERSION, &g, 24.0, input, sizeof input / sizeof input[0], FRAMES,
                                     LF_BUFFER_BORROW, &s));
    CHECK_OK(lf_bake(s, &o, &e, &f));
    if (!f) return;
    for (i = 0; i < POINTS * 3; ++i) {
        const double lo[3] = {-0.6, -0.5, 0.0}, size[3] = {NX * 0.1, NY * 0.1, NZ * 0.1};
        rng = rng * 1664525u + 1013904223u;
        points[i] = (float)(lo[i % 3] + size[i % 3] * ((rng >> 8) / 16777216.0));
    }
    for (k = 0; k < TIMES; ++k) CHECK_OK(lf_sample_batch(f, sample_times[k], points, POINTS, reference[k]));
    for (i = 0; i < THREADS; ++i) {
        st[i].field = f;
        st[i].index = i;
        st[i].mismatches = st[i].errors = 0;
        CHECK(pthread_create(&threads[i], NULL, sample_concurrently, &st[i]) == 0);
    }
    for (i = 0; i < THREADS; ++i) {
        pthread_join(threads[i], NULL);
        CHECK(st[i].errors == 0);
        CHECK(st[i].mismatches == 0);
    }
    CHECK_OK(lf_field_release(f));
    CHECK_OK(lf_sequence_release(s));
}
#endif

int main(int argc, char** argv) {
    const char* tmp = argc > 1 ? argv[1] : ".";
    make_input();
    test_versions_and_results();
    test_wrong_version_and_sizes();
    test_null_arguments();
    test_bad_input();
    test_bake_sample_and_assets(tmp);
#if !defined(_WIN32)
    test_concurrent_sampling();
#endif
    if (failures) {
        fprintf(stderr, "%d checks failed\n", failures);
        return 1;
    }
    printf("all C ABI checks passed\n");
    return 0;
}
