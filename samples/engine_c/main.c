/* An engine's particle update loop on a baked loopfield asset, in C99.
 *
 *   loopfield_engine_sample [ASSET.lfld] [--particles N] [--periods P] [--threads T]
 *
 * Opens the asset (without one, it first bakes a small synthetic field through the
 * C ABI and saves it beside the working directory, so the sample runs anywhere),
 * then, like an engine's update, advects N particles for P loop periods, one
 * lf_sample_batch call per frame (one ABI crossing per frame, not per particle).
 * Particles that leave the domain respawn inside it from a fixed random sequence,
 * so the run is deterministic: it prints its throughput and a checksum of the final
 * positions.
 */
#if !defined(_WIN32)
#define _POSIX_C_SOURCE 199309L /* clock_gettime */
#endif
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "loopfield_bake.h"

static int check(lf_result r, const char* what) {
    if (r != LF_OK) {
        fprintf(stderr, "%s failed: %s: %s\n", what, lf_result_string(r), lf_last_error());
        return 0;
    }
    return 1;
}

/* xorshift32: the same respawn positions on every run and platform. */
static float next_unit(uint32_t* state) {
    uint32_t x = *state;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    *state = x;
    return (float)(x >> 8) / 16777216.0f;
}

static double now_seconds(void) {
    struct timespec ts;
#if defined(_WIN32)
    timespec_get(&ts, TIME_UTC);
#else
    clock_gettime(CLOCK_MONOTONIC, &ts);
#endif
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* A rising, swirling plume on 24 x 24 x 48 voxels, 40 frames: enough for a staggered loop. */
static int bake_synthetic_asset(const char* path) {
    enum { NX = 24, NY = 24, NZ = 48, FRAMES = 40 };
    const size_t voxels = (size_t)NX * NY * NZ;
    float* frames = (float*)malloc(sizeof(float) * 3 * voxels * FRAMES);
    lf_grid grid = {{NX, NY, NZ}, {-1.2, -1.2, 0.0}, 0.1};
    const double line[6] = {0.0, 0.0, 0.2, 0.0, 0.0, 4.6};
    lf_sequence input = NULL;
    lf_field field = NULL;
    lf_bake_options options;
    lf_encode_options encode;
    int ok, f, x, y, z;
    if (!frames) return 0;
    for (f = 0; f < FRAMES; ++f)
        for (z = 0; z < NZ; ++z)
            for (y = 0; y < NY; ++y)
                for (x = 0; x < NX; ++x) {
                    const double px = (x + 0.5) * 0.1 - 1.2, py = (y + 0.5) * 0.1 - 1.2, pz = (z + 0.5) * 0.1;
                    const double swirl = 0.6 + 0.3 * sin(0.7 * pz - 0.19 * f);
                    float* v = &frames[3 * ((size_t)f * voxels + x + (size_t)NX * (y + (size_t)NY * z))];
                    v[0] = (float)(-swirl * py + 0.1 * sin(1.3 * pz + 0.23 * f));
                    v[1] = (float)(swirl * px + 0.1 * cos(1.1 * pz - 0.17 * f));
                    v[2] = (float)(0.8 + 0.4 * exp(-(px * px + py * py)) * (1.0 + 0.3 * sin(0.5 * pz - 0.31 * f)));
                }
    options.size = sizeof options; /* set first: the defaults then fill this header's struct */
    lf_bake_options_default(&options);
    options.loop = 24;
    options.flowline = line;
    options.flowline_count = 2;
    options.blocks = 12;
    options.block_size = 12;
    encode.size = sizeof encode;
    lf_encode_options_default(&encode);
    ok = check(lf_sequence_from_memory(LF_HEADER_VERSION, &grid, 24.0, frames, (uint64_t)3 * voxels * FRAMES, FRAMES,
                                       LF_BUFFER_BORROW, &input),
               "lf_sequence_from_memory") &&
         check(lf_bake(input, &options, &encode, &field), "lf_bake") && check(lf_field_save(field, path), "lf_field_save");
    lf_field_release(field);
    lf_sequence_release(input);
    free(frames);
    if (ok) printf("no asset given: baked a synthetic plume (%d x %d x %d, K = %d) to %s\n", NX, NY, NZ, options.loop, path);
    return ok;
}

int main(int argc, char** argv) {
    const char* asset = NULL;
    long particles = 10000, periods = 3;
    int i;
    lf_field field = NULL;
    lf_field_info info;
    float *positions, *velocities;
    uint32_t rng = 0x9e3779b9u;
    double lo[3], hi[3], elapsed, checksum = 0.0;
    long steps, s, respawned = 0;
    uint64_t hash = 1469598103934665603ull; /* FNV-1a over the final positions' bits */

    for (i = 1; i < argc; ++i) {
        if (strcmp(argv[i], "--particles") == 0 && i + 1 < argc)
            particles = strtol(argv[++i], NULL, 10);
        else if (strcmp(argv[i], "--periods") == 0 && i + 1 < argc)
            periods = strtol(argv[++i], NULL, 10);
        else if (argv[i][0] != '-' && !asset)
            asset = argv[i];
        else {
            fprintf(stderr, "usage: %s [ASSET.lfld] [--particles N] [--periods P]\n", argv[0]);
            return 2;
        }
    }
    if (particles < 1 || periods < 1) {
        fprintf(stderr, "--particles and --periods must be at least 1\n");
        return 2;
    }
    if (!asset) {
        asset = "engine_sample_synthetic.lfld";
        if (!bake_synthetic_asset(asset)) return 1;
    }

    if (!check(lf_field_open(LF_HEADER_VERSION, asset, NULL, &field), "lf_field_open")) return 1;
    info.size = sizeof info;
    if (!check(lf_field_get_info(field, &info), "lf_field_get_info")) return 1;
    printf("asset %s: K = %d frames at %.6g fps, %d x %d x %d voxels, %llu bytes (%.1fx smaller than dense)\n", asset,
           info.frame_count, info.fps, info.grid.dims[0], info.grid.dims[1], info.grid.dims[2],
           (unsigned long long)info.asset_bytes, (double)info.dense_bytes / (double)info.asset_bytes);

    positions = (float*)malloc(sizeof(float) * 3 * (size_t)particles);
    velocities = (float*)malloc(sizeof(float) * 3 * (size_t)particles);
    if (!positions || !velocities) return 1;
    for (i = 0; i < 3; ++i) {
        lo[i] = info.bounds_min[i];
        hi[i] = info.bounds_max[i];
    }
    for (s = 0; s < 3 * particles; ++s) positions[s] = (float)(lo[s % 3] + (hi[s % 3] - lo[s % 3]) * next_unit(&rng));

    /* One engine frame per field frame: t advances by 1 frame, dt = 1 / fps seconds. */
    steps = periods * info.frame_count;
    elapsed = now_seconds();
    for (s = 0; s < steps; ++s) {
        const float dt = (float)(1.0 / info.fps);
        long p;
        if (!check(lf_sample_batch(field, (double)s, positions, (uint64_t)particles, velocities), "lf_sample_batch"))
            return 1;
        for (p = 0; p < particles; ++p) {
            float* x = &positions[3 * p];
            const float* v = &velocities[3 * p];
            int axis, outside = 0;
            for (axis = 0; axis < 3; ++axis) {
                x[axis] += dt * v[axis];
                outside |= x[axis] < lo[axis] || x[axis] > hi[axis];
            }
            if (outside) {
                for (axis = 0; axis < 3; ++axis)
                    x[axis] = (float)(lo[axis] + (hi[axis] - lo[axis]) * next_unit(&rng));
                ++respawned;
            }
        }
    }
    elapsed = now_seconds() - elapsed;

    for (s = 0; s < 3 * particles; ++s) {
        uint32_t bits;
        int b;
        memcpy(&bits, &positions[s], sizeof bits);
        for (b = 0; b < 4; ++b) {
            hash ^= (bits >> (8 * b)) & 0xffu;
            hash *= 1099511628211ull;
        }
        checksum += positions[s];
    }
    printf("advected %ld particles for %ld loop periods (%ld frames): %.3f s, %.3g particle-steps/s, %ld respawns\n",
           particles, periods, steps, elapsed, (double)particles * (double)steps / elapsed, respawned);
    printf("checksum %016llx (sum of positions %.9g)\n", (unsigned long long)hash, checksum);

    free(positions);
    free(velocities);
    lf_field_release(field);
    return 0;
}
