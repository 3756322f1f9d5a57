/*
 * The C side of the .NET sensor parity test: reads a case file written by SolsticeTests.cs
 * (materials, meshes, sky, sensor options and rays, every number printed with 17 significant
 * digits), makes the same ABI calls in C and prints each sensor's lux and standard error with
 * %.17g, so the C# test can compare equal numbers. Usage: sensor_case CASE_FILE.
 *
 * Case file (whitespace-separated; a material's text runs to the end of its line):
 *   material <RADIANCE text>
 *   mesh <material index> <layer> <n_vertices> <n_triangles> <xyz...> <indices...>
 *   sky <kind> <lat> <lon> <utc> <month> <day> <hour> <dni> <dhi> <zenith> <ground>
 *   options <seed> <target_error> <absolute_error_lux> <time_budget_s> <max_bounces>
 *           <min_samples> <max_samples> <use_portals>
 *   rays <n> <x y z dx dy dz ...>
 * Output: "sensor <i> <lux> <std error>" per sensor; exit status 0 on success.
 */
#include "solstice.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *last_error(void) {
    static char buf[4096];
    sol_last_error(buf, sizeof buf);
    return buf;
}

static void die(const char *what, SolStatus s) {
    fprintf(stderr, "sensor_case: %s: %s: %s\n", what, sol_status_name(s), last_error());
    exit(1);
}

static void bad(const char *what) {
    fprintf(stderr, "sensor_case: bad case file at %s\n", what);
    exit(2);
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s CASE_FILE\n", argv[0]);
        return 2;
    }
    FILE *f = fopen(argv[1], "r");
    if (!f) {
        perror(argv[1]);
        return 2;
    }
    SolScene *scene = NULL;
    SolStatus s = sol_scene_new(&scene);
    if (s != SOL_OK) die("sol_scene_new", s);

    uint32_t materials[64];
    int n_materials = 0;
    SolSensorOptions options;
    sol_sensor_options_default(&options);
    double *rays = NULL, *lux = NULL, *se = NULL;
    size_t n_rays = 0;
    char word[64];
    while (fscanf(f, "%63s", word) == 1) {
        if (strcmp(word, "material") == 0) {
            char text[4096];
            if (!fgets(text, sizeof text, f) || n_materials == 64) bad("material");
            text[strcspn(text, "\n")] = '\0';
            s = sol_material_define(scene, text, &materials[n_materials]);
            if (s != SOL_OK) die("sol_material_define", s);
            n_materials++;
        } else if (strcmp(word, "mesh") == 0) {
            int material;
            unsigned layer, nv, nt;
            if (fscanf(f, "%d %u %u %u", &material, &layer, &nv, &nt) != 4) bad("mesh");
            if (material < 0 || material >= n_materials) bad("mesh material");
            double *xyz = malloc(sizeof(double) * 3 * (nv ? nv : 1));
            uint32_t *idx = malloc(sizeof(uint32_t) * 3 * (nt ? nt : 1));
            for (unsigned i = 0; i < 3 * nv; i++)
                if (fscanf(f, "%lf", &xyz[i]) != 1) bad("mesh vertices");
            for (unsigned i = 0; i < 3 * nt; i++)
                if (fscanf(f, "%u", &idx[i]) != 1) bad("mesh indices");
            uint32_t id;
            s = sol_mesh_add(scene, xyz, nv, idx, nt, materials[material], layer, &id);
            if (s != SOL_OK) die("sol_mesh_add", s);
            free(xyz);
            free(idx);
        } else if (strcmp(word, "sky") == 0) {
            SolSky sky;
            sol_sky_default(&sky);
            if (fscanf(f, "%u %lf %lf %lf %u %u %lf %lf %lf %lf %lf", &sky.kind, &sky.latitude,
                       &sky.longitude, &sky.utc_offset_hours, &sky.month, &sky.day, &sky.hour,
                       &sky.direct_normal_irradiance, &sky.diffuse_horizontal_irradiance,
                       &sky.zenith_radiance, &sky.ground_reflectance) != 11)
                bad("sky");
            s = sol_sky_set(scene, &sky);
            if (s != SOL_OK) die("sol_sky_set", s);
        } else if (strcmp(word, "options") == 0) {
            unsigned portals;
            if (fscanf(f, "%u %lf %lf %lf %u %u %u %u", &options.seed, &options.target_error,
                       &options.absolute_error_lux, &options.time_budget_s,
                       &options.max_diffuse_bounces, &options.min_samples, &options.max_samples,
                       &portals) != 8)
                bad("options");
            options.use_portals = (uint8_t)portals;
        } else if (strcmp(word, "rays") == 0) {
            if (fscanf(f, "%zu", &n_rays) != 1) bad("rays");
            rays = malloc(sizeof(double) * 6 * (n_rays ? n_rays : 1));
            for (size_t i = 0; i < 6 * n_rays; i++)
                if (fscanf(f, "%lf", &rays[i]) != 1) bad("ray values");
        } else {
            bad(word);
        }
    }
    fclose(f);

    lux = malloc(sizeof(double) * (n_rays ? n_rays : 1));
    se = malloc(sizeof(double) * (n_rays ? n_rays : 1));
    s = sol_sensors_compute(scene, rays, n_rays, &options, lux, se);
    if (s != SOL_OK) die("sol_sensors_compute", s);
    for (size_t i = 0; i < n_rays; i++) printf("sensor %zu %.17g %.17g\n", i, lux[i], se[i]);
    free(rays);
    free(lux);
    free(se);
    sol_scene_free(scene);
    return 0;
}
