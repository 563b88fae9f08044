/* The reference values for godot.headless, from the C ABI itself: 1000 points over the asset's
 * box and a little outside it, their velocities at five times (past K and negative among them),
 * and frame 1 decoded. Usage: harness ASSET.lfld PROJECT_DIR; writes PROJECT_DIR/data/. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "loopfield.h"

static int fail(const char* what) {
    fprintf(stderr, "harness: %s: %s\n", what, lf_last_error());
    return 1;
}

static int write_file(const char* dir, const char* name, const void* data, size_t bytes) {
    char path[4096];
    snprintf(path, sizeof path, "%s/data/%s", dir, name);
    FILE* f = fopen(path, "wb");
    if (!f || fwrite(data, 1, bytes, f) != bytes || fclose(f) != 0) {
        fprintf(stderr, "harness: cannot write %s\n", path);
        return 1;
    }
    return 0;
}

int main(int argc, char** argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: harness ASSET.lfld PROJECT_DIR\n");
        return 2;
    }
    lf_field field = NULL;
    if (lf_field_open(LF_HEADER_VERSION, argv[1], NULL, &field) != LF_OK) return fail(argv[1]);
    lf_field_info info;
    memset(&info, 0, sizeof info);
    info.size = sizeof info;
    if (lf_field_get_info(field, &info) != LF_OK) return fail("info");
    const uint32_t n = 1000;
    float* points = malloc(sizeof(float) * 3 * n);
    float* values = malloc(sizeof(float) * 3 * n * 5);
    uint64_t state = 12345;
    for (uint32_t i = 0; i < 3 * n; ++i) {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        const double u = (double)(state >> 11) / 9007199254740992.0;  /* [0, 1) */
        const int a = (int)(i % 3);
        const double lo = info.bounds_min[a], hi = info.bounds_max[a], margin = 0.1 * (hi - lo);
        points[i] = (float)(lo - margin + u * (hi - lo + 2 * margin));
    }
    const double K = info.frame_count;
    const double times[5] = {0.0, 2.375, K + 1.5, -3.25, 7.0 * K + 0.625};
    for (int t = 0; t < 5; ++t)
        if (lf_sample_batch(field, times[t], points, n, values + (size_t)t * 3 * n) != LF_OK) return fail("sample");
    const uint64_t floats = 3ull * (uint64_t)info.grid.dims[0] * (uint64_t)info.grid.dims[1] * (uint64_t)info.grid.dims[2];
    float* frame = malloc(sizeof(float) * floats);
    if (lf_field_decode_frame(field, 1, frame, floats) != LF_OK) return fail("decode");
    const void* asset = NULL;
    uint64_t asset_bytes = 0;
    if (lf_field_get_asset(field, &asset, &asset_bytes) != LF_OK) return fail("asset");
    /* The asset with its header overwritten: refused at open. */
    char* corrupt = malloc((size_t)asset_bytes);
    memcpy(corrupt, asset, (size_t)asset_bytes);
    memset(corrupt, 0x5a, 16);
    int bad = write_file(argv[2], "asset.lfld", asset, (size_t)asset_bytes) ||
              write_file(argv[2], "corrupt.lfld", corrupt, (size_t)asset_bytes) ||
              write_file(argv[2], "points.bin", points, sizeof(float) * 3 * n) ||
              write_file(argv[2], "times.bin", times, sizeof times) ||
              write_file(argv[2], "expected.bin", values, sizeof(float) * 3 * n * 5) ||
              write_file(argv[2], "frame1.bin", frame, sizeof(float) * (size_t)floats);
    printf("harness: %u points at 5 times on a loop of K = %d (%d x %d x %d voxels)\n", n, info.frame_count,
           info.grid.dims[0], info.grid.dims[1], info.grid.dims[2]);
    free(points), free(values), free(frame), free(corrupt);
    lf_field_release(field);
    return bad;
}
