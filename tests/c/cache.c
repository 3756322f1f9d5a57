/*
 * C client test of the irradiance cache ABI (sol_cache_*, SolSensorOptions.cache), compiled by
 * tests/c_abi.rs with gcc against include/solstice.h and libsolstice.so. Usage: cache REPO_ROOT.
 * Exit status 0 = every check passed. Small settings: it runs under AddressSanitizer or valgrind.
 */
#define _GNU_SOURCE
#include "solstice.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static int failures = 0;
static int checks = 0;

#define CHECK(cond, ...)                                                                \
    do {                                                                                \
        checks++;                                                                       \
        if (!(cond)) {                                                                  \
            failures++;                                                                 \
            fprintf(stderr, "FAIL %s:%d: %s: ", __FILE__, __LINE__, #cond);             \
            fprintf(stderr, __VA_ARGS__);                                               \
            fprintf(stderr, "\n");                                                      \
        }                                                                               \
    } while (0)

#define CHECK_STATUS(call, status)                                                      \
    do {                                                                                \
        SolStatus s_ = (call);                                                          \
        CHECK(s_ == (status), "%s returned %s (expected %s); last error: %s", #call,    \
              sol_status_name(s_), sol_status_name(status), last_error());              \
    } while (0)

static const char *last_error(void) {
    static char buf[2048];
    sol_last_error(buf, sizeof buf);
    return buf;
}

static void write_file(const char *path, const char *text) {
    FILE *f = fopen(path, "w");
    if (!f) {
        perror(path);
        exit(2);
    }
    fputs(text, f);
    fclose(f);
}

/* A 2 m box open to a uniform sky at the top; `grey` is its reflectance. */
static void write_box(const char *path, double grey) {
    char text[2048];
    snprintf(text, sizeof text,
             "void glow sky_glow\n0\n0\n4 10 10 10 0\nsky_glow source sky\n0\n0\n4 0 0 1 180\n"
             "void plastic grey\n0\n0\n5 %g %g %g 0 0\n"
             "grey polygon floor\n0\n0\n12 0 0 0 2 0 0 2 2 0 0 2 0\n"
             "grey polygon w0\n0\n0\n12 0 0 0 0 2 0 0 2 2 0 0 2\n"
             "grey polygon w1\n0\n0\n12 2 0 0 2 0 2 2 2 2 2 2 0\n"
             "grey polygon w2\n0\n0\n12 0 0 0 0 0 2 2 0 2 2 0 0\n"
             "grey polygon w3\n0\n0\n12 0 2 0 2 2 0 2 2 2 0 2 2\n",
             grey, grey, grey);
    write_file(path, text);
}

static int progress_calls = 0;
static void on_progress(double fraction, void *user) {
    (void)user;
    if (fraction >= 0.0 && fraction <= 1.0) {
        progress_calls++;
    }
}

int main(int argc, char **argv) {
    (void)argc;
    (void)argv;
    char dir[] = "/tmp/solstice-c-cache-XXXXXX";
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        return 2;
    }
    char box[256], other[256], file[256], cut[256];
    snprintf(box, sizeof box, "%s/box.rad", dir);
    snprintf(other, sizeof other, "%s/other.rad", dir);
    snprintf(file, sizeof file, "%s/box.cache", dir);
    snprintf(cut, sizeof cut, "%s/cut.cache", dir);
    write_box(box, 0.5);
    write_box(other, 0.4);

    SolScene *scene = NULL;
    CHECK_STATUS(sol_scene_new(&scene), SOL_OK);
    CHECK_STATUS(sol_scene_load(scene, box), SOL_OK);

    SolCacheOptions o;
    sol_cache_options_default(&o);
    CHECK(o.size == sizeof(SolCacheOptions), "size %u", o.size);
    CHECK(o.bounces >= 1 && o.accuracy > 0.0, "defaults");
    o.gather_samples = 16;
    o.min_gather_samples = 8;
    o.placement_rays = 8;
    o.bounces = 2;
    o.seed = 3;

    double rays[4 * 6] = {0.5, 0.5, 0.8, 0, 0, 1, 1.5, 0.5, 0.8, 0, 0, 1,
                          0.5, 1.5, 0.8, 0, 0, 1, 1.5, 1.5, 0.8, 0, 0, 1};
    SolView view;
    sol_view_default(&view);
    view.vp[0] = 1.0;
    view.vp[1] = 1.0;
    view.vp[2] = 1.0;
    view.vd[0] = 0.0;
    view.vd[1] = 0.0;
    view.vd[2] = -1.0;
    view.vu[0] = 0.0;
    view.vu[1] = 1.0;
    view.vu[2] = 0.0;

    /* Bad arguments: a status and a message, no cache. */
    SolCache *cache = NULL;
    CHECK_STATUS(sol_cache_build(scene, rays, 4, NULL, 0, &o, NULL, NULL, NULL, NULL), SOL_STATUS_NULL_ARGUMENT);
    CHECK_STATUS(sol_cache_build(scene, NULL, 0, NULL, 0, &o, NULL, NULL, NULL, &cache), SOL_STATUS_INVALID_ARGUMENT);
    CHECK(strstr(last_error(), "no sensors and no views") != NULL, "%s", last_error());
    SolCacheOptions bad = o;
    bad.accuracy = NAN;
    CHECK_STATUS(sol_cache_build(scene, rays, 4, NULL, 0, &bad, NULL, NULL, NULL, &cache), SOL_STATUS_INVALID_ARGUMENT);
    CHECK(strstr(last_error(), "accuracy") != NULL, "%s", last_error());
    uint8_t stop = 1;
    CHECK_STATUS(sol_cache_build(scene, rays, 4, NULL, 0, &o, NULL, NULL, &stop, &cache), SOL_STATUS_CANCELLED);
    CHECK(cache == NULL, "no cache on failure");

    /* A build from sensors and a view. */
    o.view_resolution = 8;
    CHECK_STATUS(sol_cache_build(scene, rays, 4, &view, 1, &o, on_progress, NULL, NULL, &cache), SOL_OK);
    CHECK(cache != NULL && progress_calls > 0, "progress %d", progress_calls);
    SolCacheInfo info;
    memset(&info, 0, sizeof info);
    info.size = sizeof info;
    CHECK_STATUS(sol_cache_info(cache, &info), SOL_OK);
    CHECK(info.records > 0 && info.bounces == 2 && info.memory_bytes > 0 && info.build_time_s > 0.0,
          "records %llu bounces %u", (unsigned long long)info.records, info.bounces);

    /* Sensors through it, with the bias stated. */
    SolSensorOptions so;
    sol_sensor_options_default(&so);
    CHECK(so.size == sizeof(SolSensorOptions) && so.cache == NULL, "sensor options");
    so.cache = cache;
    so.min_samples = 32;
    so.target_error = 0.2;
    so.cache_validation_sensors = 4;
    double lux[4], se[4], bias[4], bias_se[4];
    CHECK_STATUS(sol_sensors_compute_with_bias(scene, rays, 4, &so, lux, se, bias, bias_se), SOL_OK);
    for (int i = 0; i < 4; i++) {
        /* Sky through the top plus the box's interreflection: more than zero, less than the
           unobstructed sky's pi * 10 * 179. */
        CHECK(lux[i] > 100.0 && lux[i] < 3.2 * 10 * 179 && isfinite(se[i]) && isfinite(bias[i]) &&
                  bias_se[i] >= 0.0,
              "sensor %d: %g lx, se %g, bias %g +- %g", i, lux[i], se[i], bias[i], bias_se[i]);
    }
    CHECK_STATUS(sol_sensors_compute(scene, rays, 4, &so, lux, se), SOL_OK);
    /* An older caller's 48-byte options (no cache field) still work: path tracing. */
    SolSensorOptions old = so;
    old.size = 48;
    CHECK_STATUS(sol_sensors_compute(scene, rays, 1, &old, lux, NULL), SOL_OK);

    /* Save, load, refuse another scene and a truncated file. */
    CHECK_STATUS(sol_cache_save(cache, file), SOL_OK);
    SolCache *back = NULL;
    CHECK_STATUS(sol_cache_load(scene, file, &back), SOL_OK);
    SolCacheInfo info2;
    memset(&info2, 0, sizeof info2);
    info2.size = sizeof info2;
    CHECK_STATUS(sol_cache_info(back, &info2), SOL_OK);
    CHECK(info2.records == info.records && info2.scene_version == info.scene_version, "round trip");
    sol_cache_free(back);

    SolScene *scene2 = NULL;
    CHECK_STATUS(sol_scene_new(&scene2), SOL_OK);
    CHECK_STATUS(sol_scene_load(scene2, other), SOL_OK);
    back = NULL;
    CHECK_STATUS(sol_cache_load(scene2, file, &back), SOL_STATUS_SCENE_MISMATCH);
    CHECK(strstr(last_error(), "another scene") != NULL && back == NULL, "%s", last_error());
    so.cache = cache;
    CHECK_STATUS(sol_sensors_compute(scene2, rays, 4, &so, lux, se), SOL_STATUS_SCENE_MISMATCH);

    FILE *in = fopen(file, "rb");
    FILE *out = fopen(cut, "wb");
    CHECK(in && out, "files");
    if (in && out) {
        char buf[64];
        size_t n = fread(buf, 1, sizeof buf, in);
        fwrite(buf, 1, n, out);
    }
    if (in) fclose(in);
    if (out) fclose(out);
    CHECK_STATUS(sol_cache_load(scene, cut, &back), SOL_STATUS_PARSE_ERROR);
    CHECK(strstr(last_error(), "truncated") != NULL && strstr(last_error(), "cut.cache") != NULL, "%s",
          last_error());
    CHECK_STATUS(sol_cache_load(scene, "/nonexistent/x.cache", &back), SOL_STATUS_IO_ERROR);
    CHECK_STATUS(sol_cache_info(NULL, &info), SOL_STATUS_NULL_ARGUMENT);
    CHECK(strcmp(sol_status_name(SOL_STATUS_SCENE_MISMATCH), "SOL_STATUS_SCENE_MISMATCH") == 0, "name");

    sol_cache_free(cache);
    sol_cache_free(NULL);
    sol_scene_free(scene);
    sol_scene_free(scene2);
    unlink(file);
    unlink(cut);
    unlink(box);
    unlink(other);
    rmdir(dir);
    printf("cache.c: %d checks, %d failures\n", checks, failures);
    return failures == 0 ? 0 : 1;
}
