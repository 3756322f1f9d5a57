/*
 * C client test of the Solstice scene-editing and session ABI, compiled by tests/c_abi.rs with
 * gcc against include/solstice.h and the built libsolstice.so (under AddressSanitizer where it
 * works, else valgrind). Usage: session REPO_ROOT. Exit status 0 = every check passed.
 *
 * Covers: loading the sample office; every edit (mesh add/replace/transform/material/remove,
 * layer toggle, sky set) and its version bump; a session stepped with a budget, its RGBA8 and
 * radiance images, glare with regions, save_hdr; NULL and invalid inputs for every function
 * (status and that the last error names the argument); struct `size` fields too small or
 * larger than this header's; unknown enum values; NaN vertices; indices out of range; freed
 * handles passed back (the library's registry of live handles rejects them before any
 * dereference, so ASan stays clean); _free(NULL).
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

/* Expect `call` to return `status`; print the last error on mismatch. */
#define CHECK_STATUS(call, status)                                                      \
    do {                                                                                \
        SolStatus s_ = (call);                                                          \
        CHECK(s_ == (status), "%s returned %s (expected %s); last error: %s", #call,    \
              sol_status_name(s_), sol_status_name(status), last_error());              \
    } while (0)

/* Expect `call` to fail with `status` and a last error that contains `fragment` (the function
 * or argument it names). */
#define CHECK_ERR(call, status, fragment)                                               \
    do {                                                                                \
        SolStatus s_ = (call);                                                          \
        CHECK(s_ == (status), "%s returned %s (expected %s); last error: %s", #call,    \
              sol_status_name(s_), sol_status_name(status), last_error());              \
        CHECK(contains(last_error(), fragment), "%s: last error '%s' lacks '%s'", #call, \
              last_error(), fragment);                                                  \
    } while (0)

/* The calling thread's last error, in a static buffer. */
static const char *last_error(void) {
    static char buf[2048];
    sol_last_error(buf, sizeof buf);
    return buf;
}

static int contains(const char *haystack, const char *needle) {
    return strstr(haystack, needle) != NULL;
}

static void join(char *out, size_t n, const char *dir, const char *name) {
    snprintf(out, n, "%s/%s", dir, name);
}

/* The whole file as a NUL-terminated string (malloc'ed), or NULL. */
static char *read_file(const char *path, size_t *len) {
    FILE *f = fopen(path, "rb");
    if (!f) {
        return NULL;
    }
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = malloc((size_t)n + 1);
    size_t got = fread(buf, 1, (size_t)n, f);
    buf[got] = '\0';
    fclose(f);
    if (len) {
        *len = got;
    }
    return buf;
}

static uint64_t version_of(const SolScene *scene) {
    uint64_t v = 0;
    CHECK_STATUS(sol_scene_version(scene, &v), SOL_OK);
    return v;
}

/* An axis-aligned box: 8 vertices, 12 triangles, faces outward. */
static void box_mesh(double cx, double cy, double cz, double h, double xyz[24], uint32_t idx[36]) {
    for (int i = 0; i < 8; i++) {
        xyz[3 * i + 0] = cx + ((i & 1) ? h : -h);
        xyz[3 * i + 1] = cy + ((i & 2) ? h : -h);
        xyz[3 * i + 2] = cz + ((i & 4) ? h : -h);
    }
    static const uint32_t faces[36] = {
        0, 2, 1, 1, 2, 3, /* z- */ 4, 5, 6, 5, 7, 6, /* z+ */
        0, 1, 4, 1, 5, 4, /* y- */ 2, 6, 3, 3, 6, 7, /* y+ */
        0, 4, 2, 2, 4, 6, /* x- */ 1, 3, 5, 3, 7, 5, /* x+ */
    };
    memcpy(idx, faces, sizeof faces);
}

static const double IDENTITY[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

static SolScene *load_office(const char *root) {
    static const char *files[] = {"samples/office/materials.rad", "samples/office/office.rad",
                                  "samples/office/sky_clear.rad"};
    SolScene *scene = NULL;
    CHECK_STATUS(sol_scene_new(&scene), SOL_OK);
    uint64_t before = version_of(scene);
    for (int i = 0; i < 3; i++) {
        char path[1024];
        join(path, sizeof path, root, files[i]);
        CHECK_STATUS(sol_scene_load(scene, path), SOL_OK);
        uint64_t after = version_of(scene);
        CHECK(after > before, "load of %s: version %llu -> %llu", files[i],
              (unsigned long long)before, (unsigned long long)after);
        before = after;
    }
    return scene;
}

/* ---------------------------------------------------------------------------------------- */

/* Every edit succeeds on valid input and bumps the version by one; a failed edit changes
 * nothing. */
static void test_edits(const char *root) {
    SolScene *scene = load_office(root);
    uint32_t wall = 12345, red = 12345, grey = 0;
    CHECK_STATUS(sol_material_find(scene, "wall", &wall), SOL_OK);
    CHECK(wall != 12345, "sol_material_find did not write the id");
    uint64_t v = version_of(scene);
    CHECK_STATUS(sol_material_define(scene, "void plastic red 0 0 5 .6 .1 .1 0 0", &red), SOL_OK);
    CHECK(version_of(scene) == v + 1, "define bumps the version");
    CHECK_STATUS(sol_material_find(scene, "red", &grey), SOL_OK);
    CHECK(grey == red, "find after define: %u vs %u", grey, red);

    double xyz[24];
    uint32_t idx[36];
    box_mesh(2.5, 5.0, 1.0, 0.2, xyz, idx);
    uint32_t mesh = 777;
    v = version_of(scene);
    CHECK_STATUS(sol_mesh_add(scene, xyz, 8, idx, 12, red, 5, &mesh), SOL_OK);
    CHECK(mesh != 777, "mesh id not written");
    CHECK(version_of(scene) == v + 1, "add bumps the version");
    box_mesh(2.5, 5.0, 1.0, 0.3, xyz, idx);
    CHECK_STATUS(sol_mesh_replace(scene, mesh, xyz, 8, idx, 12), SOL_OK);
    CHECK(version_of(scene) == v + 2, "replace bumps the version");
    double move[16] = {0, -1, 0, 1.0, 1, 0, 0, -0.5, 0, 0, 1, 0.2, 0, 0, 0, 1};
    CHECK_STATUS(sol_mesh_set_transform(scene, mesh, move), SOL_OK);
    CHECK(version_of(scene) == v + 3, "transform bumps the version");
    CHECK_STATUS(sol_mesh_set_material(scene, mesh, wall), SOL_OK);
    CHECK(version_of(scene) == v + 4, "material bumps the version");
    CHECK_STATUS(sol_layer_set_visible(scene, 5, 0), SOL_OK);
    CHECK(version_of(scene) == v + 5, "hiding bumps the version");
    CHECK_STATUS(sol_layer_set_visible(scene, 5, 0), SOL_OK);
    CHECK(version_of(scene) == v + 5, "hiding a hidden layer changes nothing");
    CHECK_STATUS(sol_layer_set_visible(scene, 5, 1), SOL_OK);
    CHECK(version_of(scene) == v + 6, "showing bumps the version");
    CHECK_STATUS(sol_layer_set_visible(scene, 4000000000u, 1), SOL_OK); /* any layer number */

    SolSky sky;
    sol_sky_default(&sky);
    CHECK(sky.size == sizeof(SolSky) && sky.kind == SOL_SKY_CIE_CLEAR_SUN, "sky defaults");
    sky.kind = SOL_SKY_PEREZ;
    sky.hour = 10;
    sky.direct_normal_irradiance = 800;
    sky.diffuse_horizontal_irradiance = 100;
    CHECK_STATUS(sol_sky_set(scene, &sky), SOL_OK);
    CHECK(version_of(scene) == v + 7, "sky bumps the version");
    for (uint32_t k = SOL_SKY_CIE_CLEAR_SUN; k <= SOL_SKY_UNIFORM; k++) {
        sky.kind = k;
        CHECK_STATUS(sol_sky_set(scene, &sky), SOL_OK);
    }

    /* Removal: the id is never reused and every use of it fails afterwards. */
    CHECK_STATUS(sol_mesh_remove(scene, mesh), SOL_OK);
    uint64_t removed_at = version_of(scene);
    CHECK_ERR(sol_mesh_remove(scene, mesh), SOL_STATUS_INVALID_ARGUMENT, "was removed");
    CHECK_ERR(sol_mesh_set_transform(scene, mesh, IDENTITY), SOL_STATUS_INVALID_ARGUMENT,
              "was removed");
    CHECK_ERR(sol_mesh_set_material(scene, mesh, wall), SOL_STATUS_INVALID_ARGUMENT, "was removed");
    CHECK_ERR(sol_mesh_replace(scene, mesh, xyz, 8, idx, 12), SOL_STATUS_INVALID_ARGUMENT,
              "was removed");
    uint32_t again = 0;
    CHECK_STATUS(sol_mesh_add(scene, xyz, 8, idx, 12, red, 0, &again), SOL_OK);
    CHECK(again != mesh, "mesh id %u reused", again);
    CHECK(version_of(scene) == removed_at + 1, "failed edits changed the version");

    /* An empty mesh is allowed (n = 0 with NULL arrays). */
    uint32_t empty = 0;
    CHECK_STATUS(sol_mesh_add(scene, NULL, 0, NULL, 0, red, 0, &empty), SOL_OK);
    /* A degenerate triangle is dropped, not an error. */
    double flat[9] = {0, 0, 0, 1, 0, 0, 2, 0, 0};
    uint32_t tri[3] = {0, 1, 2};
    CHECK_STATUS(sol_mesh_add(scene, flat, 3, tri, 1, red, 0, &empty), SOL_OK);
    sol_scene_free(scene);
}

/* A session stepped on the calling thread: images, glare with regions, pictures on disk. */
static void test_session(const char *root, const char *tmp) {
    SolScene *scene = load_office(root);
    char path[1024];
    join(path, sizeof path, root, "samples/office/views/fisheye.vf");
    char *vf = read_file(path, NULL);
    CHECK(vf != NULL, "cannot read %s", path);
    if (!vf) {
        sol_scene_free(scene);
        return;
    }
    SolView view;
    memset(&view, 0, sizeof view);
    CHECK_STATUS(sol_view_parse(vf, &view), SOL_OK);
    free(vf);
    CHECK(view.size == sizeof(SolView) && view.kind == SOL_VIEW_ANGULAR && view.vp[0] == 1.2 &&
              view.vp[1] == 0.9 && view.vd[1] == -1 && view.vh == 180,
          "parsed view: kind %u vp %g %g %g", view.kind, view.vp[0], view.vp[1], view.vp[2]);

    SolSessionOptions o;
    sol_session_options_default(&o);
    CHECK(o.size == sizeof(SolSessionOptions) && o.width == 512 && o.height == 512 &&
              o.max_diffuse_bounces == 0xFFFFFFFFu && o.use_portals == 1 && o.falsecolor_log == 1 &&
              o.display_filter == 1,
          "session defaults");
    o.width = 64;
    o.height = 48; /* a fisheye is square: the size is fitted */
    o.seed = 3;
    SolSession *session = NULL;
    CHECK_STATUS(sol_session_new(scene, &view, &o, &session), SOL_OK);
    uint32_t w = 0, h = 0;
    CHECK_STATUS(sol_session_size(session, &w, &h), SOL_OK);
    CHECK(w == 48 && h == 48, "fitted size %ux%u", w, h);

    /* Nothing rendered yet. */
    SolFrameInfo info;
    memset(&info, 0xAB, sizeof info);
    info.size = sizeof info;
    CHECK_STATUS(sol_session_info(session, &info), SOL_OK);
    CHECK(info.frames_total == 0 && info.frames_rendered == 0, "frames before any step: %u",
          info.frames_total);

    /* Step until a few frames exist (each step renders at least one frame). */
    uint64_t v = version_of(scene);
    int steps = 0;
    do {
        info.size = sizeof info;
        CHECK_STATUS(sol_session_step(session, 100.0, &info), SOL_OK);
        CHECK(info.frames_rendered >= 1 && info.elapsed_ms >= 0, "step rendered %u frames",
              info.frames_rendered);
        steps++;
    } while (info.frames_total < 4 && steps < 50);
    CHECK(info.frames_total >= 4 && info.scene_version == v && info.converged == 0,
          "after %d steps: %u frames, version %llu (scene %llu)", steps, info.frames_total,
          (unsigned long long)info.scene_version, (unsigned long long)v);
    CHECK_STATUS(sol_session_step(session, 0.0, NULL), SOL_OK); /* info may be NULL */

    size_t n = (size_t)w * h;
    uint8_t *rgba = malloc(n * 4 + 16);
    float *rgb = malloc((n * 3 + 4) * sizeof(float));
    memset(rgba, 0x5A, n * 4 + 16);
    CHECK_STATUS(sol_session_read_rgba8(session, SOL_DISPLAY_TONEMAP, rgba, n * 4), SOL_OK);
    size_t lit = 0, alpha = 0;
    for (size_t i = 0; i < n; i++) {
        lit += rgba[4 * i] > 10 || rgba[4 * i + 1] > 10 || rgba[4 * i + 2] > 10;
        alpha += rgba[4 * i + 3] == 255;
    }
    CHECK(lit > n / 2 && alpha == n, "tone-mapped: %zu of %zu lit, %zu opaque", lit, n, alpha);
    CHECK(rgba[n * 4] == 0x5A, "wrote past len");
    CHECK_STATUS(sol_session_read_rgba8(session, SOL_DISPLAY_FALSECOLOR, rgba, n * 4 + 16), SOL_OK);
    CHECK_ERR(sol_session_read_rgba8(session, SOL_DISPLAY_TONEMAP, rgba, n * 4 - 1),
              SOL_STATUS_BUFFER_TOO_SMALL, "'buf'");
    rgb[n * 3] = -7.0f;
    CHECK_STATUS(sol_session_read_radiance(session, rgb, n * 3), SOL_OK);
    double max = 0;
    int finite = 1;
    for (size_t i = 0; i < n * 3; i++) {
        finite &= isfinite(rgb[i]) && rgb[i] >= 0;
        if (rgb[i] > max) {
            max = rgb[i];
        }
    }
    CHECK(finite && max > 1.0 && rgb[n * 3] == -7.0f, "radiance: finite %d, max %g", finite, max);
    CHECK_ERR(sol_session_read_radiance(session, rgb, n * 3 - 1), SOL_STATUS_BUFFER_TOO_SMALL,
              "'rgb'");
    CHECK_ERR(sol_session_read_radiance(session, (float *)((char *)rgb + 1), n * 3),
              SOL_STATUS_INVALID_ARGUMENT, "aligned");

    /* Regions: a rectangle on the window, a cone towards desk 1 with a surround. */
    SolRegion rect;
    memset(&rect, 0, sizeof rect);
    rect.size = sizeof rect;
    rect.kind = SOL_REGION_RECT;
    rect.name = "window";
    rect.x0 = w / 2 - 4;
    rect.x1 = w / 2 + 4;
    rect.y0 = h / 2 - 4;
    rect.y1 = h / 2 + 4;
    uint32_t index = 99;
    CHECK_STATUS(sol_session_add_region(session, &rect, &index), SOL_OK);
    CHECK(index == 0, "first region index %u", index);
    SolRegion cone;
    memset(&cone, 0, sizeof cone);
    cone.size = sizeof cone;
    cone.kind = SOL_REGION_CONE;
    cone.direction[0] = 0.5;
    cone.direction[1] = -0.1;
    cone.direction[2] = -0.6;
    cone.half_angle_deg = 10;
    cone.surround_half_angle_deg = 30;
    CHECK_STATUS(sol_session_add_region(session, &cone, &index), SOL_OK);
    CHECK(index == 1, "second region index %u", index);
    CHECK_STATUS(sol_session_add_region(session, &cone, NULL), SOL_OK); /* index not wanted */

    SolRegionResult results[4];
    memset(results, 0, sizeof results);
    results[1].tal = -42; /* capacity 1: must stay untouched */
    SolGlare g;
    memset(&g, 0, sizeof g);
    g.size = sizeof g;
    g.regions = results;
    g.regions_capacity = 1;
    CHECK_STATUS(sol_session_glare(session, &g), SOL_OK);
    CHECK(g.n_regions == 3 && results[0].tal > 0 && results[1].tal == -42,
          "capacity 1: n_regions %u, tal %g, %g", g.n_regions, results[0].tal, results[1].tal);
    g.regions_capacity = 4;
    CHECK_STATUS(sol_session_glare(session, &g), SOL_OK);
    CHECK(g.frames == info.frames_total + 1 || g.frames == info.frames_total,
          "glare frames %u, info %u", g.frames, info.frames_total);
    CHECK(isfinite(g.ev) && g.ev > 100 && isfinite(g.ev_std_error) && g.ev_std_error >= 0,
          "Ev %g ± %g", g.ev, g.ev_std_error);
    CHECK(isfinite(g.dgp) && g.dgp >= 0 && g.dgp <= 1 && g.dgp_std_error >= 0, "DGP %g ± %g", g.dgp,
          g.dgp_std_error);
    CHECK(isfinite(g.dgps) && g.dgps >= 0.184 && isfinite(g.ugr) && isfinite(g.ugr_std_error),
          "DGPs %g, UGR %g", g.dgps, g.ugr);
    CHECK(g.regions == results && g.regions_capacity == 4, "regions pointer changed");
    for (int k = 0; k < 3; k++) {
        CHECK(isfinite(results[k].tal) && results[k].tal > 0 && results[k].tal_std_error >= 0 &&
                  isfinite(results[k].contrast) && results[k].contrast > 0,
              "region %d: TAL %g ± %g, contrast %g", k, results[k].tal, results[k].tal_std_error,
              results[k].contrast);
    }
    CHECK(results[1].tal == results[2].tal, "the same cone twice differs");
    /* CRd = L_surround / L_task is 1/contrast; CRv = L_high / L_low is the larger of the two. */
    CHECK(g.region_result_size == sizeof(SolRegionResult), "element size %u", g.region_result_size);
    for (int k = 0; k < 3; k++) {
        double c = results[k].contrast, d = results[k].crd;
        CHECK(fabs(c * d - 1.0) < 1e-9 && results[k].crv == (c > d ? c : d) && results[k].crv >= 1.0 &&
                  fabs(results[k].crd_std_error / d - results[k].contrast_std_error / c) < 1e-9,
              "region %d: contrast %g, CRd %g, CRv %g", k, c, d, results[k].crv);
    }

    /* A caller built against ABI 1.0-1.2 (SolGlare of 96 bytes) gets 32-byte elements: TAL and
     * contrast in its layout, nothing written past them. */
    double old[3 * 4 + 1];
    for (int i = 0; i < 13; i++) old[i] = -7.0;
    SolGlare g1;
    memset(&g1, 0, sizeof g1);
    g1.size = 96;
    g1.regions = (SolRegionResult *)(void *)old;
    g1.regions_capacity = 3;
    g1.region_result_size = 12345; /* beyond the old size: neither read nor written */
    CHECK_STATUS(sol_session_glare(session, &g1), SOL_OK);
    CHECK(g1.region_result_size == 12345, "wrote past the old SolGlare: %u", g1.region_result_size);
    for (int k = 0; k < 3; k++) {
        CHECK(old[4 * k] == results[k].tal && old[4 * k + 2] == results[k].contrast,
              "old layout region %d: TAL %g contrast %g", k, old[4 * k], old[4 * k + 2]);
    }
    CHECK(old[12] == -7.0, "wrote past the old elements");
    printf("session: %ux%u, %u frames, Ev %.0f ± %.0f lx, DGP %.3f ± %.3f, %u sources, "
           "window TAL %.0f cd/m2\n",
           w, h, g.frames, g.ev, g.ev_std_error, g.dgp, g.dgp_std_error, g.n_sources,
           results[0].tal);

    /* Pictures: RADIANCE RGBE with the view, and OpenEXR. */
    char hdr[1024], exr[1024], bad[1024];
    join(hdr, sizeof hdr, tmp, "office.hdr");
    join(exr, sizeof exr, tmp, "office.exr");
    join(bad, sizeof bad, tmp, "no/such/dir/office.hdr");
    CHECK_STATUS(sol_session_save_hdr(session, hdr), SOL_OK);
    size_t len = 0;
    char *text = read_file(hdr, &len);
    CHECK(text && strncmp(text, "#?RADIANCE", 10) == 0 && contains(text, "VIEW=") &&
              contains(text, "-vta"),
          "%s header", hdr);
    free(text);
    CHECK(len > 100, "%s is %zu bytes", hdr, len);
    CHECK_STATUS(sol_session_save_hdr(session, exr), SOL_OK);
    text = read_file(exr, &len);
    CHECK(text && len > 8 && (unsigned char)text[0] == 0x76 && (unsigned char)text[1] == 0x2f,
          "%s is not OpenEXR", exr);
    free(text);
    CHECK_ERR(sol_session_save_hdr(session, bad), SOL_STATUS_IO_ERROR, "no/such/dir");
    unlink(hdr);
    unlink(exr);

    /* An edit restarts accumulation at the next frame, tagged with the new version. */
    CHECK_STATUS(sol_layer_set_visible(scene, 0, 0), SOL_OK);
    uint64_t v2 = version_of(scene);
    info.size = sizeof info;
    CHECK_STATUS(sol_session_step(session, 0.0, &info), SOL_OK);
    CHECK(info.scene_version == v2 && info.frames_total <= 2, "after edit: version %llu, %u frames",
          (unsigned long long)info.scene_version, info.frames_total);
    /* A new view restarts too; the size stays fitted. */
    view.vd[0] = 1;
    view.vd[1] = 0;
    CHECK_STATUS(sol_session_set_view(session, &view), SOL_OK);
    CHECK_STATUS(sol_session_info(session, &info), SOL_OK);
    CHECK(info.frames_total == 0, "set_view keeps %u frames", info.frames_total);
    CHECK_ERR(sol_session_read_rgba8(session, SOL_DISPLAY_TONEMAP, rgba, n * 4),
              SOL_STATUS_INVALID_ARGUMENT, "no frame");

    /* Background rendering, then stepping again. */
    CHECK_STATUS(sol_session_start(session), SOL_OK);
    CHECK_STATUS(sol_session_start(session), SOL_OK); /* already running: nothing */
    CHECK_ERR(sol_session_step(session, 10, NULL), SOL_STATUS_INVALID_ARGUMENT, "background");
    for (int i = 0; i < 2000; i++) {
        CHECK_STATUS(sol_session_info(session, &info), SOL_OK);
        if (info.frames_total >= 2) {
            break;
        }
        usleep(5000);
    }
    CHECK(info.frames_total >= 2, "background session rendered %u frames", info.frames_total);
    CHECK_STATUS(sol_session_stop(session), SOL_OK);
    CHECK_STATUS(sol_session_stop(session), SOL_OK); /* stopped: nothing */
    CHECK_STATUS(sol_session_step(session, 0, &info), SOL_OK);
    free(rgba);
    free(rgb);

    /* A stop rule and a frame limit end refinement; a converged session renders no more. */
    SolSession *limited = NULL;
    o.max_frames = 3;
    CHECK_STATUS(sol_session_new(scene, &view, &o, &limited), SOL_OK);
    for (int i = 0; i < 10; i++) {
        CHECK_STATUS(sol_session_step(limited, 1000, &info), SOL_OK);
    }
    CHECK(info.converged == 1 && info.frames_total == 3 && info.frames_rendered == 0,
          "max_frames 3: converged %u, %u frames, %u rendered", info.converged, info.frames_total,
          info.frames_rendered);
    sol_session_free(limited);
    o.max_frames = 0;
    o.stop_metric = SOL_METRIC_EV;
    o.stop_target = 1e9; /* any standard error meets it */
    CHECK_STATUS(sol_session_new(scene, &view, &o, &limited), SOL_OK);
    for (int i = 0; i < 10 && !info.converged; i++) {
        info.converged = 0;
        CHECK_STATUS(sol_session_step(limited, 1000, &info), SOL_OK);
    }
    CHECK(info.converged == 1, "stop rule Ev: not converged after %u frames", info.frames_total);

    /* The session keeps the scene's contents alive after the scene handle is freed. */
    sol_scene_free(scene);
    CHECK_STATUS(sol_session_step(session, 0, &info), SOL_OK);
    CHECK(info.frames_total >= 1, "session after its scene was freed");
    sol_session_free(limited);
    sol_session_free(session);
}

/* NULL and invalid inputs for every function: the status, the message naming the argument,
 * and out-parameters untouched. */
static void test_null_and_invalid(const char *root) {
    /* Functions returning void accept NULL. */
    sol_scene_free(NULL);
    sol_session_free(NULL);
    sol_view_default(NULL);
    sol_session_options_default(NULL);
    sol_sky_default(NULL);
    sol_sensor_options_default(NULL);

    SolScene *scene = load_office(root);
    uint32_t mat = 0, id = 4242;
    CHECK_STATUS(sol_material_find(scene, "wall", &mat), SOL_OK);
    double xyz[24];
    uint32_t idx[36];
    box_mesh(2, 6, 1, 0.2, xyz, idx);
    uint32_t mesh = 0;
    CHECK_STATUS(sol_mesh_add(scene, xyz, 8, idx, 12, mat, 2, &mesh), SOL_OK);
    uint64_t v = version_of(scene);

    /* Scene functions. */
    CHECK_ERR(sol_scene_new(NULL), SOL_STATUS_NULL_ARGUMENT, "'out'");
    CHECK_ERR(sol_scene_load(NULL, "x.rad"), SOL_STATUS_NULL_ARGUMENT, "'scene'");
    CHECK_ERR(sol_scene_load(scene, NULL), SOL_STATUS_NULL_ARGUMENT, "'path'");
    CHECK_ERR(sol_scene_load_layer(NULL, "x.rad", 1), SOL_STATUS_NULL_ARGUMENT, "sol_scene_load_layer");
    CHECK_ERR(sol_scene_load_layer(scene, "", 1), SOL_STATUS_INVALID_ARGUMENT, "'path'");
    CHECK_ERR(sol_scene_load_layer(scene, "/nonexistent/a.obj", 1), SOL_STATUS_IO_ERROR, "a.obj");
    CHECK_ERR(sol_material_define(NULL, "void plastic a 0 0 5 1 1 1 0 0", &id),
              SOL_STATUS_NULL_ARGUMENT, "'scene'");
    CHECK_ERR(sol_material_define(scene, NULL, &id), SOL_STATUS_NULL_ARGUMENT, "'rad_text'");
    CHECK_ERR(sol_material_define(scene, "void plastic a 0 0 5 1 1 1 0 0", NULL),
              SOL_STATUS_NULL_ARGUMENT, "'id'");
    CHECK_ERR(sol_material_define(scene, "void plastic a 0 0 5 1 1", &id), SOL_STATUS_PARSE_ERROR,
              "sol_material_define");
    CHECK_ERR(sol_material_define(scene, "void plastic a 0 0 5 1 1 1 0 0\nvoid plastic b 0 0 5 1 1 1 0 0",
                                  &id),
              SOL_STATUS_INVALID_ARGUMENT, "exactly one");
    CHECK_ERR(sol_material_define(scene, "wall polygon p 0 0 9 0 0 0 1 0 0 0 1 0", &id),
              SOL_STATUS_INVALID_ARGUMENT, "surface");
    CHECK_ERR(sol_material_define(scene, "bad\xff utf8", &id), SOL_STATUS_INVALID_ARGUMENT, "UTF-8");
    CHECK_ERR(sol_material_find(NULL, "wall", &id), SOL_STATUS_NULL_ARGUMENT, "'scene'");
    CHECK_ERR(sol_material_find(scene, NULL, &id), SOL_STATUS_NULL_ARGUMENT, "'name'");
    CHECK_ERR(sol_material_find(scene, "wall", NULL), SOL_STATUS_NULL_ARGUMENT, "'id'");
    CHECK_ERR(sol_material_find(scene, "no_such_material", &id), SOL_STATUS_INVALID_ARGUMENT,
              "no_such_material");
    CHECK(id == 4242, "id written on failure");

    uint32_t out = 4242;
    CHECK_ERR(sol_mesh_add(NULL, xyz, 8, idx, 12, mat, 0, &out), SOL_STATUS_NULL_ARGUMENT, "'scene'");
    CHECK_ERR(sol_mesh_add(scene, NULL, 8, idx, 12, mat, 0, &out), SOL_STATUS_NULL_ARGUMENT, "'xyz'");
    CHECK_ERR(sol_mesh_add(scene, xyz, 8, NULL, 12, mat, 0, &out), SOL_STATUS_NULL_ARGUMENT,
              "'indices'");
    CHECK_ERR(sol_mesh_add(scene, xyz, 8, idx, 12, mat, 0, NULL), SOL_STATUS_NULL_ARGUMENT,
              "'mesh_id'");
    CHECK_ERR(sol_mesh_add(scene, xyz, 8, idx, 12, 100000, 0, &out), SOL_STATUS_INVALID_ARGUMENT,
              "no material 100000");
    double nan_xyz[24];
    memcpy(nan_xyz, xyz, sizeof xyz);
    nan_xyz[3 * 5 + 1] = NAN;
    CHECK_ERR(sol_mesh_add(scene, nan_xyz, 8, idx, 12, mat, 0, &out), SOL_STATUS_INVALID_ARGUMENT,
              "vertex 5 coordinate y");
    nan_xyz[3 * 5 + 1] = INFINITY;
    CHECK_ERR(sol_mesh_add(scene, nan_xyz, 8, idx, 12, mat, 0, &out), SOL_STATUS_INVALID_ARGUMENT,
              "vertex 5");
    nan_xyz[3 * 5 + 1] = 2e7;
    CHECK_ERR(sol_mesh_add(scene, nan_xyz, 8, idx, 12, mat, 0, &out), SOL_STATUS_INVALID_ARGUMENT,
              "vertex 5");
    uint32_t bad_idx[36];
    memcpy(bad_idx, idx, sizeof idx);
    bad_idx[3 * 7 + 2] = 8;
    CHECK_ERR(sol_mesh_add(scene, xyz, 8, bad_idx, 12, mat, 0, &out), SOL_STATUS_INVALID_ARGUMENT,
              "triangle 7 index 8 is out of range");
    bad_idx[3 * 7 + 2] = 0xFFFFFFFFu;
    CHECK_ERR(sol_mesh_add(scene, xyz, 8, bad_idx, 12, mat, 0, &out), SOL_STATUS_INVALID_ARGUMENT,
              "4294967295");
    CHECK_ERR(sol_mesh_add(scene, (const double *)((const char *)xyz + 1), 8, idx, 12, mat, 0, &out),
              SOL_STATUS_INVALID_ARGUMENT, "aligned");
    CHECK(out == 4242, "mesh_id written on failure");

    CHECK_ERR(sol_mesh_replace(NULL, mesh, xyz, 8, idx, 12), SOL_STATUS_NULL_ARGUMENT, "'scene'");
    CHECK_ERR(sol_mesh_replace(scene, mesh, NULL, 8, idx, 12), SOL_STATUS_NULL_ARGUMENT, "'xyz'");
    CHECK_ERR(sol_mesh_replace(scene, mesh, xyz, 8, NULL, 12), SOL_STATUS_NULL_ARGUMENT, "'indices'");
    CHECK_ERR(sol_mesh_replace(scene, mesh, nan_xyz, 8, idx, 12), SOL_STATUS_INVALID_ARGUMENT,
              "vertex 5");
    CHECK_ERR(sol_mesh_replace(scene, mesh, xyz, 8, bad_idx, 12), SOL_STATUS_INVALID_ARGUMENT,
              "triangle 7");
    CHECK_ERR(sol_mesh_replace(scene, 999999, xyz, 8, idx, 12), SOL_STATUS_INVALID_ARGUMENT,
              "no mesh 999999");

    double m[16];
    memcpy(m, IDENTITY, sizeof m);
    CHECK_ERR(sol_mesh_set_transform(NULL, mesh, m), SOL_STATUS_NULL_ARGUMENT, "'scene'");
    CHECK_ERR(sol_mesh_set_transform(scene, mesh, NULL), SOL_STATUS_NULL_ARGUMENT, "'matrix'");
    CHECK_ERR(sol_mesh_set_transform(scene, 999999, m), SOL_STATUS_INVALID_ARGUMENT, "no mesh");
    m[3] = NAN;
    CHECK_ERR(sol_mesh_set_transform(scene, mesh, m), SOL_STATUS_INVALID_ARGUMENT, "non-finite");
    m[3] = 0;
    m[12] = 1; /* last row 1 0 0 1: projective */
    CHECK_ERR(sol_mesh_set_transform(scene, mesh, m), SOL_STATUS_INVALID_ARGUMENT, "last row");
    m[12] = 0;
    m[0] = m[5] = 0; /* singular */
    CHECK_ERR(sol_mesh_set_transform(scene, mesh, m), SOL_STATUS_INVALID_ARGUMENT, "singular");

    CHECK_ERR(sol_mesh_set_material(NULL, mesh, mat), SOL_STATUS_NULL_ARGUMENT, "'scene'");
    CHECK_ERR(sol_mesh_set_material(scene, mesh, 100000), SOL_STATUS_INVALID_ARGUMENT,
              "no material 100000");
    CHECK_ERR(sol_mesh_set_material(scene, 999999, mat), SOL_STATUS_INVALID_ARGUMENT, "no mesh");
    CHECK_ERR(sol_mesh_remove(NULL, mesh), SOL_STATUS_NULL_ARGUMENT, "'scene'");
    CHECK_ERR(sol_mesh_remove(scene, 999999), SOL_STATUS_INVALID_ARGUMENT, "no mesh 999999");
    CHECK_ERR(sol_layer_set_visible(NULL, 0, 1), SOL_STATUS_NULL_ARGUMENT, "'scene'");
    CHECK_ERR(sol_layer_set_visible(scene, 0, 2), SOL_STATUS_INVALID_ARGUMENT, "'visible'");
    uint64_t vv = 77;
    CHECK_ERR(sol_scene_version(NULL, &vv), SOL_STATUS_NULL_ARGUMENT, "'scene'");
    CHECK_ERR(sol_scene_version(scene, NULL), SOL_STATUS_NULL_ARGUMENT, "'version'");
    CHECK(vv == 77, "version written on failure");
    CHECK(version_of(scene) == v, "failed edits changed the version: %llu -> %llu",
          (unsigned long long)v, (unsigned long long)version_of(scene));

    /* Sky. */
    SolSky sky;
    sol_sky_default(&sky);
    CHECK_ERR(sol_sky_set(NULL, &sky), SOL_STATUS_NULL_ARGUMENT, "'scene'");
    CHECK_ERR(sol_sky_set(scene, NULL), SOL_STATUS_NULL_ARGUMENT, "'sky'");
    sky.size = 8;
    CHECK_ERR(sol_sky_set(scene, &sky), SOL_STATUS_INVALID_ARGUMENT, "sky->size");
    sol_sky_default(&sky);
    sky.kind = 7;
    CHECK_ERR(sol_sky_set(scene, &sky), SOL_STATUS_INVALID_ARGUMENT, "sky->kind");
    sol_sky_default(&sky);
    sky.month = 0;
    CHECK_ERR(sol_sky_set(scene, &sky), SOL_STATUS_INVALID_ARGUMENT, "sky->month");
    sol_sky_default(&sky);
    sky.day = 32;
    CHECK_ERR(sol_sky_set(scene, &sky), SOL_STATUS_INVALID_ARGUMENT, "sky->day");
    sol_sky_default(&sky);
    sky.hour = NAN;
    CHECK_ERR(sol_sky_set(scene, &sky), SOL_STATUS_INVALID_ARGUMENT, "sky->hour");
    sol_sky_default(&sky);
    sky.latitude = 91;
    CHECK_ERR(sol_sky_set(scene, &sky), SOL_STATUS_INVALID_ARGUMENT, "sky->latitude");
    sol_sky_default(&sky);
    sky.ground_reflectance = -0.1;
    CHECK_ERR(sol_sky_set(scene, &sky), SOL_STATUS_INVALID_ARGUMENT, "sky->ground_reflectance");
    sol_sky_default(&sky);
    sky.kind = SOL_SKY_PEREZ;
    sky.direct_normal_irradiance = -5;
    CHECK_ERR(sol_sky_set(scene, &sky), SOL_STATUS_INVALID_ARGUMENT, "sky->direct_normal_irradiance");
    sol_sky_default(&sky);
    sky.kind = SOL_SKY_UNIFORM;
    sky.zenith_radiance = 0;
    CHECK_ERR(sol_sky_set(scene, &sky), SOL_STATUS_INVALID_ARGUMENT, "sky->zenith_radiance");
    CHECK(version_of(scene) == v, "failed sky sets changed the version");
    /* A newer, larger SolSky is accepted (the unknown tail is ignored). */
    struct {
        SolSky v1;
        double future[3];
    } newer_sky;
    memset(&newer_sky, 0x7f, sizeof newer_sky);
    sol_sky_default(&newer_sky.v1);
    newer_sky.v1.size = sizeof newer_sky;
    CHECK_STATUS(sol_sky_set(scene, &newer_sky.v1), SOL_OK);
    v = version_of(scene);

    /* Views. */
    SolView view;
    sol_view_default(&view);
    CHECK(view.size == sizeof(SolView) && view.kind == SOL_VIEW_PERSPECTIVE && view.vd[1] == 1 &&
              view.vh == 45 && view.vv == 45,
          "default view");
    SolView parsed = view;
    CHECK_ERR(sol_view_parse(NULL, &parsed), SOL_STATUS_NULL_ARGUMENT, "'options'");
    CHECK_ERR(sol_view_parse("-vta", NULL), SOL_STATUS_NULL_ARGUMENT, "'out'");
    CHECK_ERR(sol_view_parse("-vp 1 2", &parsed), SOL_STATUS_INVALID_ARGUMENT, "-vp");
    CHECK_ERR(sol_view_parse("-vtq", &parsed), SOL_STATUS_INVALID_ARGUMENT, "-vtq");
    CHECK_ERR(sol_view_parse("-vth -vp 1 1 1 bogus", &parsed), SOL_STATUS_INVALID_ARGUMENT,
              "'bogus' is not a view option");
    CHECK_ERR(sol_view_parse("-vd 0 0 0", &parsed), SOL_STATUS_INVALID_ARGUMENT, "sol_view_parse");
    CHECK(memcmp(&parsed, &view, sizeof view) == 0, "view written on failure");
    CHECK_STATUS(sol_view_parse("VIEW= -vtl -vp 1 2 3 -vd 0 0 -1 -vu 0 1 0 -vh 4 -vv 3", &parsed),
                 SOL_OK);
    CHECK(parsed.kind == SOL_VIEW_PARALLEL && parsed.vp[2] == 3 && parsed.vh == 4, "VIEW= line");
    CHECK_STATUS(sol_view_parse("", &parsed), SOL_OK); /* the default view */
    CHECK(parsed.kind == SOL_VIEW_PERSPECTIVE, "empty view string");

    /* Sessions: NULL arguments, sizes, enums and values. */
    SolSessionOptions o;
    sol_session_options_default(&o);
    o.width = o.height = 16;
    SolSession *session = (SolSession *)0x1;
    view.vp[0] = 1.8;
    view.vp[1] = 4;
    view.vp[2] = 1.2;
    CHECK_ERR(sol_session_new(NULL, &view, &o, &session), SOL_STATUS_NULL_ARGUMENT, "'scene'");
    CHECK_ERR(sol_session_new(scene, NULL, &o, &session), SOL_STATUS_NULL_ARGUMENT, "'view'");
    CHECK_ERR(sol_session_new(scene, &view, &o, NULL), SOL_STATUS_NULL_ARGUMENT, "'out'");
    SolView bad_view = view;
    bad_view.size = 0;
    CHECK_ERR(sol_session_new(scene, &bad_view, &o, &session), SOL_STATUS_INVALID_ARGUMENT,
              "view->size");
    bad_view = view;
    bad_view.kind = 6;
    CHECK_ERR(sol_session_new(scene, &bad_view, &o, &session), SOL_STATUS_INVALID_ARGUMENT,
              "view->kind");
    bad_view = view;
    bad_view.vh = NAN;
    CHECK_ERR(sol_session_new(scene, &bad_view, &o, &session), SOL_STATUS_INVALID_ARGUMENT,
              "non-finite");
    bad_view = view;
    bad_view.vd[0] = bad_view.vd[1] = bad_view.vd[2] = 0;
    CHECK_ERR(sol_session_new(scene, &bad_view, &o, &session), SOL_STATUS_INVALID_ARGUMENT, "view");
    SolSessionOptions bad = o;
    bad.size = 16;
    CHECK_ERR(sol_session_new(scene, &view, &bad, &session), SOL_STATUS_INVALID_ARGUMENT,
              "options->size");
    bad = o;
    bad.width = 0;
    CHECK_ERR(sol_session_new(scene, &view, &bad, &session), SOL_STATUS_INVALID_ARGUMENT,
              "options->width/height");
    bad = o;
    bad.height = 16385;
    CHECK_ERR(sol_session_new(scene, &view, &bad, &session), SOL_STATUS_INVALID_ARGUMENT,
              "options->width/height");
    bad = o;
    bad.stop_metric = 4;
    CHECK_ERR(sol_session_new(scene, &view, &bad, &session), SOL_STATUS_INVALID_ARGUMENT,
              "options->stop_metric");
    bad = o;
    bad.stop_metric = SOL_METRIC_DGP;
    bad.stop_target = NAN;
    CHECK_ERR(sol_session_new(scene, &view, &bad, &session), SOL_STATUS_INVALID_ARGUMENT,
              "options->stop_target");
    bad = o;
    bad.falsecolor_log = 2;
    CHECK_ERR(sol_session_new(scene, &view, &bad, &session), SOL_STATUS_INVALID_ARGUMENT,
              "options->falsecolor_log");
    bad = o;
    bad.use_portals = 7;
    CHECK_ERR(sol_session_new(scene, &view, &bad, &session), SOL_STATUS_INVALID_ARGUMENT,
              "options->use_portals");
    bad = o;
    bad.render_paths = 2;
    CHECK_ERR(sol_session_new(scene, &view, &bad, &session), SOL_STATUS_INVALID_ARGUMENT,
              "options->render_paths");
    bad = o;
    bad.display_filter = 2; /* ABI 1.8: 0 or 1 */
    CHECK_ERR(sol_session_new(scene, &view, &bad, &session), SOL_STATUS_INVALID_ARGUMENT,
              "options->display_filter is 2");
    bad = o;
    bad.reserved_tail2 = 1;
    CHECK_ERR(sol_session_new(scene, &view, &bad, &session), SOL_STATUS_INVALID_ARGUMENT,
              "options->reserved_tail2");
    bad = o;
    bad.reserved[0] = 1;
    CHECK_ERR(sol_session_new(scene, &view, &bad, &session), SOL_STATUS_INVALID_ARGUMENT,
              "options->reserved");
    bad = o;
    bad.min_weight = 0;
    CHECK_ERR(sol_session_new(scene, &view, &bad, &session), SOL_STATUS_INVALID_ARGUMENT,
              "options->min_weight");
    bad = o;
    bad.falsecolor_min = 100;
    bad.falsecolor_max = 1;
    CHECK_ERR(sol_session_new(scene, &view, &bad, &session), SOL_STATUS_INVALID_ARGUMENT,
              "options->falsecolor_min/max");
    CHECK(session == (SolSession *)0x1, "session written on failure");

    /* Larger (newer) view and options structs are accepted; NULL options = defaults. */
    struct {
        SolView v1;
        double future[2];
    } newer_view;
    memset(&newer_view, 0x7f, sizeof newer_view);
    newer_view.v1 = view;
    newer_view.v1.size = sizeof newer_view;
    struct {
        SolSessionOptions v1;
        double future[2];
    } newer_options;
    memset(&newer_options, 0x7f, sizeof newer_options);
    newer_options.v1 = o;
    newer_options.v1.size = sizeof newer_options;
    CHECK_STATUS(sol_session_new(scene, &newer_view.v1, &newer_options.v1, &session), SOL_OK);
    uint32_t w = 0, h = 0;
    CHECK_STATUS(sol_session_size(session, &w, &h), SOL_OK);
    CHECK(w == 16 && h == 16, "size %ux%u", w, h);
    SolSession *defaults = NULL;
    CHECK_STATUS(sol_session_new(scene, &view, NULL, &defaults), SOL_OK);
    CHECK_STATUS(sol_session_size(defaults, &w, &h), SOL_OK);
    CHECK(w == 512 && h == 512, "default size %ux%u", w, h);
    sol_session_free(defaults);

    CHECK_ERR(sol_session_set_view(NULL, &view), SOL_STATUS_NULL_ARGUMENT, "'session'");
    CHECK_ERR(sol_session_set_view(session, NULL), SOL_STATUS_NULL_ARGUMENT, "'view'");
    bad_view = view;
    bad_view.size = 4;
    CHECK_ERR(sol_session_set_view(session, &bad_view), SOL_STATUS_INVALID_ARGUMENT, "view->size");
    bad_view = view;
    bad_view.kind = 100;
    CHECK_ERR(sol_session_set_view(session, &bad_view), SOL_STATUS_INVALID_ARGUMENT, "view->kind");
    w = h = 99;
    CHECK_ERR(sol_session_size(NULL, &w, &h), SOL_STATUS_NULL_ARGUMENT, "'session'");
    CHECK_ERR(sol_session_size(session, NULL, &h), SOL_STATUS_NULL_ARGUMENT, "'width'");
    CHECK_ERR(sol_session_size(session, &w, NULL), SOL_STATUS_NULL_ARGUMENT, "'height'");
    CHECK(w == 99 && h == 99, "size written on failure");

    SolFrameInfo info;
    memset(&info, 0, sizeof info);
    info.size = sizeof info;
    CHECK_ERR(sol_session_step(NULL, 10, &info), SOL_STATUS_NULL_ARGUMENT, "'session'");
    CHECK_ERR(sol_session_step(session, NAN, &info), SOL_STATUS_INVALID_ARGUMENT, "'budget_ms'");
    CHECK_ERR(sol_session_step(session, -1, &info), SOL_STATUS_INVALID_ARGUMENT, "'budget_ms'");
    CHECK_ERR(sol_session_step(session, INFINITY, &info), SOL_STATUS_INVALID_ARGUMENT,
              "'budget_ms'");
    info.size = 8;
    CHECK_ERR(sol_session_step(session, 10, &info), SOL_STATUS_INVALID_ARGUMENT, "info->size");
    CHECK_ERR(sol_session_info(session, &info), SOL_STATUS_INVALID_ARGUMENT, "info->size");
    CHECK_ERR(sol_session_info(NULL, &info), SOL_STATUS_NULL_ARGUMENT, "'session'");
    CHECK_ERR(sol_session_info(session, NULL), SOL_STATUS_NULL_ARGUMENT, "'info'");
    info.size = sizeof info;
    CHECK_STATUS(sol_session_info(session, &info), SOL_OK);
    CHECK(info.frames_total == 0, "a rejected step rendered %u frames", info.frames_total);
    /* A larger (newer) SolFrameInfo is accepted and its tail left alone. */
    struct {
        SolFrameInfo v1;
        uint64_t future;
    } newer_info;
    memset(&newer_info, 0, sizeof newer_info);
    newer_info.v1.size = sizeof newer_info;
    newer_info.future = 0x1234;
    CHECK_STATUS(sol_session_step(session, 0, &newer_info.v1), SOL_OK);
    CHECK(newer_info.v1.frames_total >= 1 && newer_info.future == 0x1234 &&
              newer_info.v1.size == sizeof newer_info,
          "newer SolFrameInfo: %u frames, tail %llx", newer_info.v1.frames_total,
          (unsigned long long)newer_info.future);

    CHECK_ERR(sol_session_start(NULL), SOL_STATUS_NULL_ARGUMENT, "'session'");
    CHECK_ERR(sol_session_stop(NULL), SOL_STATUS_NULL_ARGUMENT, "'session'");

    uint8_t rgba[16 * 16 * 4];
    float rgb[16 * 16 * 3];
    CHECK_ERR(sol_session_read_rgba8(NULL, SOL_DISPLAY_TONEMAP, rgba, sizeof rgba),
              SOL_STATUS_NULL_ARGUMENT, "'session'");
    CHECK_ERR(sol_session_read_rgba8(session, SOL_DISPLAY_TONEMAP, NULL, sizeof rgba),
              SOL_STATUS_NULL_ARGUMENT, "'buf'");
    CHECK_ERR(sol_session_read_rgba8(session, 2, rgba, sizeof rgba), SOL_STATUS_INVALID_ARGUMENT,
              "'mode'");
    /* ABI 1.8: SOL_DISPLAY_UNFILTERED is the only flag; other bits above the modes are refused. */
    CHECK_ERR(sol_session_read_rgba8(session, SOL_DISPLAY_FALSECOLOR | 0x200, rgba, sizeof rgba),
              SOL_STATUS_INVALID_ARGUMENT, "'mode' is 513");
    CHECK_ERR(sol_session_read_rgba8(session, 2 | SOL_DISPLAY_UNFILTERED, rgba, sizeof rgba),
              SOL_STATUS_INVALID_ARGUMENT, "'mode'");
    CHECK_STATUS(sol_session_read_rgba8(session, SOL_DISPLAY_TONEMAP | SOL_DISPLAY_UNFILTERED, rgba,
                                        sizeof rgba),
                 SOL_OK);
    CHECK_ERR(sol_session_read_rgba8(session, SOL_DISPLAY_TONEMAP, rgba, 0),
              SOL_STATUS_BUFFER_TOO_SMALL, "needs 1024");
    CHECK_ERR(sol_session_read_radiance(NULL, rgb, 16 * 16 * 3), SOL_STATUS_NULL_ARGUMENT, "'session'");
    CHECK_ERR(sol_session_read_radiance(session, NULL, 16 * 16 * 3), SOL_STATUS_NULL_ARGUMENT, "'rgb'");
    CHECK_ERR(sol_session_read_radiance(session, rgb, 10), SOL_STATUS_BUFFER_TOO_SMALL, "needs 768");

    SolRegion region;
    memset(&region, 0, sizeof region);
    region.size = sizeof region;
    region.kind = SOL_REGION_RECT;
    region.x1 = region.y1 = 4;
    uint32_t index = 55;
    CHECK_ERR(sol_session_add_region(NULL, &region, &index), SOL_STATUS_NULL_ARGUMENT, "'session'");
    CHECK_ERR(sol_session_add_region(session, NULL, &index), SOL_STATUS_NULL_ARGUMENT, "'region'");
    SolRegion bad_region = region;
    bad_region.size = 4;
    CHECK_ERR(sol_session_add_region(session, &bad_region, &index), SOL_STATUS_INVALID_ARGUMENT,
              "region->size");
    bad_region = region;
    bad_region.kind = 2;
    CHECK_ERR(sol_session_add_region(session, &bad_region, &index), SOL_STATUS_INVALID_ARGUMENT,
              "region->kind");
    bad_region = region;
    bad_region.x1 = 17;
    CHECK_ERR(sol_session_add_region(session, &bad_region, &index), SOL_STATUS_INVALID_ARGUMENT,
              "outside");
    bad_region = region;
    bad_region.x0 = 4; /* empty: x0 == x1 */
    CHECK_ERR(sol_session_add_region(session, &bad_region, &index), SOL_STATUS_INVALID_ARGUMENT,
              "empty");
    bad_region = region;
    bad_region.name = "bad\xff";
    CHECK_ERR(sol_session_add_region(session, &bad_region, &index), SOL_STATUS_INVALID_ARGUMENT,
              "region->name");
    bad_region = region;
    bad_region.kind = SOL_REGION_CONE;
    bad_region.half_angle_deg = 10;
    CHECK_ERR(sol_session_add_region(session, &bad_region, &index), SOL_STATUS_INVALID_ARGUMENT,
              "region->direction");
    bad_region.direction[2] = NAN;
    CHECK_ERR(sol_session_add_region(session, &bad_region, &index), SOL_STATUS_INVALID_ARGUMENT,
              "region->direction");
    bad_region.direction[2] = 1;
    bad_region.half_angle_deg = 181;
    CHECK_ERR(sol_session_add_region(session, &bad_region, &index), SOL_STATUS_INVALID_ARGUMENT,
              "region->half_angle_deg");
    bad_region.half_angle_deg = 10;
    bad_region.surround_half_angle_deg = 5;
    CHECK_ERR(sol_session_add_region(session, &bad_region, &index), SOL_STATUS_INVALID_ARGUMENT,
              "region->surround_half_angle_deg");
    CHECK(index == 55, "index written on failure");
    CHECK_STATUS(sol_session_add_region(session, &region, &index), SOL_OK);
    CHECK(index == 0, "index %u", index);

    SolGlare g;
    memset(&g, 0, sizeof g);
    g.size = sizeof g;
    CHECK_ERR(sol_session_glare(NULL, &g), SOL_STATUS_NULL_ARGUMENT, "'session'");
    CHECK_ERR(sol_session_glare(session, NULL), SOL_STATUS_NULL_ARGUMENT, "'out'");
    g.size = 12;
    CHECK_ERR(sol_session_glare(session, &g), SOL_STATUS_INVALID_ARGUMENT, "out->size");
    g.size = sizeof g;
    g.regions_capacity = 3;
    CHECK_ERR(sol_session_glare(session, &g), SOL_STATUS_NULL_ARGUMENT, "out->regions");
    g.regions_capacity = 0;
    g.dgp = -5;
    /* A few path-traced frames first: evalglare's check refuses a perspective image whose
     * corners are all black, as frame 0 (direct light only) of this interior view may be. */
    CHECK_STATUS(sol_session_step(session, 100, &info), SOL_OK);
    CHECK_STATUS(sol_session_glare(session, &g), SOL_OK); /* regions not wanted */
    CHECK(g.n_regions == 1 && g.dgp >= 0 && g.dgp <= 1, "glare without regions: %u, DGP %g",
          g.n_regions, g.dgp);
    CHECK_ERR(sol_session_save_hdr(NULL, "x.hdr"), SOL_STATUS_NULL_ARGUMENT, "'session'");
    CHECK_ERR(sol_session_save_hdr(session, NULL), SOL_STATUS_NULL_ARGUMENT, "'path'");

    /* Sensors: a NULL scene (the rest is covered by sensors.c). */
    double ray[6] = {1.8, 4, 0.8, 0, 0, 1}, lux = -1;
    CHECK_ERR(sol_sensors_compute(NULL, ray, 1, NULL, &lux, NULL), SOL_STATUS_NULL_ARGUMENT, "'scene'");
    CHECK(lux == -1, "lux written on failure");

    /* Handle kinds are told apart: a scene is not a session and vice versa. */
    CHECK_ERR(sol_session_start((SolSession *)scene), SOL_STATUS_INVALID_ARGUMENT,
              "not a live SolSession");
    CHECK_ERR(sol_scene_version((const SolScene *)session, &vv), SOL_STATUS_INVALID_ARGUMENT,
              "not a live SolScene");
    sol_scene_free((SolScene *)session);   /* not a scene: a no-op */
    sol_session_free((SolSession *)scene); /* not a session: a no-op */
    CHECK_STATUS(sol_session_info(session, &info), SOL_OK);
    CHECK(version_of(scene) == v, "handles confused");

    sol_session_free(session);
    sol_scene_free(scene);
}

/* Freed handles passed back: the library's registry rejects them before any dereference. */
static void test_freed_handles(const char *root) {
    SolScene *scene = load_office(root);
    SolView view;
    sol_view_default(&view);
    view.vp[0] = 1.8;
    view.vp[1] = 4;
    view.vp[2] = 1.2;
    SolSessionOptions o;
    sol_session_options_default(&o);
    o.width = o.height = 8;
    SolSession *session = NULL;
    CHECK_STATUS(sol_session_new(scene, &view, &o, &session), SOL_OK);
    CHECK_STATUS(sol_session_step(session, 0, NULL), SOL_OK);
    CHECK_STATUS(sol_session_start(session), SOL_OK);
    /* Freeing a running session stops its thread first. */
    sol_session_free(session);

    SolFrameInfo info;
    memset(&info, 0, sizeof info);
    info.size = sizeof info;
    uint8_t rgba[8 * 8 * 4];
    float rgb[8 * 8 * 3];
    SolGlare g;
    memset(&g, 0, sizeof g);
    g.size = sizeof g;
    SolRegion region;
    memset(&region, 0, sizeof region);
    region.size = sizeof region;
    region.x1 = region.y1 = 2;
    uint32_t w, h;
    const char *gone = "not a live SolSession";
    CHECK_ERR(sol_session_step(session, 0, &info), SOL_STATUS_INVALID_ARGUMENT, gone);
    CHECK_ERR(sol_session_info(session, &info), SOL_STATUS_INVALID_ARGUMENT, gone);
    CHECK_ERR(sol_session_start(session), SOL_STATUS_INVALID_ARGUMENT, gone);
    CHECK_ERR(sol_session_stop(session), SOL_STATUS_INVALID_ARGUMENT, gone);
    CHECK_ERR(sol_session_size(session, &w, &h), SOL_STATUS_INVALID_ARGUMENT, gone);
    CHECK_ERR(sol_session_set_view(session, &view), SOL_STATUS_INVALID_ARGUMENT, gone);
    CHECK_ERR(sol_session_read_rgba8(session, SOL_DISPLAY_TONEMAP, rgba, sizeof rgba),
              SOL_STATUS_INVALID_ARGUMENT, gone);
    CHECK_ERR(sol_session_read_radiance(session, rgb, 8 * 8 * 3), SOL_STATUS_INVALID_ARGUMENT, gone);
    CHECK_ERR(sol_session_add_region(session, &region, NULL), SOL_STATUS_INVALID_ARGUMENT, gone);
    CHECK_ERR(sol_session_glare(session, &g), SOL_STATUS_INVALID_ARGUMENT, gone);
    CHECK_ERR(sol_session_save_hdr(session, "/tmp/never.hdr"), SOL_STATUS_INVALID_ARGUMENT, gone);
    sol_session_free(session); /* a second free is a no-op */

    sol_scene_free(scene);
    const char *dead = "not a live SolScene";
    double xyz[24];
    uint32_t idx[36], id = 0;
    uint64_t v = 0;
    box_mesh(1, 1, 1, 0.1, xyz, idx);
    SolSky sky;
    sol_sky_default(&sky);
    double ray[6] = {1, 1, 1, 0, 0, 1}, lux = 0;
    char path[1024];
    join(path, sizeof path, root, "samples/office/materials.rad");
    CHECK_ERR(sol_scene_load(scene, path), SOL_STATUS_INVALID_ARGUMENT, dead);
    CHECK_ERR(sol_scene_load_layer(scene, path, 3), SOL_STATUS_INVALID_ARGUMENT, dead);
    CHECK_ERR(sol_scene_version(scene, &v), SOL_STATUS_INVALID_ARGUMENT, dead);
    CHECK_ERR(sol_material_define(scene, "void plastic a 0 0 5 1 1 1 0 0", &id),
              SOL_STATUS_INVALID_ARGUMENT, dead);
    CHECK_ERR(sol_material_find(scene, "wall", &id), SOL_STATUS_INVALID_ARGUMENT, dead);
    CHECK_ERR(sol_mesh_add(scene, xyz, 8, idx, 12, 0, 0, &id), SOL_STATUS_INVALID_ARGUMENT, dead);
    CHECK_ERR(sol_mesh_replace(scene, 0, xyz, 8, idx, 12), SOL_STATUS_INVALID_ARGUMENT, dead);
    CHECK_ERR(sol_mesh_set_transform(scene, 0, IDENTITY), SOL_STATUS_INVALID_ARGUMENT, dead);
    CHECK_ERR(sol_mesh_set_material(scene, 0, 0), SOL_STATUS_INVALID_ARGUMENT, dead);
    CHECK_ERR(sol_mesh_remove(scene, 0), SOL_STATUS_INVALID_ARGUMENT, dead);
    CHECK_ERR(sol_layer_set_visible(scene, 0, 0), SOL_STATUS_INVALID_ARGUMENT, dead);
    CHECK_ERR(sol_sky_set(scene, &sky), SOL_STATUS_INVALID_ARGUMENT, dead);
    CHECK_ERR(sol_sensors_compute(scene, ray, 1, NULL, &lux, NULL), SOL_STATUS_INVALID_ARGUMENT, dead);
    CHECK_ERR(sol_session_new(scene, &view, &o, &session), SOL_STATUS_INVALID_ARGUMENT, dead);
    sol_scene_free(scene); /* a second free is a no-op */
    /* A pointer that was never a handle. */
    static int not_a_handle;
    CHECK_ERR(sol_scene_version((const SolScene *)&not_a_handle, &v), SOL_STATUS_INVALID_ARGUMENT,
              dead);
    sol_scene_free((SolScene *)&not_a_handle);
}

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: %s REPO_ROOT\n", argv[0]);
        return 2;
    }
    const char *root = argv[1];
    char tmp[] = "/tmp/solstice-c-session-XXXXXX";
    if (!mkdtemp(tmp)) {
        perror("mkdtemp");
        return 2;
    }
    printf("%s, ABI %u.%u\n", sol_version(), sol_abi_version() >> 16, sol_abi_version() & 0xFFFF);
    CHECK((sol_abi_version() >> 16) == SOL_ABI_VERSION_MAJOR, "ABI major");

    test_edits(root);
    test_session(root, tmp);
    test_null_and_invalid(root);
    test_freed_handles(root);

    rmdir(tmp);
    printf("%d checks, %d failures\n", checks, failures);
    return failures == 0 ? 0 : 1;
}
