/*
 * C client test of the Solstice sensor ABI, compiled by tests/c_abi.rs with gcc against
 * include/solstice.h and the built libsolstice.so (under AddressSanitizer where it works, else
 * run under valgrind). Usage: sensors REPO_ROOT. Exit status 0 = every check passed.
 */
#define _GNU_SOURCE
#include "solstice.h"

#include <math.h>
#include <pthread.h>
#include <stdarg.h>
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

/* Expect `call` to return `status`; print the last error on mismatch. */
#define CHECK_STATUS(call, status)                                                      \
    do {                                                                                \
        SolStatus s_ = (call);                                                          \
        CHECK(s_ == (status), "%s returned %s (expected %s); last error: %s", #call,    \
              sol_status_name(s_), sol_status_name(status), last_error());              \
    } while (0)

static const double PI = 3.14159265358979323846;

/* LeakSanitizer (the AddressSanitizer run) reads this: Mesa's Vulkan drivers (lavapipe, loaded by
   sol_engine_info and SOL_ENGINE_GPU) keep a few allocations until exit, which are not ours. */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void) {
    return "leak:libvulkan_lvp.so\nleak:libvulkan.so\nleak:libvulkan_radeon.so\nleak:libvulkan_intel.so\n";
}

/* The calling thread's last error, in a static buffer (size query first, as a host would). */
static const char *last_error(void) {
    static char buf[2048];
    size_t need = sol_last_error(NULL, 0);
    size_t got = sol_last_error(buf, sizeof buf);
    if (got != need) {
        snprintf(buf, sizeof buf, "<sol_last_error length changed %zu -> %zu>", need, got);
    }
    return buf;
}

static int contains(const char *haystack, const char *needle) {
    return strstr(haystack, needle) != NULL;
}

static int near(double value, double expect, double rel) {
    return isfinite(value) && fabs(value - expect) <= rel * fabs(expect);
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

static void join(char *out, size_t n, const char *dir, const char *name) {
    snprintf(out, n, "%s/%s", dir, name);
}

/* ---------------------------------------------------------------------------------------- */

static void test_versions_and_names(void) {
    uint32_t abi = sol_abi_version();
    CHECK((abi >> 16) == SOL_ABI_VERSION_MAJOR, "ABI major %u, header %u", abi >> 16,
          SOL_ABI_VERSION_MAJOR);
    CHECK((long)(abi & 0xFFFF) >= (long)SOL_ABI_VERSION_MINOR, "ABI minor %u", abi & 0xFFFF);
    const char *v = sol_version();
    CHECK(v != NULL && strncmp(v, "solstice ", 9) == 0, "version '%s'", v ? v : "(null)");

    static const struct {
        SolStatus status;
        const char *name;
    } names[] = {
        {SOL_OK, "SOL_OK"},
        {SOL_STATUS_NULL_ARGUMENT, "SOL_STATUS_NULL_ARGUMENT"},
        {SOL_STATUS_INVALID_ARGUMENT, "SOL_STATUS_INVALID_ARGUMENT"},
        {SOL_STATUS_PARSE_ERROR, "SOL_STATUS_PARSE_ERROR"},
        {SOL_STATUS_IO_ERROR, "SOL_STATUS_IO_ERROR"},
        {SOL_STATUS_UNSUPPORTED, "SOL_STATUS_UNSUPPORTED"},
        {SOL_STATUS_CANCELLED, "SOL_STATUS_CANCELLED"},
        {SOL_STATUS_BUFFER_TOO_SMALL, "SOL_STATUS_BUFFER_TOO_SMALL"},
        {SOL_STATUS_PANIC, "SOL_STATUS_PANIC"},
        {SOL_STATUS_GPU_ERROR, "SOL_STATUS_GPU_ERROR"},
        {-1, "unknown status"},
        {12345, "unknown status"},
    };
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        const char *got = sol_status_name(names[i].status);
        CHECK(got != NULL && strcmp(got, names[i].name) == 0, "sol_status_name(%d) = '%s'",
              names[i].status, got ? got : "(null)");
    }

    /* The values are ABI: never renumbered. */
    CHECK(SOL_OK == 0 && SOL_STATUS_NULL_ARGUMENT == 1 && SOL_STATUS_INVALID_ARGUMENT == 2 &&
              SOL_STATUS_PARSE_ERROR == 3 && SOL_STATUS_IO_ERROR == 4 &&
              SOL_STATUS_UNSUPPORTED == 5 && SOL_STATUS_CANCELLED == 6 &&
              SOL_STATUS_BUFFER_TOO_SMALL == 7 && SOL_STATUS_PANIC == 8 &&
              SOL_STATUS_GPU_ERROR == 9,
          "status values changed");
    CHECK(sizeof(SolStatus) == 4, "SolStatus is %zu bytes", sizeof(SolStatus));
}

static void test_last_error_and_null_arguments(void) {
    /* Nothing has failed yet on this thread. */
    char buf[64];
    memset(buf, 'x', sizeof buf);
    CHECK(sol_last_error(NULL, 0) == 0, "fresh thread has an error");
    CHECK(sol_last_error(buf, sizeof buf) == 0 && buf[0] == '\0', "fresh thread: '%s'", buf);

    CHECK_STATUS(sol_scene_new(NULL), SOL_STATUS_NULL_ARGUMENT);
    const char *expect = "sol_scene_new: argument 'out' is NULL";
    size_t need = sol_last_error(NULL, 0);
    CHECK(need == strlen(expect), "need %zu", need);
    char *full = malloc(need + 1);
    CHECK(sol_last_error(full, need + 1) == need && strcmp(full, expect) == 0, "'%s'", full);
    free(full);

    /* Truncation: always NUL-terminated, never past len, returns the full length. */
    char small[8];
    memset(small, 'x', sizeof small);
    CHECK(sol_last_error(small, 5) == need, "truncated call length");
    CHECK(strcmp(small, "sol_") == 0 && small[5] == 'x', "truncated '%.8s'", small);
    CHECK(sol_last_error(small, 1) == need && small[0] == '\0', "len 1");

    /* _free(NULL) is a no-op; NULL handles give a status, never a crash. */
    sol_scene_free(NULL);
    sol_sensor_options_default(NULL);
    CHECK_STATUS(sol_scene_load(NULL, "x.rad"), SOL_STATUS_NULL_ARGUMENT);
    CHECK(contains(last_error(), "'scene'"), "%s", last_error());
    double ray[6] = {0, 0, 0, 0, 0, 1}, lux = -1;
    CHECK_STATUS(sol_sensors_compute(NULL, ray, 1, NULL, &lux, NULL), SOL_STATUS_NULL_ARGUMENT);
    CHECK(contains(last_error(), "sol_sensors_compute") && contains(last_error(), "'scene'"), "%s",
          last_error());
    CHECK(lux == -1, "output written on failure");
}

static void *thread_body(void *arg) {
    (void)arg;
    /* The main thread's last error is not visible here. */
    long ok = sol_last_error(NULL, 0) == 0;
    ok = ok && sol_scene_load(NULL, NULL) == SOL_STATUS_NULL_ARGUMENT;
    ok = ok && contains(last_error(), "sol_scene_load");
    return (void *)ok;
}

static void test_thread_local_error(void) {
    CHECK_STATUS(sol_scene_new(NULL), SOL_STATUS_NULL_ARGUMENT);
    pthread_t t;
    void *ok = NULL;
    CHECK(pthread_create(&t, NULL, thread_body, NULL) == 0, "pthread_create");
    pthread_join(t, &ok);
    CHECK(ok == (void *)1, "thread-local last error");
    CHECK(contains(last_error(), "sol_scene_new"), "main thread's error changed: %s", last_error());
}

/* Uniform sky of zenith brightness L = 10 W/sr/m2 (samples/office/sky_uniform.rad) with no
 * geometry: an upward sensor gets E = pi * L * 179 lux; a downward one sees the ground glow
 * (brightness 0.2 * pi * L / pi = 2) and gets pi * 2 * 179 lux. A black disc of radius r at height
 * h above an upward sensor hides a view factor r^2 / (h^2 + r^2): with r = h it halves E. */
static void test_analytic(const char *root, const char *tmp) {
    char sky[1024], disc[1024];
    join(sky, sizeof sky, root, "samples/office/sky_uniform.rad");
    join(disc, sizeof disc, tmp, "disc.rad");
    write_file(disc,
               "void plastic black\n0\n0\n5 0 0 0 0 0\n\n"
               "black ring disc\n0\n0\n8 0 0 1  0 0 -1  0 1\n");

    SolSensorOptions o;
    sol_sensor_options_default(&o);
    CHECK(o.size == sizeof(SolSensorOptions) && sizeof(SolSensorOptions) == 64 && o.cache == NULL, "size %u", o.size);
    CHECK(o.engine == SOL_ENGINE_CPU && o.cache_validation_sensors == 24, "engine %u", o.engine);
    CHECK(o.max_diffuse_bounces == 0xFFFFFFFFu && o.use_portals == 1, "defaults");
    CHECK(o.engine == SOL_ENGINE_CPU, "default engine %u", o.engine);
    o.target_error = 0.005;

    const double E = PI * 10.0 * 179.0;
    SolScene *scene = NULL;
    CHECK_STATUS(sol_scene_new(&scene), SOL_OK);
    CHECK_STATUS(sol_scene_load(scene, sky), SOL_OK);
    double rays[3 * 6] = {
        0, 0, 0, 0, 0, 1,    /* up */
        5, -3, 2, 0, 0, -7,  /* down (direction not normalised) */
        1, 1, 1, 0, 0, 2,    /* up, elsewhere */
    };
    double lux[3] = {-1, -1, -1}, se[3] = {-1, -1, -1};
    CHECK_STATUS(sol_sensors_compute(scene, rays, 3, &o, lux, se), SOL_OK);
    CHECK(near(lux[0], E, 0.03), "up: %f lux, expected %f", lux[0], E);
    CHECK(near(lux[1], PI * 2.0 * 179.0, 0.04), "down: %f lux, expected %f", lux[1], PI * 2 * 179.0);
    CHECK(near(lux[2], E, 0.03), "up: %f lux, expected %f", lux[2], E);
    for (int i = 0; i < 3; i++) {
        CHECK(isfinite(se[i]) && se[i] >= 0 && se[i] < 0.02 * lux[i], "std error %f", se[i]);
    }

    /* Same seed, same result (and std_error_out may be NULL). */
    double again = -1;
    CHECK_STATUS(sol_sensors_compute(scene, rays, 1, &o, &again, NULL), SOL_OK);
    CHECK(again == lux[0], "not reproducible: %.17g vs %.17g", again, lux[0]);

    /* Luminance along rays: the uniform sky is 10 W/sr/m2 everywhere (1790 cd/m2), the ground
     * glow 2 W/sr/m2 (358 cd/m2); the output's name is in the message for a NULL one. */
    double cd[2] = {-1, -1}, cd_se[2] = {-1, -1};
    CHECK_STATUS(sol_rays_luminance(scene, rays, 2, &o, cd, cd_se), SOL_OK);
    CHECK(near(cd[0], 1790.0, 1e-4), "sky luminance %f cd/m2, expected 1790", cd[0]);
    CHECK(near(cd[1], 358.0, 1e-4), "ground luminance %f cd/m2, expected 358", cd[1]);
    CHECK(isfinite(cd_se[0]) && cd_se[0] >= 0 && cd_se[0] < 1e-3 * cd[0], "luminance std error %f", cd_se[0]);
    CHECK_STATUS(sol_rays_luminance(scene, rays, 1, &o, NULL, NULL), SOL_STATUS_NULL_ARGUMENT);
    CHECK(contains(last_error(), "sol_rays_luminance") && contains(last_error(), "cd_out"), "%s", last_error());

    /* Add the disc: the cached prepared scene must be rebuilt. */
    CHECK_STATUS(sol_scene_load(scene, disc), SOL_OK);
    double half = -1;
    CHECK_STATUS(sol_sensors_compute(scene, rays, 1, &o, &half, NULL), SOL_OK);
    CHECK(near(half, E / 2.0, 0.04), "under the disc: %f lux, expected %f", half, E / 2.0);

    /* No diffuse bounce (-ab 0) and no portals are accepted. As in RADIANCE, a glow sky is
     * ambient light, not a direct source, so -ab 0 sees at most the one-bounce value. */
    o.max_diffuse_bounces = 0;
    o.use_portals = 0;
    o.time_budget_s = 10.0;
    double direct = -1;
    CHECK_STATUS(sol_sensors_compute(scene, rays, 1, &o, &direct, NULL), SOL_OK);
    CHECK(isfinite(direct) && direct >= 0 && direct <= 1.04 * E / 2.0, "-ab 0: %f lux", direct);
    sol_scene_free(scene);
}

static void test_office(const char *root) {
    const char *files[] = {"samples/office/materials.rad", "samples/office/office.rad",
                           "samples/office/sky_uniform.rad"};
    SolScene *scene = NULL;
    CHECK_STATUS(sol_scene_new(&scene), SOL_OK);
    for (int i = 0; i < 3; i++) {
        char path[1024];
        join(path, sizeof path, root, files[i]);
        CHECK_STATUS(sol_scene_load(scene, path), SOL_OK);
    }
    /* Desk-height sensors from near the window to the back of the room, plus one facing the
     * window. */
    double rays[] = {
        1.8, 0.5, 0.8, 0, 0, 1,
        1.8, 2.5, 0.8, 0, 0, 1,
        1.8, 5.0, 0.8, 0, 0, 1,
        1.8, 7.8, 0.8, 0, 0, 1,
        1.8, 4.0, 1.2, 0, -1, 0,
    };
    enum { N = sizeof rays / sizeof rays[0] / 6 };
    double lux[N], se[N];
    SolSensorOptions o;
    sol_sensor_options_default(&o);
    o.time_budget_s = 20.0;
    CHECK_STATUS(sol_sensors_compute(scene, rays, N, &o, lux, se), SOL_OK);
    const double outdoor = PI * 10.0 * 179.0;
    for (int i = 0; i < N; i++) {
        printf("office sensor %d: %.1f lux (std error %.1f)\n", i, lux[i], se[i]);
        CHECK(isfinite(lux[i]) && lux[i] > 1.0 && lux[i] < outdoor, "sensor %d: %f lux", i, lux[i]);
        CHECK(isfinite(se[i]) && se[i] >= 0 && se[i] <= 0.05 * lux[i] + 1.0, "sensor %d: se %f", i,
              se[i]);
    }
    /* Daylight falls off with depth in a side-lit room. */
    CHECK(lux[0] > lux[1] && lux[1] > lux[3], "no fall-off: %f %f %f", lux[0], lux[1], lux[3]);
    sol_scene_free(scene);
}

/* sol_engine_info sizes like sol_last_error; SOL_ENGINE_GPU runs or fails with a GPU status naming
   what is missing; SOL_ENGINE_AUTO always runs (on the CPU engine without a hardware GPU). */
static void test_engines(const char *root) {
    size_t need = sol_engine_info(NULL, 0);
    CHECK(need > 0, "sol_engine_info length %zu", need);
    char *info = malloc(need + 1);
    CHECK(info && sol_engine_info(info, need + 1) == need && strlen(info) == need, "sol_engine_info text");
    CHECK(contains(info, "auto: "), "engine info: '%s'", info);
    int no_adapter = contains(info, "no GPU adapter");
    char small[8];
    CHECK(sol_engine_info(small, sizeof small) == need && strlen(small) == sizeof small - 1, "truncated");

    char sky[1024];
    join(sky, sizeof sky, root, "samples/office/sky_uniform.rad");
    SolScene *scene = NULL;
    CHECK_STATUS(sol_scene_new(&scene), SOL_OK);
    CHECK_STATUS(sol_scene_load(scene, sky), SOL_OK);
    double rays[6] = {0, 0, 0, 0, 0, 1};
    double lux = -1, se = -1;
    const double E = PI * 10.0 * 179.0;
    SolSensorOptions o;
    sol_sensor_options_default(&o);
    o.target_error = 0.02;
    o.engine = SOL_ENGINE_AUTO;
    CHECK_STATUS(sol_sensors_compute(scene, rays, 1, &o, &lux, &se), SOL_OK);
    CHECK(near(lux, E, 0.08), "auto: %f lux, expected %f", lux, E);
    o.engine = SOL_ENGINE_GPU;
    SolStatus s = sol_sensors_compute(scene, rays, 1, &o, &lux, &se);
    if (no_adapter) {
        CHECK(s == SOL_STATUS_GPU_ERROR && contains(last_error(), "no GPU adapter"), "gpu without adapter: %d '%s'",
              s, last_error());
    } else {
        CHECK(s == SOL_OK && near(lux, E, 0.08), "gpu: status %d, %f lux ('%s')", s, lux, last_error());
    }
    o.engine = 3;
    CHECK_STATUS(sol_sensors_compute(scene, rays, 1, &o, &lux, &se), SOL_STATUS_INVALID_ARGUMENT);
    CHECK(contains(last_error(), "options->engine is 3"), "'%s'", last_error());
    sol_scene_free(scene);
    free(info);
}

static void test_invalid_inputs(const char *root, const char *tmp) {
    char sky[1024], bad[1024], unknown[1024];
    join(sky, sizeof sky, root, "samples/office/sky_uniform.rad");
    join(bad, sizeof bad, tmp, "bad.rad");
    join(unknown, sizeof unknown, tmp, "scene.xyz");
    /* A black roof (it would darken the sensor) followed by a malformed polygon. */
    write_file(bad,
               "void plastic black\n0\n0\n5 0 0 0 0 0\n\n"
               "black polygon roof\n0\n0\n12 -50 -50 1  50 -50 1  50 50 1  -50 50 1\n\n"
               "black polygon broken\n0\n0\n7 0 0 0 1 0\n");
    write_file(unknown, "void plastic x\n0\n0\n5 0 0 0 0 0\n");

    SolScene *scene = NULL;
    CHECK_STATUS(sol_scene_new(&scene), SOL_OK);
    CHECK_STATUS(sol_scene_load(scene, sky), SOL_OK);
    double ray[6] = {0, 0, 0, 0, 0, 1};
    double before = -1;
    CHECK_STATUS(sol_sensors_compute(scene, ray, 1, NULL, &before, NULL), SOL_OK);
    CHECK(before > 1000, "sky: %f", before);

    /* Loads that fail leave the scene unchanged. */
    CHECK_STATUS(sol_scene_load(scene, bad), SOL_STATUS_PARSE_ERROR);
    CHECK(contains(last_error(), "bad.rad"), "parse error names the file: %s", last_error());
    CHECK_STATUS(sol_scene_load(scene, "/nonexistent/solstice/scene.rad"), SOL_STATUS_IO_ERROR);
    CHECK(contains(last_error(), "/nonexistent/solstice/scene.rad"), "%s", last_error());
    CHECK_STATUS(sol_scene_load(scene, unknown), SOL_STATUS_INVALID_ARGUMENT);
    CHECK(contains(last_error(), ".xyz"), "%s", last_error());
    CHECK_STATUS(sol_scene_load(scene, "bad\xff\xfe.rad"), SOL_STATUS_INVALID_ARGUMENT);
    CHECK(contains(last_error(), "UTF-8") && contains(last_error(), "'path'"), "%s", last_error());
    CHECK_STATUS(sol_scene_load(scene, ""), SOL_STATUS_INVALID_ARGUMENT);
    CHECK_STATUS(sol_scene_load(scene, NULL), SOL_STATUS_NULL_ARGUMENT);
    CHECK(contains(last_error(), "'path'"), "%s", last_error());
    double after = -1;
    CHECK_STATUS(sol_sensors_compute(scene, ray, 1, NULL, &after, NULL), SOL_OK);
    CHECK(after == before, "a failed load changed the scene: %.17g vs %.17g", after, before);

    /* Bad rays: outputs are not written. */
    double lux[2] = {-1, -1}, se[2] = {-1, -1};
    double nan_ray[12] = {0, 0, 0, 0, 0, 1, 0, 0, NAN, 0, 0, 1};
    CHECK_STATUS(sol_sensors_compute(scene, nan_ray, 2, NULL, lux, se), SOL_STATUS_INVALID_ARGUMENT);
    CHECK(contains(last_error(), "rays[8]") && contains(last_error(), "sensor 1"), "%s", last_error());
    double inf_ray[6] = {0, 0, 0, INFINITY, 0, 1};
    CHECK_STATUS(sol_sensors_compute(scene, inf_ray, 1, NULL, lux, se), SOL_STATUS_INVALID_ARGUMENT);
    CHECK(contains(last_error(), "dx"), "%s", last_error());
    double zero_ray[12] = {0, 0, 0, 0, 0, 1, 1, 2, 3, 0, 0, 0};
    CHECK_STATUS(sol_sensors_compute(scene, zero_ray, 2, NULL, lux, se), SOL_STATUS_INVALID_ARGUMENT);
    CHECK(contains(last_error(), "direction of sensor 1"), "%s", last_error());
    CHECK(lux[0] == -1 && lux[1] == -1 && se[0] == -1 && se[1] == -1, "outputs written on failure");
    CHECK_STATUS(sol_sensors_compute(scene, NULL, 1, NULL, lux, se), SOL_STATUS_NULL_ARGUMENT);
    CHECK(contains(last_error(), "'rays'"), "%s", last_error());
    CHECK_STATUS(sol_sensors_compute(scene, ray, 1, NULL, NULL, se), SOL_STATUS_NULL_ARGUMENT);
    CHECK(contains(last_error(), "'lux_out'"), "%s", last_error());
    CHECK_STATUS(sol_sensors_compute(scene, ray, (size_t)-1, NULL, lux, se),
                 SOL_STATUS_INVALID_ARGUMENT);
    /* n = 0 with NULL arrays is a successful no-op. */
    CHECK_STATUS(sol_sensors_compute(scene, NULL, 0, NULL, NULL, NULL), SOL_OK);

    /* Options: too small a size, bad values; a larger (newer) struct is accepted. */
    SolSensorOptions o;
    sol_sensor_options_default(&o);
    o.size = 4;
    CHECK_STATUS(sol_sensors_compute(scene, ray, 1, &o, lux, se), SOL_STATUS_INVALID_ARGUMENT);
    CHECK(contains(last_error(), "options->size"), "%s", last_error());
    sol_sensor_options_default(&o);
    o.target_error = NAN;
    CHECK_STATUS(sol_sensors_compute(scene, ray, 1, &o, lux, se), SOL_STATUS_INVALID_ARGUMENT);
    CHECK(contains(last_error(), "options->target_error"), "%s", last_error());
    sol_sensor_options_default(&o);
    o.time_budget_s = -1;
    CHECK_STATUS(sol_sensors_compute(scene, ray, 1, &o, lux, se), SOL_STATUS_INVALID_ARGUMENT);
    CHECK(contains(last_error(), "options->time_budget_s"), "%s", last_error());
    sol_sensor_options_default(&o);
    o.use_portals = 2;
    CHECK_STATUS(sol_sensors_compute(scene, ray, 1, &o, lux, se), SOL_STATUS_INVALID_ARGUMENT);
    CHECK(contains(last_error(), "options->use_portals"), "%s", last_error());
    CHECK(lux[0] == -1 && se[0] == -1, "outputs written on failure");

    struct {
        SolSensorOptions v1;
        double future_field[4];
    } newer;
    memset(&newer, 0x7f, sizeof newer);
    sol_sensor_options_default(&newer.v1);
    newer.v1.size = sizeof newer;
    CHECK_STATUS(sol_sensors_compute(scene, ray, 1, &newer.v1, lux, se), SOL_OK);
    CHECK(lux[0] == before && se[0] >= 0, "larger options struct: %f", lux[0]);

    sol_scene_free(scene);
}

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: %s REPO_ROOT\n", argv[0]);
        return 2;
    }
    const char *root = argv[1];
    char tmp[] = "/tmp/solstice-c-abi-XXXXXX";
    if (!mkdtemp(tmp)) {
        perror("mkdtemp");
        return 2;
    }
    printf("%s, ABI %u.%u\n", sol_version(), sol_abi_version() >> 16, sol_abi_version() & 0xFFFF);

    test_versions_and_names();
    test_last_error_and_null_arguments();
    test_thread_local_error();
    test_analytic(root, tmp);
    test_office(root);
    test_engines(root);
    test_invalid_inputs(root, tmp);

    char path[1024];
    join(path, sizeof path, tmp, "disc.rad");
    unlink(path);
    join(path, sizeof path, tmp, "bad.rad");
    unlink(path);
    join(path, sizeof path, tmp, "scene.xyz");
    unlink(path);
    rmdir(tmp);

    printf("%d checks, %d failures\n", checks, failures);
    return failures == 0 ? 0 : 1;
}
