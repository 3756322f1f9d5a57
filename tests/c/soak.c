/*
 * Soak test of the Solstice C ABI, compiled by tests/c_abi.rs with gcc against
 * include/solstice.h and the built libsolstice.so (under AddressSanitizer + LeakSanitizer where
 * they work, else valgrind). Usage: soak REPO_ROOT. Exit status 0 = every check passed.
 *
 * 1,000 random edits (a seeded LCG picks layer toggles, transforms, material swaps, mesh
 * replace/add/remove and the odd sky change) are made to the sample office while a session
 * renders it in the background (sol_session_start, 64×64). Between edits the test reads the
 * image and the glare figures and checks that
 *   - the scene version of the image (SolFrameInfo.scene_version) never goes backwards and is
 *     always one that existed;
 *   - no image mixes versions: a black box right in front of the eye is shown and hidden by
 *     its own layer, so an image of a version with the box shown has a black centre and one
 *     with it hidden shows the glowing panel behind the box there, at exactly its radiance
 *     (each read is bracketed by two sol_session_info calls that must agree, so the image is
 *     known to be of that version);
 *   - glare figures are finite.
 * Then everything is freed: LeakSanitizer must find no leak, and the live heap and the resident
 * set (/proc/self/statm, both printed) must be back to their values before the scene existed,
 * within a small tolerance. Under valgrind (the fallback checker, ~40× slower) 250 edits.
 * About 6 s under ASan on two cores.
 */
#define _GNU_SOURCE
#include "solstice.h"

#include <malloc.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static int failures = 0;
static int checks = 0;

#define CHECK(cond, ...)                                                                \
    do {                                                                                \
        checks++;                                                                       \
        if (!(cond)) {                                                                  \
            failures++;                                                                 \
            if (failures <= 50) {                                                       \
                fprintf(stderr, "FAIL %s:%d: %s: ", __FILE__, __LINE__, #cond);         \
                fprintf(stderr, __VA_ARGS__);                                           \
                fprintf(stderr, "\n");                                                  \
            }                                                                           \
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

/* ---------------------------------------------------------------------------------------- */
/* Memory accounting: the live heap as the allocator sees it (ASan's own counter under ASan,
 * glibc's mallinfo2 otherwise), and the process's resident set from /proc/self/statm. */

#if defined(__SANITIZE_ADDRESS__)
/* A small quarantine (ASan's default keeps 256 MiB of freed blocks resident), so that the
 * resident set, too, can be compared with its baseline. ASAN_OPTIONS still overrides it. */
const char *__asan_default_options(void);
const char *__asan_default_options(void) { return "quarantine_size_mb=4"; }
size_t __sanitizer_get_current_allocated_bytes(void);
static size_t heap_bytes(void) { return __sanitizer_get_current_allocated_bytes(); }
#define HEAP_COUNTER "ASan allocated bytes"
#else
static size_t heap_bytes(void) {
    struct mallinfo2 mi = mallinfo2();
    return mi.uordblks + mi.hblkhd;
}
#define HEAP_COUNTER "mallinfo2 in-use bytes"
#endif

/* Valgrind preloads its vgpreload_*.so into the program it runs. */
static int under_valgrind(void) {
    const char *p = getenv("LD_PRELOAD");
    return p != NULL && strstr(p, "vgpreload") != NULL;
}

/* Resident pages (the second field of /proc/self/statm), 0 if unreadable. */
static long statm_resident(void) {
    long size = 0, resident = 0;
    FILE *f = fopen("/proc/self/statm", "r");
    if (f) {
        if (fscanf(f, "%ld %ld", &size, &resident) != 2) {
            resident = 0;
        }
        fclose(f);
    }
    return resident;
}

/* ---------------------------------------------------------------------------------------- */

/* Knuth's MMIX LCG: reproducible on every platform. */
static uint64_t lcg_state = 20241213;
static uint32_t rnd(uint32_t n) {
    lcg_state = lcg_state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (uint32_t)((lcg_state >> 33) % n);
}
static double rnd_unit(void) { return rnd(1u << 30) / (double)(1u << 30); }

static double now_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

static void sleep_ms(int ms) {
    struct timespec t = {ms / 1000, (ms % 1000) * 1000000L};
    nanosleep(&t, NULL);
}

/* An axis-aligned box: 8 vertices, 12 triangles, faces outward. */
static void box_mesh(double cx, double cy, double cz, double hx, double hy, double hz,
                     double xyz[24], uint32_t idx[36]) {
    for (int i = 0; i < 8; i++) {
        xyz[3 * i + 0] = cx + ((i & 1) ? hx : -hx);
        xyz[3 * i + 1] = cy + ((i & 2) ? hy : -hy);
        xyz[3 * i + 2] = cz + ((i & 4) ? hz : -hz);
    }
    static const uint32_t faces[36] = {
        0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
        2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5,
    };
    memcpy(idx, faces, sizeof faces);
}

/* A random box in the back half of the room (y 3…7.8), behind the eye at y = 0.9 that looks
 * south (−y), so it never covers the centre of the view. */
static void random_box(double xyz[24], uint32_t idx[36]) {
    double hx = 0.05 + 0.2 * rnd_unit(), hy = 0.05 + 0.2 * rnd_unit(), hz = 0.05 + 0.2 * rnd_unit();
    box_mesh(0.4 + 2.8 * rnd_unit(), 3.3 + 4.2 * rnd_unit(), 0.3 + 2.2 * rnd_unit(), hx, hy, hz,
             xyz, idx);
}

#define EDITS 1000        /* edits of the measured soak (a 100-edit round warms up first) */
#define MAX_MESHES 64
#define BOX_LAYER 100u    /* the black box in front of the eye */
#define FIRST_LAYER 1u    /* random meshes go on layers 1…4 */
#define N_LAYERS 4u
#define SIZE 64
#define CENTRE 3          /* half-width of the checked centre square, pixels */
#define HISTORY_LEN (EDITS + 16)
/* The glow panel's luminance: 179 lm/W × 50 W/sr/m². */
#define PANEL_LUMINANCE (179.0 * 50.0)

/* What each scene version looked like: whether the box was shown. */
typedef struct {
    uint64_t first;       /* version of the loaded scene */
    uint64_t last;        /* newest version so far */
    uint8_t *box_shown;   /* indexed by version - first */
} History;

static int history_known(const History *h, uint64_t v) { return v >= h->first && v <= h->last; }

static void history_push(History *h, uint64_t v, int box_shown) {
    CHECK(v > h->last, "version did not increase: %llu after %llu", (unsigned long long)v,
          (unsigned long long)h->last);
    if (v <= h->last || v - h->first >= HISTORY_LEN) {
        fprintf(stderr, "soak: version %llu outside the history; giving up\n", (unsigned long long)v);
        exit(1);
    }
    /* Every version in between existed with the previous state (none is expected). */
    for (uint64_t k = h->last + 1; k < v; k++) {
        h->box_shown[k - h->first] = h->box_shown[h->last - h->first];
    }
    h->box_shown[v - h->first] = (uint8_t)box_shown;
    h->last = v;
}

typedef struct {
    SolSession *session;
    uint32_t w, h;
    float *rgb;
    uint8_t *rgba;
    uint64_t last_seen;   /* newest image version seen so far */
    int reads, consistent_reads, dark_checks, bright_checks, torn, glare_reads, glare_restarted;
} Reader;

static double luminance(const float *rgb) {
    return 179.0 * (0.265 * rgb[0] + 0.670 * rgb[1] + 0.065 * rgb[2]);
}

/* Read the image (radiance and tone-mapped) bracketed by two info calls; check the versions
 * and, when both agree, the centre against the box state of that version. Returns 1 if the
 * image was checked against its version. */
static int read_and_check(Reader *r, const History *hist, int with_glare) {
    SolFrameInfo before, after;
    memset(&before, 0, sizeof before);
    memset(&after, 0, sizeof after);
    before.size = after.size = sizeof before;
    CHECK_STATUS(sol_session_info(r->session, &before), SOL_OK);
    if (before.frames_total == 0) {
        return 0; /* nothing rendered yet */
    }
    size_t n = (size_t)r->w * r->h;
    CHECK_STATUS(sol_session_read_radiance(r->session, r->rgb, n * 3), SOL_OK);
    CHECK_STATUS(sol_session_read_rgba8(r->session, SOL_DISPLAY_TONEMAP, r->rgba, n * 4), SOL_OK);
    CHECK_STATUS(sol_session_info(r->session, &after), SOL_OK);
    r->reads++;

    /* Versions only increase and are versions that existed. */
    CHECK(before.scene_version >= r->last_seen && after.scene_version >= before.scene_version,
          "image versions went backwards: %llu, then %llu, then %llu",
          (unsigned long long)r->last_seen, (unsigned long long)before.scene_version,
          (unsigned long long)after.scene_version);
    CHECK(history_known(hist, before.scene_version) && history_known(hist, after.scene_version),
          "image of a version that never existed: %llu / %llu (known %llu…%llu)",
          (unsigned long long)before.scene_version, (unsigned long long)after.scene_version,
          (unsigned long long)hist->first, (unsigned long long)hist->last);
    if (after.scene_version > r->last_seen) {
        r->last_seen = after.scene_version;
    }

    if (with_glare) {
        SolGlare g;
        memset(&g, 0, sizeof g);
        g.size = sizeof g;
        SolStatus gs = sol_session_glare(r->session, &g);
        if (gs == SOL_STATUS_INVALID_ARGUMENT) {
            /* An edit between the reads restarted the image: until frame 0 of the new version
             * is done there is no frame to evaluate (documented). Only acceptable if info now
             * says so. */
            SolFrameInfo now;
            memset(&now, 0, sizeof now);
            now.size = sizeof now;
            CHECK_STATUS(sol_session_info(r->session, &now), SOL_OK);
            CHECK(now.frames_total == 0 || now.scene_version != after.scene_version,
                  "glare failed with %u frames of version %llu: %s", now.frames_total,
                  (unsigned long long)now.scene_version, last_error());
            r->glare_restarted++;
            return 0;
        }
        CHECK_STATUS(gs, SOL_OK);
        CHECK(g.frames >= 1 && isfinite(g.ev) && g.ev >= 0 && isfinite(g.dgp) && g.dgp >= 0 &&
                  g.dgp <= 1 && isfinite(g.ugr) && isfinite(g.dgp_std_error) &&
                  g.ev_std_error >= 0,
              "glare: %u frames, Ev %g ± %g, DGP %g, UGR %g", g.frames, g.ev, g.ev_std_error,
              g.dgp, g.ugr);
        r->glare_reads++;
    }

    if (before.scene_version != after.scene_version || !history_known(hist, after.scene_version)) {
        return 0; /* a new version arrived during the read: the image's version is unknown */
    }
    r->consistent_reads++;
    int shown = hist->box_shown[after.scene_version - hist->first];
    /* The centre square: black when the box is shown, the lit window view when not. */
    double lmax = 0, lmin = INFINITY;
    int rgba_max = 0;
    for (uint32_t y = r->h / 2 - CENTRE; y < r->h / 2 + CENTRE; y++) {
        for (uint32_t x = r->w / 2 - CENTRE; x < r->w / 2 + CENTRE; x++) {
            size_t i = (size_t)y * r->w + x;
            double l = luminance(&r->rgb[3 * i]);
            lmax = l > lmax ? l : lmax;
            lmin = l < lmin ? l : lmin;
            for (int c = 0; c < 3; c++) {
                rgba_max = r->rgba[4 * i + c] > rgba_max ? r->rgba[4 * i + c] : rgba_max;
            }
        }
    }
    if (shown) {
        r->dark_checks++;
        CHECK(lmax < 1e-3 && rgba_max <= 1,
              "version %llu (box shown, %u frames): centre luminance up to %g cd/m2, RGBA %d",
              (unsigned long long)after.scene_version, after.frames_total, lmax, rgba_max);
        r->torn += !(lmax < 1e-3);
    } else {
        r->bright_checks++;
        CHECK(fabs(lmin / PANEL_LUMINANCE - 1) < 1e-3 && fabs(lmax / PANEL_LUMINANCE - 1) < 1e-3 &&
                  rgba_max > 100,
              "version %llu (box hidden, %u frames): centre luminance %g to %g cd/m2 (panel %g), "
              "RGBA %d",
              (unsigned long long)after.scene_version, after.frames_total, lmin, lmax,
              PANEL_LUMINANCE, rgba_max);
        r->torn += !(fabs(lmin / PANEL_LUMINANCE - 1) < 1e-3 && fabs(lmax / PANEL_LUMINANCE - 1) < 1e-3);
    }
    return 1;
}

/* Wait (polling) until the session shows the newest version, then check it. */
static void wait_and_check(Reader *r, const History *hist) {
    double deadline = now_s() + 20.0;
    SolFrameInfo info;
    memset(&info, 0, sizeof info);
    info.size = sizeof info;
    for (;;) {
        CHECK_STATUS(sol_session_info(r->session, &info), SOL_OK);
        if (info.frames_total >= 1 && info.scene_version == hist->last) {
            break;
        }
        if (now_s() > deadline) {
            CHECK(0, "the session never rendered version %llu (at %llu)",
                  (unsigned long long)hist->last, (unsigned long long)info.scene_version);
            return;
        }
        sleep_ms(1);
    }
    CHECK(read_and_check(r, hist, 1), "no consistent read of the newest version %llu",
          (unsigned long long)hist->last);
}

typedef struct {
    uint32_t id;
    int live;
} SoakMesh;

static void soak(const char *root, int edits) {
    static const char *files[] = {"samples/office/materials.rad", "samples/office/office.rad",
                                  "samples/office/sky_clear.rad"};
    SolScene *scene = NULL;
    CHECK_STATUS(sol_scene_new(&scene), SOL_OK);
    for (int i = 0; i < 3; i++) {
        char path[1024];
        snprintf(path, sizeof path, "%s/%s", root, files[i]);
        CHECK_STATUS(sol_scene_load(scene, path), SOL_OK);
    }
    /* Materials for the swaps, and the black box 0.25…0.45 m in front of the eye. */
    static const char *names[] = {"wall", "desk", "floor", "ceiling", "obstruction"};
    uint32_t materials[7];
    for (int i = 0; i < 5; i++) {
        CHECK_STATUS(sol_material_find(scene, names[i], &materials[i]), SOL_OK);
    }
    uint32_t black = 0;
    CHECK_STATUS(sol_material_define(scene, "void plastic soak_black 0 0 5 0 0 0 0 0", &black), SOL_OK);
    CHECK_STATUS(sol_material_define(scene, "void plastic soak_red 0 0 5 .7 .1 .1 0 0", &materials[5]),
                 SOL_OK);
    materials[6] = black;
    double xyz[24];
    uint32_t idx[36];
    box_mesh(1.2, 0.55, 1.2, 0.1, 0.1, 0.1, xyz, idx);
    uint32_t box = 0;
    CHECK_STATUS(sol_mesh_add(scene, xyz, 8, idx, 12, black, BOX_LAYER, &box), SOL_OK);
    int box_shown = 1;
    /* A glowing panel 0.6 m in front of the eye, beyond the box: with the box hidden the centre
     * of the view shows exactly the panel's radiance in every frame (frame 0 included; a glass
     * pane in between would not do, as each camera ray picks reflection or transmission at
     * random); with the box shown the centre is black. */
    uint32_t glow = 0, panel = 0;
    CHECK_STATUS(sol_material_define(scene, "void glow soak_glow 0 0 4 50 50 50 0", &glow), SOL_OK);
    box_mesh(1.2, 0.3, 1.2, 0.25, 0.02, 0.25, xyz, idx);
    CHECK_STATUS(sol_mesh_add(scene, xyz, 8, idx, 12, glow, 0, &panel), SOL_OK);

    SoakMesh meshes[MAX_MESHES];
    int n_meshes = 0;
    for (; n_meshes < 8; n_meshes++) {
        random_box(xyz, idx);
        meshes[n_meshes].live = 1;
        CHECK_STATUS(sol_mesh_add(scene, xyz, 8, idx, 12, materials[rnd(7)],
                                  FIRST_LAYER + rnd(N_LAYERS), &meshes[n_meshes].id),
                     SOL_OK);
    }
    uint8_t layer_shown[N_LAYERS] = {1, 1, 1, 1};

    History hist;
    CHECK_STATUS(sol_scene_version(scene, &hist.first), SOL_OK);
    hist.last = hist.first;
    hist.box_shown = calloc(HISTORY_LEN, 1);
    hist.box_shown[0] = (uint8_t)box_shown;

    /* The glare view: seated eye facing the window (samples/office/views/fisheye.vf). */
    SolView view;
    CHECK_STATUS(sol_view_parse("-vta -vp 1.2 0.9 1.2 -vd 0 -1 0 -vu 0 0 1 -vh 180 -vv 180", &view),
                 SOL_OK);
    SolSessionOptions o;
    sol_session_options_default(&o);
    o.width = o.height = SIZE;
    o.seed = 5;
    Reader r;
    memset(&r, 0, sizeof r);
    CHECK_STATUS(sol_session_new(scene, &view, &o, &r.session), SOL_OK);
    CHECK_STATUS(sol_session_size(r.session, &r.w, &r.h), SOL_OK);
    r.rgb = malloc(sizeof(float) * 3 * r.w * r.h);
    r.rgba = malloc(4 * (size_t)r.w * r.h);
    CHECK_STATUS(sol_session_start(r.session), SOL_OK);
    CHECK(sol_session_step(r.session, 1, NULL) == SOL_STATUS_INVALID_ARGUMENT,
          "stepping a running session");
    wait_and_check(&r, &hist);

    int counts[8] = {0};
    double t0 = now_s();
    for (int e = 0; e < edits; e++) {
        int kind = e % 250 == 125 ? 7 : (int)rnd(7);
        /* A random live mesh (there are always some: removal keeps at least 4). */
        int pick = (int)rnd((uint32_t)n_meshes);
        while (!meshes[pick].live) {
            pick = (pick + 1) % n_meshes;
        }
        uint32_t mesh = meshes[pick].id;
        int live = 0;
        for (int i = 0; i < n_meshes; i++) {
            live += meshes[i].live;
        }
        if (kind == 5 && (live >= 24 || n_meshes == MAX_MESHES)) {
            kind = 6;
        }
        if (kind == 6 && live <= 4) {
            kind = n_meshes < MAX_MESHES ? 5 : 2;
        }
        counts[kind]++;
        switch (kind) {
        case 0: /* the box: the edit whose effect on the image is known */
            box_shown = !box_shown;
            CHECK_STATUS(sol_layer_set_visible(scene, BOX_LAYER, (uint8_t)box_shown), SOL_OK);
            break;
        case 1: { /* another layer */
            uint32_t l = rnd(N_LAYERS);
            layer_shown[l] = !layer_shown[l];
            CHECK_STATUS(sol_layer_set_visible(scene, FIRST_LAYER + l, layer_shown[l]), SOL_OK);
            break;
        }
        case 2: { /* a rotation about z at the mesh's place, and a shift of up to 0.3 m */
            double a = 0.3 * (rnd_unit() - 0.5), c = cos(a), s = sin(a);
            double m[16] = {c, -s, 0, 0.3 * (rnd_unit() - 0.5), s, c, 0, 0.3 * (rnd_unit() - 0.5),
                            0, 0, 1, 0.2 * (rnd_unit() - 0.5), 0, 0, 0, 1};
            CHECK_STATUS(sol_mesh_set_transform(scene, mesh, m), SOL_OK);
            break;
        }
        case 3:
            CHECK_STATUS(sol_mesh_set_material(scene, mesh, materials[rnd(7)]), SOL_OK);
            break;
        case 4:
            random_box(xyz, idx);
            CHECK_STATUS(sol_mesh_replace(scene, mesh, xyz, 8, idx, 12), SOL_OK);
            break;
        case 5:
            random_box(xyz, idx);
            meshes[n_meshes].live = 1;
            CHECK_STATUS(sol_mesh_add(scene, xyz, 8, idx, 12, materials[rnd(7)],
                                      FIRST_LAYER + rnd(N_LAYERS), &meshes[n_meshes].id),
                         SOL_OK);
            n_meshes++;
            break;
        case 6:
            CHECK_STATUS(sol_mesh_remove(scene, mesh), SOL_OK);
            meshes[pick].live = 0;
            break;
        case 7: { /* the sky (rarely: gendaylit runs in the library) */
            SolSky sky;
            sol_sky_default(&sky);
            sky.kind = SOL_SKY_PEREZ;
            sky.hour = 10;
            sky.direct_normal_irradiance = 600 + 200 * rnd_unit();
            sky.diffuse_horizontal_irradiance = 100;
            CHECK_STATUS(sol_sky_set(scene, &sky), SOL_OK);
            break;
        }
        }
        uint64_t v = 0;
        CHECK_STATUS(sol_scene_version(scene, &v), SOL_OK);
        history_push(&hist, v, box_shown);

        /* Reads while it renders: often a quick one, every 50 edits one of the newest version. */
        if (e % 50 == 49) {
            wait_and_check(&r, &hist);
        } else if (e % 4 == 0) {
            sleep_ms(1 + (int)rnd(3));
            read_and_check(&r, &hist, e % 20 == 0);
        }
    }
    double elapsed = now_s() - t0;
    wait_and_check(&r, &hist);
    CHECK_STATUS(sol_session_stop(r.session), SOL_OK);
    SolFrameInfo info;
    memset(&info, 0, sizeof info);
    info.size = sizeof info;
    CHECK_STATUS(sol_session_info(r.session, &info), SOL_OK);
    CHECK(info.scene_version == hist.last, "final image version %llu, scene %llu",
          (unsigned long long)info.scene_version, (unsigned long long)hist.last);

    printf("soak: %d edits in %.1f s (box %d, layers %d, transforms %d, materials %d, replaces %d, "
           "adds %d, removes %d, skies %d), versions %llu…%llu\n",
           edits, elapsed, counts[0], counts[1], counts[2], counts[3], counts[4], counts[5],
           counts[6], counts[7], (unsigned long long)hist.first, (unsigned long long)hist.last);
    printf("soak: %d reads, %d of a known version (%d box shown, %d hidden), %d glare reads "
           "(%d met a restarted image), %d inconsistent\n",
           r.reads, r.consistent_reads, r.dark_checks, r.bright_checks, r.glare_reads,
           r.glare_restarted, r.torn);
    CHECK(hist.last - hist.first == (uint64_t)edits, "%llu versions for %d edits",
          (unsigned long long)(hist.last - hist.first), edits);
    CHECK(r.dark_checks >= edits / 200 && r.bright_checks >= edits / 200,
          "too few checked images: %d dark, %d bright", r.dark_checks, r.bright_checks);
    CHECK(r.glare_reads >= edits / 50, "only %d glare reads", r.glare_reads);

    /* Free in the order a host might: the scene first (the session keeps its contents). */
    sol_scene_free(scene);
    sol_session_free(r.session);
    free(r.rgb);
    free(r.rgba);
    free(hist.box_shown);
}

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: %s REPO_ROOT\n", argv[0]);
        return 2;
    }
    const char *root = argv[1];
    printf("%s, ABI %u.%u\n", sol_version(), sol_abi_version() >> 16, sol_abi_version() & 0xFFFF);
    const long page_kib = sysconf(_SC_PAGESIZE) / 1024;
    /* Valgrind (the fallback checker) runs one thread at a time, some 40× slower: fewer edits
     * keep it near a minute, and its queue of freed blocks (20 MB) stays resident. */
    const int valgrind = under_valgrind();
    const int edits = valgrind ? EDITS / 4 : EDITS;
    const long rss_slack_kib = valgrind ? 48 * 1024 : 16 * 1024;
    if (valgrind) {
        printf("running under valgrind: %d edits\n", edits);
    }

    /* A first, short round: one-time allocations (worker threads, lazily built tables, the
     * allocator's caches) then exist before the baseline is taken. */
    soak(root, 100);
    size_t heap0 = heap_bytes();
    long rss0 = statm_resident();
    double t = now_s();
    soak(root, edits);
    size_t heap1 = heap_bytes();
    long rss1 = statm_resident();

    printf("memory: /proc/self/statm resident %ld KiB before the scene, %ld KiB after freeing "
           "(%+ld KiB)\n",
           rss0 * page_kib, rss1 * page_kib, (rss1 - rss0) * page_kib);
    printf("memory: %s %zu before, %zu after (%+ld)\n", HEAP_COUNTER, heap0, heap1,
           (long)heap1 - (long)heap0);
    printf("soak total %.1f s\n", now_s() - t);
    /* The heap must be back to its baseline: exactly under ASan (its counter sees every thread's
     * allocations); glibc's mallinfo2 counts only the main arena (and nothing under valgrind),
     * so allow a little slack there. The resident set may keep some freed pages (allocator
     * caches, ASan's 4 MiB quarantine, valgrind's freed-block queue), hence a tolerance of
     * 16 MiB (48 MiB under valgrind), well below what one leaked frame buffer per edit
     * (1,000 × 64 × 64 × 24 bytes ≈ 94 MiB) would add. */
    CHECK((long)heap1 - (long)heap0 < 256 * 1024, "heap grew by %ld bytes",
          (long)heap1 - (long)heap0);
    CHECK(rss1 - rss0 < rss_slack_kib / page_kib, "resident memory grew by %ld KiB",
          (rss1 - rss0) * page_kib);

    printf("%d checks, %d failures\n", checks, failures);
    return failures == 0 ? 0 : 1;
}
