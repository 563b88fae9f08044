/* The baseline of bench_godot.sh: lf_sample_batch's points per second on N points of an asset's box,
 * the same points it writes for the GDScript side. Usage: capi_rate ASSET.lfld POINTS.bin N REPEATS */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "loopfield.h"

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(int argc, char** argv) {
    if (argc != 5) {
        fprintf(stderr, "usage: capi_rate ASSET.lfld POINTS.bin N REPEATS\n");
        return 2;
    }
    const uint64_t n = strtoull(argv[3], NULL, 10);
    const int repeats = atoi(argv[4]);
    lf_field field = NULL;
    lf_field_info info;
    memset(&info, 0, sizeof info);
    info.size = sizeof info;
    if (lf_field_open(LF_HEADER_VERSION, argv[1], NULL, &field) != LF_OK || lf_field_get_info(field, &info) != LF_OK) {
        fprintf(stderr, "capi_rate: %s\n", lf_last_error());
        return 1;
    }
    float* points = malloc(sizeof(float) * 3 * n);
    float* out = malloc(sizeof(float) * 3 * n);
    uint64_t state = 7;
    for (uint64_t i = 0; i < 3 * n; ++i) {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        const int a = (int)(i % 3);
        points[i] = (float)(info.bounds_min[a] + (double)(state >> 11) / 9007199254740992.0 * (info.bounds_max[a] - info.bounds_min[a]));
    }
    FILE* f = fopen(argv[2], "wb");
    if (!f || fwrite(points, sizeof(float), 3 * n, f) != 3 * n || fclose(f) != 0) return 1;
    lf_sample_batch(field, 0.0, points, n, out); /* warm the caches, as the GDScript side does */
    const double t0 = now();
    for (int r = 0; r < repeats; ++r) lf_sample_batch(field, 0.37 * r, points, n, out);
    const double seconds = now() - t0;
    printf("%.6e\n", (double)n * repeats / seconds);
    free(points), free(out);
    lf_field_release(field);
    return 0;
}
