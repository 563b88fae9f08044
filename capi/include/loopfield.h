/* loopfield — the C ABI for game engines and FFIs (C99): the runtime.
 *
 * loopfield bakes a finite sequence of 3D velocity frames into a field that loops
 * seamlessly with period K frames, stores it compressed, and samples
 * velocity(t, x) at any time t (in frames, taken modulo K) and world point x.
 *
 * Two shared libraries implement this header:
 *  - libloopfield (loopfield.dll): the runtime a game ships. Opens baked .lfld assets,
 *    samples and decodes them; depends on zfp and zlib only (zstd is linked in).
 *  - libloopfield_bake (loopfield_bake.dll): the runtime and the offline bake of
 *    loopfield_bake.h (input files, bake, encode, metrics), for editors and tools.
 * A program links one of the two; handles of one library mean nothing to the other.
 *
 * Conventions of this header:
 *  - Every function returns an lf_result (LF_OK = 0) except lf_version,
 *    lf_result_string and lf_last_error. lf_last_error() is this thread's message
 *    for its most recent call: empty after a success, the detail after a failure.
 *    No C++ exception ever crosses this boundary.
 *  - Objects are opaque handles with a create/open call and lf_*_release. Calls
 *    that create an object from nothing take LF_HEADER_VERSION, so a library of
 *    another major version (or an older minor one) refuses to run.
 *  - Options structs begin with `size`: set size = sizeof(the struct), fill it with
 *    lf_*_default(), then change fields. Fields past a caller's size keep their
 *    defaults, so a struct can grow without breaking older callers: lf_*_default()
 *    writes only the caller's size when it is one an earlier header shipped, and
 *    the whole struct (setting size) when size holds anything else.
 *  - Only fixed-width types; flags are int32_t (0 = false, anything else = true).
 *  - Memory: arrays are caller-owned; sizes are counted in elements, not bytes,
 *    unless named `bytes`. Strings are UTF-8, NUL-terminated.
 *  - On failure a call that creates an object sets *out to NULL.
 *  - Thread safety is stated per function. In short: an lf_field is immutable and
 *    every call on it may run from any number of threads at once; an lf_sampler is one
 *    thread's (lock-free, not shared); an lf_sequence is internally locked;
 *    lf_last_error is per thread: its text lives until this thread's next lf_* call.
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

typedef struct lf_field_t* lf_field;       /* a baked, compressed loop of K frames; immutable */
typedef struct lf_sampler_t* lf_sampler;   /* one thread's sampling context on a field */
typedef struct lf_player_t* lf_player;     /* one consumer's frame decoder on a field, for frames in order */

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

/* ------------------------------------------------------------ baked fields */

typedef enum lf_codec {
    LF_CODEC_RAW = 0,     /* float32, exact */
    LF_CODEC_HALF = 1,    /* float16 */
    LF_CODEC_QUANT8 = 2,  /* error-bounded */
    LF_CODEC_QUANT16 = 3, /* error-bounded */
    LF_CODEC_ZFP3D = 4,   /* error-bounded */
    LF_CODEC_ZFP4D = 5,   /* error-bounded */
    LF_CODEC_PRED = 6     /* error-bounded; the default and the best lossy codec */
} lf_codec;

typedef enum lf_border {
    LF_BORDER_CLAMP = 0,  /* outside the domain: the value at the nearest voxel-centre point */
    LF_BORDER_ZERO = 1    /* outside the domain: zero */
} lf_border;

typedef struct lf_field_options {
    uint32_t size;         /* sizeof(lf_field_options) */
    int32_t border;        /* lf_border; default LF_BORDER_CLAMP */
    uint64_t cache_bytes;  /* decoded-unit cache per sampling thread; default 64 MiB */
    /* The fields below are read by lf_field_open and lf_field_open_memory (lf_sampler_create
     * ignores them). A struct of the first release, ending before `verify` (size 16), is still
     * accepted: it gets the defaults below. */
    int32_t verify;        /* 0 (default): each unit's checksum is checked at its first decode;
                              nonzero: every unit is checked and decoded once at open, which then
                              fails with LF_ERROR_INVALID_ASSET naming the unit (for engines that
                              load at level start and want no surprise later) */
    int32_t map;           /* lf_field_open only. 0 (default): the file is read into memory at open;
                              nonzero: it is memory-mapped (less memory, pages read on first use,
                              but on Linux and macOS a file truncated while the field is open ends
                              the process with SIGBUS: docs/errors.md) */
    int32_t decode_threads;  /* threads lf_field_decode_frame and lf_field_decode_frame_half use:
                                1 (default) the calling thread only, 0 all cores, n > 1 that many
                                (the call returns when the frame is whole). A struct of the second
                                release, ending before this field (size 24), is accepted too. */
} lf_field_options;

/* Fills defaults and sets size. Thread-safe. */
LF_API lf_result LF_CALL lf_field_options_default(lf_field_options* options);

/* Opens an .lfld asset. What it checks: at open, the header, the section table, the unit
 * table and the provenance (sizes, offsets and their checksums), so that every unit lies
 * inside the file; each unit's own payload checksum when the unit is first decoded (a sample
 * or decode that meets a corrupt unit fails with LF_ERROR_INVALID_ASSET naming it), or at
 * open for every unit with options->verify. By default (options->map = 0) the file is read
 * into memory: a file intact at open stays usable whatever happens to it afterwards (with
 * options->map it is memory-mapped instead). A file that cannot be opened or read is
 * LF_ERROR_IO (the message gives the system's reason: missing, a directory, unreadable), one
 * that is no valid asset LF_ERROR_INVALID_ASSET. `options` may be NULL. Thread-safe. */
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
 * upload as an RGB32F 3D texture, on the threads lf_field_options.decode_threads gave the
 * field at open (fields from lf_bake and lf_encode: the calling thread). Thread-safe. */
LF_API lf_result LF_CALL lf_field_decode_frame(lf_field field, int32_t k, float* out, uint64_t float_count);

/* The same as IEEE float16 bits (RGB16F 3D texture). Thread-safe. */
LF_API lf_result LF_CALL lf_field_decode_frame_half(lf_field field, int32_t k, uint16_t* out,
                                                    uint64_t half_count);

/* --------------------------------------------------------- per-thread sampling */

/* A sampler of the caller's own: sampling through it takes no lock and, after warm-up,
 * allocates nothing, as an engine's job thread wants (lf_sample leases one of the field's
 * samplers per call instead). `options` may be NULL: the field's border and cache size.
 * Keeps the field alive. The new sampler may move between threads but is used by one
 * thread at a time. Thread-safe (creating). */
LF_API lf_result LF_CALL lf_sampler_create(lf_field field, const lf_field_options* options, lf_sampler* out);

/* As lf_sample and lf_sample_batch, through the sampler's own cache. Not thread-safe:
 * one thread at a time per sampler. */
LF_API lf_result LF_CALL lf_sampler_sample(lf_sampler sampler, double t, const float* xyz, float* out);
LF_API lf_result LF_CALL lf_sampler_sample_batch(lf_sampler sampler, double t, const float* xyz, uint64_t count,
                                                 float* out);

/* Releases the sampler (NULL is allowed) and its reference to the field. Not concurrently
 * with other calls on the same sampler. */
LF_API lf_result LF_CALL lf_sampler_release(lf_sampler sampler);

/* ------------------------------------------------------------ playing frames */

/* A frame player of the caller's own, for frames asked for mostly in order: an engine that
 * streams its 3D texture frame after frame. Per brick it keeps what the frames still to come
 * are predicted from (pred assets), so each frame played in order decodes little more than
 * itself, holding about log2(frames per group) frames of floats when playing forward
 * (three for the default groups of 8). Any order gives the right frame, only slower: the
 * values are lf_field_decode_frame's, bit for bit. Decodes on
 * lf_field_options.decode_threads threads of its own. Keeps the field alive. Used by one
 * thread at a time. Thread-safe (creating). */
LF_API lf_result LF_CALL lf_player_create(lf_field field, lf_player* out);

/* Frame k into `out`, as lf_field_decode_frame and lf_field_decode_frame_half. Not
 * thread-safe: one thread at a time per player. */
LF_API lf_result LF_CALL lf_player_decode_frame(lf_player player, int32_t k, float* out, uint64_t float_count);
LF_API lf_result LF_CALL lf_player_decode_frame_half(lf_player player, int32_t k, uint16_t* out,
                                                     uint64_t half_count);

/* Releases the player (NULL is allowed) and its reference to the field. Not concurrently
 * with other calls on the same player. */
LF_API lf_result LF_CALL lf_player_release(lf_player player);

/* Reference counting: a field starts with one reference; retain adds one, release
 * drops one and frees the field at zero (NULL is allowed). Thread-safe; a field must
 * not be used after its last release. */
LF_API lf_result LF_CALL lf_field_retain(lf_field field);
LF_API lf_result LF_CALL lf_field_release(lf_field field);

#ifdef __cplusplus
}
#endif

#endif /* LOOPFIELD_H */
