/*
 * embree_bench: Embree 3 closest-hit throughput baseline for Solstice.
 *
 * Usage: embree_bench MESH.tri RAYS.bin [REPEATS]
 *
 * Builds one scene (a single triangle geometry, RTC_BUILD_QUALITY_HIGH,
 * RTC_SCENE_FLAG_NONE) from a binary triangle soup and traces every ray with
 * rtcIntersect1 (single rays, like Solstice's CPU engine), once on one thread
 * and once on all OpenMP threads, REPEATS times (default 5). Prints one JSON
 * object on stdout; diagnostics go to stderr. File formats: see README.md.
 * All binary data is little-endian; this reads it natively (x86/ARM hosts).
 */
#include <embree3/rtcore.h>
#include <omp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <errno.h>
#include <sys/stat.h>

/* Reads a file "u32 count, then count records of `floats_per_record` f32"
 * (`unit` names a record in messages). Exits naming the file on any problem. */
static float *read_records(const char *path, const char *what, const char *unit,
                           size_t floats_per_record, uint32_t *count) {
    FILE *f = fopen(path, "rb");
    if (!f) { fprintf(stderr, "error: cannot open %s file '%s': %s\n", what, path, strerror(errno)); exit(1); }
    struct stat st;
    if (fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode)) {
        fprintf(stderr, "error: %s file '%s' is not a regular file\n", what, path);
        exit(1);
    }
    unsigned long long size = (unsigned long long)st.st_size;
    if (size < 4 || fread(count, 4, 1, f) != 1) {
        fprintf(stderr, "error: %s file '%s' is %llu bytes, too short for the u32 count of %s\n", what, path, size, unit);
        exit(1);
    }
    size_t rec_bytes = floats_per_record * sizeof(float);
    unsigned long long want = 4ull + (unsigned long long)*count * rec_bytes;
    if (size != want) {
        fprintf(stderr, "error: %s file '%s' header says %u %s (%llu bytes expected) but the file is %llu bytes (%s)\n",
                what, path, *count, unit, want, size, size < want ? "truncated" : "trailing data");
        exit(1);
    }
    if (*count == 0) { fprintf(stderr, "error: %s file '%s' holds 0 %s\n", what, path, unit); exit(1); }
    float *data = malloc((size_t)*count * rec_bytes);
    if (!data) { fprintf(stderr, "error: out of memory reading %s file '%s'\n", what, path); exit(1); }
    if (fread(data, rec_bytes, *count, f) != *count) {
        fprintf(stderr, "error: read error on %s file '%s'\n", what, path);
        exit(1);
    }
    fclose(f);
    return data;
}

static void on_embree_error(void *user, enum RTCError code, const char *msg) {
    (void)user;
    fprintf(stderr, "embree error %d: %s\n", (int)code, msg ? msg : "");
    exit(2);
}

/* Traces ray i; returns hit distance or -1 for a miss. */
static inline float trace_one(RTCScene scene, const float *r) {
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    struct RTCRayHit rh;
    rh.ray.org_x = r[0]; rh.ray.org_y = r[1]; rh.ray.org_z = r[2];
    rh.ray.dir_x = r[3]; rh.ray.dir_y = r[4]; rh.ray.dir_z = r[5];
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = __builtin_inff();
    rh.ray.time = 0.0f;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &ctx, &rh);
    return rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? -1.0f : rh.ray.tfar;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n) {
    qsort(v, n, sizeof(double), cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int main(int argc, char **argv) {
    if (argc < 3 || argc > 4) {
        fprintf(stderr, "usage: %s MESH.tri RAYS.bin [REPEATS]\n", argv[0]);
        return 1;
    }
    int repeats = 5;
    if (argc == 4) {
        char *end;
        long r = strtol(argv[3], &end, 10);
        if (*end || r < 1 || r > 1000) { fprintf(stderr, "error: REPEATS must be an integer in 1..1000, got '%s'\n", argv[3]); return 1; }
        repeats = (int)r;
    }

    uint32_t ntri, nrays;
    float *tris = read_records(argv[1], "mesh", "triangles", 9, &ntri);
    float *rays = read_records(argv[2], "rays", "rays", 6, &nrays);
    if (ntri > UINT32_MAX / 3) { fprintf(stderr, "error: mesh file '%s' has too many triangles\n", argv[1]); return 1; }

    RTCDevice device = rtcNewDevice(NULL);
    if (!device) { fprintf(stderr, "error: rtcNewDevice failed (code %d)\n", (int)rtcGetDeviceError(NULL)); return 2; }
    rtcSetDeviceErrorFunction(device, on_embree_error, NULL);
    fprintf(stderr, "embree %s, backface culling %s, %d OpenMP threads\n", RTC_VERSION_STRING,
            rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_BACKFACE_CULLING_ENABLED) ? "on" : "off",
            omp_get_max_threads());

    /* Scene build: geometry setup + BVH build (Embree builds with its own TBB threads). */
    double t0 = omp_get_wtime();
    RTCScene scene = rtcNewScene(device);
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_NONE);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
    /* Embree pads this buffer as needed for its SIMD loads. */
    float *verts = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                           3 * sizeof(float), (size_t)ntri * 3);
    uint32_t *idx = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                            3 * sizeof(uint32_t), ntri);
    memcpy(verts, tris, (size_t)ntri * 9 * sizeof(float));
    for (uint32_t i = 0; i < 3 * ntri; i++) idx[i] = i;   /* soup: triangle i = vertices 3i..3i+2 */
    rtcCommitGeometry(geom);
    rtcAttachGeometry(scene, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(scene);
    double build_ms = (omp_get_wtime() - t0) * 1e3;
    free(tris);

    /* Per-ray hit distance (-1 = miss): checksum and cross-check between passes. */
    float *ref = malloc((size_t)nrays * sizeof(float));
    float *out = malloc((size_t)nrays * sizeof(float));
    double *mr1 = malloc(repeats * sizeof(double)), *mra = malloc(repeats * sizeof(double));
    if (!ref || !out || !mr1 || !mra) { fprintf(stderr, "error: out of memory\n"); return 1; }

    /* Untimed warm-up pass on one thread gives the reference results. */
    for (uint32_t i = 0; i < nrays; i++) ref[i] = trace_one(scene, rays + 6 * (size_t)i);

    int threads = omp_get_max_threads();
    for (int rep = 0; rep < repeats; rep++) {
        double s = omp_get_wtime();
        for (uint32_t i = 0; i < nrays; i++) out[i] = trace_one(scene, rays + 6 * (size_t)i);
        mr1[rep] = nrays / (omp_get_wtime() - s) / 1e6;
        if (memcmp(out, ref, (size_t)nrays * sizeof(float))) { fprintf(stderr, "error: 1-thread results differ between passes\n"); return 3; }

        s = omp_get_wtime();
        #pragma omp parallel for schedule(dynamic, 1024)
        for (int64_t i = 0; i < (int64_t)nrays; i++) out[i] = trace_one(scene, rays + 6 * (size_t)i);
        mra[rep] = nrays / (omp_get_wtime() - s) / 1e6;
        if (memcmp(out, ref, (size_t)nrays * sizeof(float))) { fprintf(stderr, "error: %d-thread results differ from 1-thread results\n", threads); return 3; }
        fprintf(stderr, "repeat %d: %.3f Mrays/s (1 thread), %.3f Mrays/s (%d threads)\n", rep + 1, mr1[rep], mra[rep], threads);
    }

    /* Checksum, summed in ray order in double so it does not depend on threading. */
    uint64_t hits = 0;
    double tsum = 0.0;
    for (uint32_t i = 0; i < nrays; i++)
        if (ref[i] >= 0.0f) { hits++; tsum += ref[i]; }

    printf("{\"triangles\":%u,\"rays\":%u,\"build_ms\":%.3f,\"threads\":%d,"
           "\"mrays_per_s_1thread_median\":%.4f,\"mrays_per_s_all_median\":%.4f,"
           "\"hits\":%llu,\"hit_t_sum\":%.6f}\n",
           ntri, nrays, build_ms, threads, median(mr1, repeats), median(mra, repeats),
           (unsigned long long)hits, tsum);

    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
    free(rays); free(ref); free(out); free(mr1); free(mra);
    return 0;
}
