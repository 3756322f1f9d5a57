/*
 * C client test of the annual ABI (weather, daylight coefficients, annual metrics, matrices),
 * compiled by tests/c_abi.rs against include/solstice.h and libsolstice.so, under ASan where it
 * works. Usage: annual REPO_ROOT. Exit status 0 = every check passed.
 */
#include "solstice.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int failures = 0;

#define CHECK(cond, ...)                                                                 \
    do {                                                                                 \
        if (!(cond)) {                                                                   \
            failures++;                                                                  \
            fprintf(stderr, "FAIL %s:%d: %s: ", __FILE__, __LINE__, #cond);              \
            fprintf(stderr, __VA_ARGS__);                                                \
            fprintf(stderr, " (last error: %s)\n", last_error());                       \
        }                                                                                \
    } while (0)

static const char *last_error(void) {
    static char buf[2048];
    sol_last_error(buf, sizeof buf);
    return buf;
}

static int progress_calls = 0;
static void on_progress(double fraction, void *user) {
    (void)user;
    if (fraction >= 0.0 && fraction <= 1.0) progress_calls++;
}

/* Cancels at the first progress report. */
static void cancel_now(double fraction, void *user) {
    (void)fraction;
    *(unsigned char *)user = 1;
}

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: annual REPO_ROOT\n");
        return 2;
    }
    char path[4096];
    SolScene *scene = NULL;
    CHECK(sol_scene_new(&scene) == SOL_OK, "scene");
    snprintf(path, sizeof path, "%s/samples/office/materials.rad", argv[1]);
    CHECK(sol_scene_load(scene, path) == SOL_OK, "materials");
    snprintf(path, sizeof path, "%s/samples/office/office.rad", argv[1]);
    CHECK(sol_scene_load(scene, path) == SOL_OK, "office");

    SolWeather *weather = NULL;
    CHECK(sol_weather_load("/nonexistent/x.epw", &weather) == SOL_STATUS_IO_ERROR && weather == NULL, "missing file");
    CHECK(strstr(last_error(), "x.epw") != NULL, "message names the file");
    snprintf(path, sizeof path, "%s/samples/office/weather/USA_NC_Greensboro.723170_TMY3.epw", argv[1]);
    CHECK(sol_weather_load(path, &weather) == SOL_OK, "weather");

    /* Four upward sensors from the window to the back of the room. */
    const double rays[] = {1.8, 0.7, 0.8, 0, 0, 1, 1.8, 2.5, 0.8, 0, 0, 1,
                           1.8, 4.5, 0.8, 0, 0, 1, 1.8, 7.5, 0.8, 0, 0, 1};
    SolAnnualOptions o;
    sol_annual_options_default(&o);
    CHECK(o.size == sizeof o && o.mf == 1, "defaults");
    o.samples = 256;
    o.sun_rays = 2;

    /* Daylight coefficients: 4 × 146 × 3. */
    SolMatrix *dc = NULL;
    CHECK(sol_annual_daylight_coefficients(scene, rays, 4, &o, on_progress, NULL, NULL, &dc) == SOL_OK, "dc");
    CHECK(progress_calls > 0, "progress reported");
    size_t rows = 0, cols = 0, ncomp = 0;
    CHECK(sol_matrix_shape(dc, &rows, &cols, &ncomp) == SOL_OK && rows == 4 && cols == 146 && ncomp == 3,
          "shape %zu %zu %zu", rows, cols, ncomp);
    float small[8];
    CHECK(sol_matrix_read(dc, small, 8) == SOL_STATUS_BUFFER_TOO_SMALL, "too small");
    float *values = malloc(rows * cols * ncomp * sizeof *values);
    CHECK(sol_matrix_read(dc, values, rows * cols * ncomp) == SOL_OK, "read");
    /* The window sensor sees sky: its coefficients sum to a fraction of pi. */
    double sum = 0;
    for (size_t p = 0; p < cols; p++) sum += values[p * 3 + 1];
    CHECK(sum > 0.05 && sum < 3.2, "window sensor DC sum %g", sum);
    free(values);
    CHECK(sol_matrix_save(dc, "/tmp/solstice-c-annual-dc.mtx", 7) == SOL_STATUS_INVALID_ARGUMENT, "bad format");
    CHECK(sol_matrix_save(dc, "/tmp/solstice-c-annual-dc.mtx", SOL_MATRIX_FLOAT) == SOL_OK, "save");
    SolMatrix *again = NULL;
    CHECK(sol_matrix_load("/tmp/solstice-c-annual-dc.mtx", &again) == SOL_OK, "load");
    CHECK(sol_matrix_shape(again, &rows, &cols, &ncomp) == SOL_OK && rows == 4 && cols == 146, "reloaded shape");
    sol_matrix_free(again);
    sol_matrix_free(dc);
    CHECK(sol_matrix_shape(dc, &rows, &cols, &ncomp) == SOL_STATUS_INVALID_ARGUMENT, "freed matrix rejected");
    sol_matrix_free(dc); /* not alive: a no-op */
    remove("/tmp/solstice-c-annual-dc.mtx");

    /* The whole year. */
    SolAnnualMetrics m;
    memset(&m, 0, sizeof m);
    m.size = sizeof m;
    double da[4];
    uint32_t ase[4];
    SolMatrix *hourly = NULL;
    CHECK(sol_annual_metrics(scene, rays, 4, weather, &o, NULL, NULL, NULL, &m, da, ase, &hourly) == SOL_OK, "annual");
    CHECK(m.occupied_hours == 3650, "occupied hours %u", m.occupied_hours);
    CHECK(m.sda >= 0 && m.sda <= 100 && m.ase >= 0 && m.ase <= 100, "sda %g ase %g", m.sda, m.ase);
    CHECK(fabs(m.udi_low + m.udi_mid + m.udi_up - 100.0) < 1e-6, "udi sums to 100");
    CHECK(da[0] > da[3], "DA falls from the window (%g) to the back (%g)", da[0], da[3]);
    CHECK(ase[0] >= ase[3], "ASE hours fall from the window");
    CHECK(sol_matrix_shape(hourly, &rows, &cols, &ncomp) == SOL_OK && rows == 4 && cols == 8760 && ncomp == 1,
          "hourly %zu %zu %zu", rows, cols, ncomp);
    sol_matrix_free(hourly);

    /* Cancellation, bad input. */
    unsigned char cancel = 0;
    SolMatrix *none = NULL;
    CHECK(sol_annual_daylight_coefficients(scene, rays, 4, &o, cancel_now, &cancel, &cancel, &none) == SOL_STATUS_CANCELLED && none == NULL,
          "cancelled");
    const double bad[] = {1.8, 0.7, NAN, 0, 0, 1};
    CHECK(sol_annual_daylight_coefficients(scene, bad, 1, &o, NULL, NULL, NULL, &none) == SOL_STATUS_INVALID_ARGUMENT, "NaN");
    CHECK(strstr(last_error(), "rays[2]") != NULL, "names the value");
    CHECK(sol_annual_daylight_coefficients(scene, NULL, 1, &o, NULL, NULL, NULL, &none) == SOL_STATUS_NULL_ARGUMENT, "NULL rays");
    SolAnnualOptions wrong = o;
    wrong.size = 8;
    CHECK(sol_annual_daylight_coefficients(scene, rays, 1, &wrong, NULL, NULL, NULL, &none) == SOL_STATUS_INVALID_ARGUMENT, "size");
    wrong = o;
    wrong.mf = 0;
    CHECK(sol_annual_daylight_coefficients(scene, rays, 1, &wrong, NULL, NULL, NULL, &none) == SOL_STATUS_INVALID_ARGUMENT, "mf");
    CHECK(sol_annual_metrics(scene, rays, 4, NULL, &o, NULL, NULL, NULL, &m, NULL, NULL, NULL) == SOL_STATUS_NULL_ARGUMENT, "NULL weather");
    SolAnnualMetrics short_m = m;
    short_m.size = 4;
    CHECK(sol_annual_metrics(scene, rays, 4, weather, &o, NULL, NULL, NULL, &short_m, NULL, NULL, NULL) == SOL_STATUS_INVALID_ARGUMENT, "metrics size");

    sol_weather_free(weather);
    CHECK(sol_annual_metrics(scene, rays, 4, weather, &o, NULL, NULL, NULL, &m, NULL, NULL, NULL) == SOL_STATUS_INVALID_ARGUMENT, "freed weather");
    sol_weather_free(NULL);
    sol_matrix_free(NULL);
    sol_scene_free(scene);
    if (failures) {
        fprintf(stderr, "annual.c: %d failure(s)\n", failures);
        return 1;
    }
    printf("annual.c: all checks passed\n");
    return 0;
}
