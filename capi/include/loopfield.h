/* loopfield — the C ABI for game engines and FFIs (C99).
 *
 * loopfield bakes a finite sequence of 3D velocity frames into a field that loops
 * seamlessly with period K frames, stores it compressed, and samples
 * velocity(t, x) at any time t (in frames, taken modulo K) and world point x.
 *
 * Conventions of this header:
 *  - Every function returns an lf_result (LF_OK = 0) except lf_version,
 *    lf_result_string and lf_last_error. lf_last_error() is this thread's message
 *    for its most recent call: empty after a success, the detail after a failure.
 *    No C++ exception ever crosses this boundary.
 *  - Objects are opaque handles with a create/open call and lf_*_release. Calls
 *    that create an object from nothing take LF_HEADER_VERSION, so a library of
 *    another major version (or an older minor one) refuses to run.
 *  - Options structs begin with `size`: fill them with lf_*_default() (which sets
 *    size = sizeof), then change fields. Fields past a caller's size keep their
 *    defaults, so a struct can grow without breaking older callers.
 *  - Only fixed-width types; flags are int32_t (0 = false, anything else = true).
 *  - Memory: arrays are caller-owned; sizes are counted in elements, not bytes,
 *    unless named `bytes`. Strings are UTF-8, NUL-terminated.
 *  - Thread safety is stated per function. In short: an lf_field is immutable and
 *    every call on it may run from any number of threads at once; an lf_sequence is
 *    internally locked; lf_last_error is per thread.
 *  - Grid convention: voxel (i, j, k) has its centre at
 *    origin + (i + 1/2, j + 1/2, k + 1/2) * voxel_size; frames are 3 floats
 *    (vx, vy, vz) per voxel, x fastest: voxel index = x + nx * (y + ny * z).
 */
#ifndef LOOPFIELD_H
#define LOOPFIELD_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32)
#  if defined(LOOPFIELD_CAPI_BUILD)
#    define LF_API __declspec(dllexport)
#  else
#    define LF_API __declspec(dllimport)
#  endif
#  define LF_CALL __cdecl
#else
#  define LF_API __attribute__((visibility("default")))
#  define LF_CALL
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------- versions */

#define LF_VERSION_MAJOR 0
#define LF_VERSION_MINOR 1
#define LF_VERSION_PATCH 0
#define LF_MAKE_VERSION(major, minor, patch) \
    ((((uint32_t)(major)) << 22) | (((uint32_t)(minor)) << 12) | ((uint32_t)(patch)))
#define LF_VERSION_GET_MAJOR(v) (((uint32_t)(v)) >> 22)
#define LF_VERSION_GET_MINOR(v) ((((uint32_t)(v)) >> 12) & 0x3ffu)
#define LF_VERSION_GET_PATCH(v) (((uint32_t)(v)) & 0xfffu)
/* The version of this header; pass it to the calls that take `header_version`. */
#define LF_HEADER_VERSION LF_MAKE_VERSION(LF_VERSION_MAJOR, LF_VERSION_MINOR, LF_VERSION_PATCH)

/* The library's version, LF_MAKE_VERSION-encoded. Thread-safe. */
LF_API uint32_t LF_CALL lf_version(void);

/* ----------------------------------------------------------------- results */

/* Values are fixed once assigned. */
typedef enum lf_result {
    LF_OK = 0,
    LF_ERROR_NULL_POINTER = 1,      /* a required handle or pointer is NULL */
    LF_ERROR_INVALID_ARGUMENT = 2,  /* a value is out of its domain (the message names it) */
    LF_ERROR_STRUCT_SIZE = 3,       /* an options/info struct's `size` is not one this library knows */
    LF_ERROR_VERSION_MISMATCH = 4,  /* header_version is of another major version, or newer */
    LF_ERROR_BUFFER_TOO_SMALL = 5,  /* a caller array holds fewer elements than needed */
    LF_ERROR_OUT_OF_RANGE = 6,      /* a frame index outside [0, count) */
    LF_ERROR_IO = 7,                /* a file could not be read or written */
    LF_ERROR_INVALID_ASSET = 8,     /* an .lfld image is truncated, corrupt or of another format */
    LF_ERROR_INVALID_INPUT = 9,     /* input frames are malformed (size, NaN, Inf, file format) */
    LF_ERROR_CANCELLED = 10,        /* the progress callback asked to stop */
    LF_ERROR_CALLBACK = 11,         /* a caller's callback reported a failure */
    LF_ERROR_OUT_OF_MEMORY = 12,
    LF_ERROR_INTERNAL = 13          /* a bug: please report the message */
} lf_result;

/* "LF_OK", "LF_ERROR_NULL_POINTER", ...; "LF_ERROR_UNKNOWN" for other values. Thread-safe;
 * the string is static. */
LF_API const char* LF_CALL lf_result_string(int32_t result);

/* This thread's message for its most recent lf_* call ("" after a success). The pointer
 * stays valid until this thread's next lf_* call. Never NULL. */
LF_API const char* LF_CALL lf_last_error(void);

/* ------------------------------------------------------------------- types */

typedef struct lf_sequence_t* lf_sequence; /* input (or dense looped) frames on one grid */
typedef struct lf_field_t* lf_field;       /* a baked, compressed loop of K frames; immutable */

typedef struct lf_grid {
    int32_t dims[3];    /* nx, ny, nz, each >= 1 */
    double origin[3];   /* world position of the grid's corner */
    double voxel_size;  /* h > 0 */
} lf_grid;

/* How a call treats a caller's buffer. */
typedef enum lf_buffer_mode {
    LF_BUFFER_COPY = 0,   /* copied during the call; the buffer may be freed at once */
    LF_BUFFER_BORROW = 1  /* read in place; it must stay valid and unchanged until the object is released */
} lf_buffer_mode;

/* ------------------------------------------------------------ input frames */

typedef struct lf_input_options {
    uint32_t size;       /* sizeof(lf_input_options) */
    double origin[3];    /* placement for formats that carry none (.npy, plain EXR atlases): default 0, 0, 0 */
    double voxel_size;   /* default 1 */
    double fps;          /* frame rate for formats that carry none: default 24 */
    const char* format;  /* "npy", "exr", "vf" or "fga"; NULL = from the path's extension */
    int32_t exr_tiles_x; /* plain EXR atlases without loopfield attributes: tiles per row (0 = not stated) */
    int32_t exr_slices;  /* ... and the slice count nz (0 = not stated) */
} lf_input_options;

/* Fills defaults and sets size. Thread-safe. */
LF_API lf_result LF_CALL lf_input_options_default(lf_input_options* options);

/* A sequence from files the library reads, each frame read when it is asked for (memory stays
 * bounded by the frames in use): .npy of shape (frames, nz, ny, nx, 3) float32 (its header is
 * checked at once, each frame's values when it is read); or one file per frame: OpenEXR slice
 * atlases, Unity .vf (.npy and .vf placed by `origin` and `voxel_size`), Unreal .fga. Those take
 * one file, a pattern (frame.%04d.exr, frame.####.vf) or a directory of numbered files (whose one
 * known extension gives the format). `options` may be NULL (defaults). Thread-safe. */
LF_API lf_result LF_CALL lf_sequence_open(uint32_t header_version, const char* path,
                                          const lf_input_options* options, lf_sequence* out);

/* Frames in caller memory: `frame_count` frames of 3 * nx * ny * nz floats each,
 * contiguous (frame f starts at data + f * 3 * voxels). `float_count` is the number
 * of floats at `data` and must be at least frame_count * 3 * voxels. NaN and Inf are
 * refused (LF_ERROR_INVALID_INPUT, naming the frame): at once with LF_BUFFER_COPY, when a
 * frame is read with LF_BUFFER_BORROW. Thread-safe. */
LF_API lf_result LF_CALL lf_sequence_from_memory(uint32_t header_version, const lf_grid* grid, double fps,
                                                 const float* data, uint64_t float_count, int32_t frame_count,
                                                 int32_t buffer_mode, lf_sequence* out);

/* Writes frame `index` (3 * voxels floats) into `out`; return nonzero to report a
 * failure (the call that asked gets LF_ERROR_CALLBACK). Called from one thread at a time. */
typedef int32_t(LF_CALL* lf_load_frame_fn)(void* user_data, int32_t index, float* out, uint64_t float_count);

/* Frames loaded on demand through `load` (e.g. streamed from an engine's own files).
 * `user_data` is passed back unchanged and must stay valid until release. Thread-safe. */
LF_API lf_result LF_CALL lf_sequence_from_callback(uint32_t header_version, const lf_grid* grid, double fps,
                                                   int32_t frame_count, lf_load_frame_fn load, void* user_data,
                                                   lf_sequence* out);

/* The K decoded frames of a baked field, as a sequence (e.g. to measure it). Keeps
 * the field alive. Thread-safe. */
LF_API lf_result LF_CALL lf_sequence_from_field(lf_field field, lf_sequence* out);

/* Grid, frame rate and frame count. Any thread, any time. */
LF_API lf_result LF_CALL lf_sequence_get_grid(lf_sequence sequence, lf_grid* out);
LF_API lf_result LF_CALL lf_sequence_get_fps(lf_sequence sequence, double* out);
LF_API lf_result LF_CALL lf_sequence_get_frame_count(lf_sequence sequence, int32_t* out);

/* Copies frame `index` into `out` (float_count >= 3 * voxels). Thread-safe (calls on one
 * sequence are serialised). */
LF_API lf_result LF_CALL lf_sequence_read_frame(lf_sequence sequence, int32_t index, float* out,
                                                uint64_t float_count);

/* Writes all frames to an .npy file, through a temporary file renamed when complete.
 * Thread-safe (serialised per sequence). */
LF_API lf_result LF_CALL lf_sequence_save(lf_sequence sequence, const char* path);

/* Releases the sequence; NULL is allowed. Not concurrently with other calls on the same
 * sequence (it must be the last); a field baked from it does not need it. */
LF_API lf_result LF_CALL lf_sequence_release(lf_sequence sequence);

/* -------------------------------------------------------------------- bake */

typedef enum lf_schedule {
    LF_SCHEDULE_SIMPLE = 0,    /* every voxel reads start + (t mod K): the whole field jumps at K-1 -> 0 */
    LF_SCHEDULE_CROSSFADE = 1, /* simple, the first `blend` frames blended towards frames K.. */
    LF_SCHEDULE_STAGGERED = 2  /* the paper: each block loops at its own phase along the flow line */
} lf_schedule;

typedef enum lf_fill {
    LF_FILL_ZERO = 0,    /* uncovered voxels are zero */
    LF_FILL_SIMPLE = 1,  /* uncovered voxels loop simply */
    LF_FILL_NEAREST = 2, /* uncovered voxels follow the nearest block (the paper's loop) */
    LF_FILL_BLEND = 3    /* uncovered voxels continue the smooth phase of the nearest blocks (the default) */
} lf_fill;

typedef enum lf_overlap {
    LF_OVERLAP_AVERAGE = 0, /* overlapping blocks' frames are averaged (the paper's loop) */
    LF_OVERLAP_SMOOTH = 1   /* each voxel loops at a smooth blend of the nearby blocks' phases (the default) */
} lf_overlap;

typedef enum lf_phase {
    LF_PHASE_LINEAR = 0, /* block i's loop instant is i steps (the paper; the default) */
    LF_PHASE_FLOW = 1    /* the flow's travel time to the block along the line, from the input */
} lf_phase;

typedef enum lf_placement {
    LF_PLACEMENT_UNIFORM = 0, /* blocks at equal arc length (the paper; the default) */
    LF_PLACEMENT_ADAPTIVE = 1 /* denser where the input's frames differ most across the loop */
} lf_placement;

/* lf_bake_options.step: the largest step <= 1 whose staircase and seam blend the input has (the default). */
#define LF_STEP_FIT (-1.0)
/* lf_bake_options.seam_blend: 2K/3 frames (the default). */
#define LF_SEAM_BLEND_DEFAULT (-1)

/* Called after each output frame; return nonzero to cancel (the bake then returns
 * LF_ERROR_CANCELLED). Called on the thread that called the bake. */
typedef int32_t(LF_CALL* lf_progress_fn)(void* user_data, int32_t done, int32_t total);

typedef struct lf_bake_options {
    uint32_t size;             /* sizeof(lf_bake_options) */
    int32_t schedule;          /* lf_schedule; default LF_SCHEDULE_STAGGERED */
    int32_t loop;              /* K, output frames per period, >= 2; default 60 */
    int32_t start;             /* first input frame used; default 0 */
    int32_t blend;             /* crossfade length in [1, K]; 0 = K / 2 */
    double step;               /* staggered phase step per block, >= 0, or LF_STEP_FIT (the default) */
    const double* flowline;    /* staggered: flowline_count points x, y, z (world); copied during the call */
    int32_t flowline_count;    /* >= 2 for staggered */
    int32_t blocks;            /* n, blocks along the flow line; default 50 */
    int32_t block_size;        /* b, block side in voxels; default 16 */
    int32_t fill;              /* lf_fill; default LF_FILL_NEAREST */
    int32_t threads;           /* 0 = all hardware threads; results are identical for any count */
    lf_progress_fn progress;   /* optional */
    void* user_data;           /* passed to progress */
    /* Added after the first release: a caller built with the earlier header passes the earlier
       size, and these keep the paper's loop for it (average, 0, 0, 0). */
    int32_t overlap;           /* lf_overlap; default LF_OVERLAP_SMOOTH */
    int32_t seam_blend;        /* frames over which each voxel passes from frame f to f - K at its own
                                  loop instant, in [0, K], or LF_SEAM_BLEND_DEFAULT (2K/3) */
    int32_t keep_variance;     /* nonzero: seam blends keep the fluctuation's energy; default 1 */
    int32_t project;           /* nonzero: each looped frame made divergence-free; default 0 */
    /* Added in the second release; a caller with the earlier sizes gets the defaults. The
       choices below read the input's frames once before the bake (lf_bake_plan too). */
    int32_t phase;             /* lf_phase; default LF_PHASE_LINEAR */
    int32_t placement;         /* lf_placement; default LF_PLACEMENT_UNIFORM */
    int32_t search_start;      /* nonzero: the start is searched, the one whose blocks' frames match
                                  best across the loop; default 0 */
    int32_t loop_min;          /* both nonzero: K is searched in [loop_min, loop_max]; default 0, 0 */
    int32_t loop_max;
    int32_t flowline_auto;     /* staggered, nonzero: the flow line picked up the centre of the flow's
                                  kinetic energy (flowline ignored), and the block size too if
                                  block_size is 0; default 0 */
} lf_bake_options;

/* Fills defaults and sets size. Thread-safe. */
LF_API lf_result LF_CALL lf_bake_options_default(lf_bake_options* options);

typedef enum lf_codec {
    LF_CODEC_RAW = 0,     /* float32, exact */
    LF_CODEC_HALF = 1,    /* float16 */
    LF_CODEC_QUANT8 = 2,  /* error-bounded */
    LF_CODEC_QUANT16 = 3, /* error-bounded */
    LF_CODEC_ZFP3D = 4,   /* error-bounded */
    LF_CODEC_ZFP4D = 5,   /* error-bounded */
    LF_CODEC_PRED = 6     /* error-bounded; the default and the best lossy codec */
} lf_codec;

typedef struct lf_encode_options {
    uint32_t size;             /* sizeof(lf_encode_options) */
    int32_t codec;             /* lf_codec; default LF_CODEC_PRED */
    double tolerance;          /* largest error relative to the largest speed, in (0, 1); default 0.005 */
    int32_t brick;             /* brick edge in voxels, [4, 64]; default 16 */
    int32_t frames_per_group;  /* frames per unit, [1, 64]; default 8 */
    int32_t threads;           /* 0 = all hardware threads */
    int32_t zstd_level;        /* entropy stage of pred, [1, 19]; default: lf_encode_options_default */
} lf_encode_options;

/* Fills defaults and sets size. Thread-safe. */
LF_API lf_result LF_CALL lf_encode_options_default(lf_encode_options* options);

/* What a bake will do, before it reads a frame. */
typedef struct lf_bake_plan_info {
    uint32_t size;              /* set by the caller: sizeof(lf_bake_plan_info) */
    int32_t loop;               /* K */
    int32_t required_frames;    /* frames the input must have: start + span */
    int32_t block_count;        /* blocks placed (0 for simple and crossfade) */
    uint64_t uncovered_voxels;  /* voxels no block covers */
    uint64_t cover_groups;      /* voxel groups covered by the same set of blocks */
    /* Added in the second release (the earlier size is accepted): what the plan chose. */
    int32_t start;              /* first input frame read */
    double step;                /* staggered: the phase step, fitted or given */
} lf_bake_plan_info;

/* Validates the options against the input's grid and reports the plan (checking that
 * the input has enough frames is left to the bake); makes the choices that read the
 * input's frames. `options` may be NULL. Thread-safe. */
LF_API lf_result LF_CALL lf_bake_plan(lf_sequence input, const lf_bake_options* options, lf_bake_plan_info* out);

/* Bakes the loop and encodes it, streaming one output frame at a time, into a new
 * field. `options` / `encode` may be NULL (defaults). The new field's provenance
 * records the bake's parameters. Thread-safe; the input is locked while it is read. */
LF_API lf_result LF_CALL lf_bake(lf_sequence input, const lf_bake_options* options,
                                 const lf_encode_options* encode, lf_field* out);

/* Bakes the loop into K dense frames (no compression), e.g. to measure or export them.
 * Thread-safe, as lf_bake. */
LF_API lf_result LF_CALL lf_bake_to_sequence(lf_sequence input, const lf_bake_options* options,
                                             lf_sequence* out);

/* Encodes a sequence's frames as a field (K = its frame count). Thread-safe. */
LF_API lf_result LF_CALL lf_encode(lf_sequence frames, const lf_encode_options* encode, lf_field* out);

/* ----------------------------------------------------------------- metrics */

/* The caller sets `size`; the library fills that many bytes. Two sizes are accepted:
 * sizeof(lf_metrics), and offsetof(lf_metrics, seam_excess), the struct as first
 * shipped (up to input_step_rms_median), so older callers keep working. */
typedef struct lf_metrics {
    uint32_t size;                        /* set by the caller: sizeof(lf_metrics) */
    double seam_ratio;                    /* max_t step RMS over the input's median step RMS (1 = as smooth as the input) */
    int32_t worst_step;                   /* the t of that max (step t -> t+1 mod K) */
    double voxel_peak_ratio;              /* p99.9 over voxels of the largest jump, over the input's */
    double energy_retention;              /* mean |out|^2 / mean |in|^2 */
    double fluctuation_retention;         /* mean |out - m|^2 / mean |in - m|^2 */
    double fluctuation_retention_worst;   /* the lowest frame's figure */
    double divergence_ratio;              /* RMS divergence of out over the input's */
    double input_step_rms_median;         /* the seam ratio's denominator, velocity units */
    /* The loop's own artefacts apart from the input's drift; loop over input, 1 = as the input. */
    double seam_excess;                   /* max_t step RMS over the input's largest step RMS */
    double step_prominence;               /* p99 over moving voxels of largest / median step, over the input's */
    double detail;                        /* energy about a 9-frame sliding temporal mean, over the input's */
    double high_k;                        /* spatial energy at |k| > 0.25 cycles per voxel, over the input's */
    double input_step_rms_max;            /* the seam excess's denominator, velocity units */
} lf_metrics;

/* Measures `loop` (its K frames, taken periodically when `periodic` != 0) against
 * frames [start, start + count) of `input` (count <= 0: all from start); both on the
 * same grid. Thread-safe. */
LF_API lf_result LF_CALL lf_measure_loop(lf_sequence loop, lf_sequence input, int32_t start, int32_t count,
                                         int32_t periodic, lf_metrics* out);

/* ------------------------------------------------------------ baked fields */

typedef enum lf_border {
    LF_BORDER_CLAMP = 0,  /* outside the domain: the value at the nearest voxel-centre point */
    LF_BORDER_ZERO = 1    /* outside the domain: zero */
} lf_border;

typedef struct lf_field_options {
    uint32_t size;         /* sizeof(lf_field_options) */
    int32_t border;        /* lf_border; default LF_BORDER_CLAMP */
    uint64_t cache_bytes;  /* decoded-unit cache per sampling thread; default 64 MiB */
} lf_field_options;

/* Fills defaults and sets size. Thread-safe. */
LF_API lf_result LF_CALL lf_field_options_default(lf_field_options* options);

/* Opens an .lfld asset by memory-mapping it; validates every header, table and
 * checksum before trusting it. A file that cannot be opened is LF_ERROR_IO (the message
 * gives the system's reason), one that is no valid asset LF_ERROR_INVALID_ASSET.
 * `options` may be NULL. Thread-safe. */
LF_API lf_result LF_CALL lf_field_open(uint32_t header_version, const char* path,
                                       const lf_field_options* options, lf_field* out);

/* The same from an asset image in memory (LF_BUFFER_BORROW needs 8-byte alignment). */
LF_API lf_result LF_CALL lf_field_open_memory(uint32_t header_version, const void* data, uint64_t bytes,
                                              int32_t buffer_mode, const lf_field_options* options,
                                              lf_field* out);

/* Writes the asset to `path` through a temporary file renamed when complete. Thread-safe. */
LF_API lf_result LF_CALL lf_field_save(lf_field field, const char* path);

/* The asset image (e.g. to store it in an engine's own package); valid while the
 * field lives. Thread-safe. */
LF_API lf_result LF_CALL lf_field_get_asset(lf_field field, const void** data, uint64_t* bytes);

typedef struct lf_field_info {
    uint32_t size;            /* set by the caller: sizeof(lf_field_info) */
    int32_t frame_count;      /* K, the loop period in frames */
    double fps;               /* frames per second; t (frames) = seconds * fps */
    lf_grid grid;
    double bounds_min[3];     /* the domain box */
    double bounds_max[3];
    int32_t codec;            /* lf_codec */
    double tolerance;         /* requested error bound (0 for raw and half) */
    double max_speed;         /* largest |v| of the loop */
    double max_rel_error;     /* largest |decoded - original| / max_speed reached */
    uint64_t asset_bytes;     /* the compressed asset's size */
    uint64_t dense_bytes;     /* K * voxels * 3 * 4 */
    int32_t border;           /* lf_border the field samples with */
} lf_field_info;

/* Any thread, any time. */
LF_API lf_result LF_CALL lf_field_get_info(lf_field field, lf_field_info* out);

/* The bake's provenance as JSON; the string lives as long as the field. Thread-safe. */
LF_API lf_result LF_CALL lf_field_get_provenance(lf_field field, const char** json);

/* Velocity at time t (frames; any finite real, taken mod K) and world point xyz[0..2],
 * into out[0..2]: trilinear in space, linear in time. A non-finite t or coordinate is
 * LF_ERROR_INVALID_ARGUMENT, naming it ("xyz[1] is nan"). Thread-safe: any number of
 * threads may sample one field at once (each thread gets its own decode cache). */
LF_API lf_result LF_CALL lf_sample(lf_field field, double t, const float* xyz, float* out);

/* `count` points xyz[3i .. 3i+2] at one time t, into out[3i .. 3i+2]; caller-owned
 * arrays, no allocation after warm-up. A non-finite point gives NaN. Thread-safe as
 * lf_sample. */
LF_API lf_result LF_CALL lf_sample_batch(lf_field field, double t, const float* xyz, uint64_t count, float* out);

/* Decodes frame k in [0, K) into `out` (float_count >= 3 * voxels), x fastest, e.g. for
 * upload as an RGB32F 3D texture. Thread-safe. */
LF_API lf_result LF_CALL lf_field_decode_frame(lf_field field, int32_t k, float* out, uint64_t float_count);

/* The same as IEEE float16 bits (RGB16F 3D texture). Thread-safe. */
LF_API lf_result LF_CALL lf_field_decode_frame_half(lf_field field, int32_t k, uint16_t* out,
                                                    uint64_t half_count);

/* Reference counting: a field starts with one reference; retain adds one, release
 * drops one and frees the field at zero (NULL is allowed). Thread-safe; a field must
 * not be used after its last release. */
LF_API lf_result LF_CALL lf_field_retain(lf_field field);
LF_API lf_result LF_CALL lf_field_release(lf_field field);

#ifdef __cplusplus
}
#endif

#endif /* LOOPFIELD_H */
