/* loopfield — the C ABI's offline bake (C99): input frames, baking, encoding, metrics.
 *
 * Implemented by libloopfield_bake (loopfield_bake.dll), which also holds the whole
 * runtime of loopfield.h; editors and tools link it, games ship libloopfield alone.
 * The conventions are loopfield.h's.
 */
#ifndef LOOPFIELD_BAKE_H
#define LOOPFIELD_BAKE_H

#include "loopfield.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct lf_sequence_t* lf_sequence; /* input (or dense looped) frames on one grid */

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
    int32_t project;           /* nonzero: each looped frame made free of the divergence the metrics
                                  measure, every face keeping its flux (loopfield/projection.hpp);
                                  default 0 */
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

/* The caller sets `size`; the library fills that many bytes. Three sizes are accepted:
 * sizeof(lf_metrics); offsetof(lf_metrics, seam_excess), the struct as first shipped
 * (up to input_step_rms_median); and offsetof(lf_metrics, divergence_interior_ratio),
 * the second (up to input_step_rms_max); so older callers keep working. */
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
    /* Where the divergence is: divergence_ratio over two parts of the grid alone. */
    double divergence_interior_ratio;     /* the voxels off the grid's faces */
    double divergence_faces_ratio;        /* the outermost layer of voxels, on a face of the grid */
} lf_metrics;

/* Measures `loop` (its K frames, taken periodically when `periodic` != 0) against
 * frames [start, start + count) of `input` (count <= 0: all from start); both on the
 * same grid. Thread-safe. */
LF_API lf_result LF_CALL lf_measure_loop(lf_sequence loop, lf_sequence input, int32_t start, int32_t count,
                                         int32_t periodic, lf_metrics* out);

#ifdef __cplusplus
}
#endif

#endif /* LOOPFIELD_BAKE_H */
