"""The helpers CAD hosts build on: sky text, weather hours, glass conversion (from the library)
and solstice.host (materials, mesh checks, sensor grids, scene files)."""

from __future__ import annotations

import math

import pytest

import solstice
from solstice import host

from conftest import OFFICE

EPW = OFFICE / "weather" / "USA_NC_Greensboro.723170_TMY3.epw"
SITE = dict(latitude=36.1, longitude=-79.95, utc_offset_hours=-5, month=6, day=21, hour=10.5)


def office_scene() -> solstice.Scene:
    scene = solstice.Scene(OFFICE / "materials.rad")
    scene.load(OFFICE / "office.rad")
    return scene


def grid_points(n: int = 6):
    rows = [line.split() for line in (OFFICE / "grid.pts").read_text().splitlines() if line.strip()]
    return [[float(x) for x in r] for r in rows[:: max(1, len(rows) // n)][:n]]


def test_glass_transmissivity_is_radiance_conversion():
    # RADIANCE's rule: a 0.88 clear pane is glass 0.96 (tn = 0.95842).
    assert solstice.glass_transmissivity(0.88) == pytest.approx(0.95842, abs=1e-4)
    assert solstice.glass_transmissivity(0.0) == 0.0
    with pytest.raises(solstice.InvalidArgumentError, match="exceeds"):
        solstice.glass_transmissivity(0.95)
    with pytest.raises(solstice.InvalidArgumentError, match="finite"):
        solstice.glass_transmissivity(float("nan"))


@pytest.mark.parametrize(
    "kind, extra",
    [("perez", dict(dni=650.0, dhi=110.0)), ("cie_clear_sun", {}), ("cie_overcast", dict(dhi=120.0)), ("uniform", dict(zenith_radiance=20.0))],
)
def test_sky_text_gives_the_sky_set_sky_gives(tmp_path, kind, extra):
    points = grid_points()
    a = office_scene()
    a.set_sky(kind, **SITE, **extra)
    text = solstice.sky_rad_text(kind, **SITE, **extra)
    assert "sky_glow" in text and "ground_glow" in text
    sky_file = tmp_path / "sky.rad"
    sky_file.write_text(text)
    b = office_scene()
    b.load(sky_file)
    la, _ = a.sensors(points, seed=3, max_samples=256, min_samples=256)
    lb, _ = b.sensors(points, seed=3, max_samples=256, min_samples=256)
    assert list(la) == list(lb)  # the same sky, so the same computation bit for bit
    assert min(la) > 0


def test_sky_text_errors_name_the_field():
    with pytest.raises(solstice.InvalidArgumentError, match="latitude"):
        solstice.sky_rad_text("perez", latitude=95.0, dni=100, dhi=50)
    with pytest.raises(TypeError, match="unknown sky field 'azimuth'"):
        solstice.sky_rad_text("perez", azimuth=3.0)


def test_weather_sky_reads_the_hour_from_the_file():
    lines = EPW.read_text().splitlines()
    head = lines[0].split(",")
    lat, lon, tz = float(head[6]), float(head[7]), float(head[8])
    with solstice.Weather(EPW) as w:
        for hour in (1, 4000, 8760):
            rec = lines[8 + hour - 1].split(",")  # eight header lines
            sky = w.sky(hour)
            assert sky["kind"] == "perez"
            assert (sky["latitude"], sky["longitude"], sky["utc_offset_hours"]) == (lat, lon, tz)
            assert (sky["month"], sky["day"]) == (int(rec[1]), int(rec[2]))
            assert sky["hour"] == int(rec[3]) - 0.5  # mid-hour, as gendaymtx
            assert (sky["dni"], sky["dhi"]) == (float(rec[14]), float(rec[15]))
        with pytest.raises(solstice.InvalidArgumentError, match="hour 0 is out of range"):
            w.sky(0)
        # The hour's sky is usable as it is.
        s = office_scene()
        s.set_sky(**w.sky(4000))
        assert "gendaylit" in solstice.sky_rad_text(**w.sky(4000))


def test_unreadable_weather_names_the_file(tmp_path):
    bad = tmp_path / "Prüf raum" / "bad.epw"
    bad.parent.mkdir()
    bad.write_text("not a weather file\n")
    with pytest.raises(solstice.ParseError, match="bad.epw"):
        solstice.Weather(bad)
    with pytest.raises(solstice.SolsticeIOError, match="missing.epw"):
        solstice.Weather(tmp_path / "missing.epw")


def test_material_texts():
    assert host.plastic("Wall paint", (0.5, 0.4, 0.3), 0.02, 0.1) == "void plastic Wall_paint 0 0 5 0.5 0.4 0.3 0.02 0.1"
    assert host.metal("Alu", (0.8, 0.8, 0.8)).startswith("void metal Alu 0 0 5 0.8 0.8 0.8 0.9 0")
    g = host.glass("Glas ü", (0.88, 0.88, 0.7))
    assert g.startswith("void glass Glas__ 0 0 3 0.958")
    tn = [float(x) for x in g.split()[-3:]]
    assert tn[2] == pytest.approx(solstice.glass_transmissivity(0.7), rel=1e-5)
    with pytest.raises(solstice.InvalidArgumentError, match="colour"):
        host.plastic("bad", (1.5, 0, 0))
    # White "glass" is more than a pane transmits: lowered with a warning naming it, or refused.
    warnings = []
    assert host.glass("Clear", (1.0, 1.0, 0.5), warnings).startswith("void glass Clear 0 0 3 0.99998 0.99998 0.545")
    assert warnings == ["material 'Clear': transmittance 1 is more than a clear pane transmits (0.9183): using 0.9183"]
    with pytest.raises(solstice.InvalidArgumentError, match="material 'Clear': transmittance 1 is more"):
        host.glass("Clear", (1.0, 1.0, 1.0))
    assert host.srgb_to_linear(1.0) == 1.0 and host.srgb_to_linear(0.5) == pytest.approx(0.21404, abs=1e-5)
    with solstice.Scene() as s:  # every text is a material the library accepts
        for text in (host.DEFAULT_MATERIAL, g, host.metal("m", (0.5, 0.5, 0.5), 0.95, 0.05)):
            s.define_material(text)


def test_check_mesh_names_the_object():
    quad = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
    v, t, w = host.check_mesh("Desk", quad, [(0, 1, 2), (0, 2, 3), (0, 0, 1), (0, 1, 1)])
    assert t == [(0, 1, 2), (0, 2, 3)] and w == ["object 'Desk': 2 of 4 triangles are degenerate and were left out"]
    _, t, w = host.check_mesh("Flat", [(0, 0, 0), (1, 0, 0), (2, 0, 0)], [(0, 1, 2)])
    assert t == [] and "object 'Flat' has no triangle with an area" in w[0]
    with pytest.raises(solstice.InvalidArgumentError, match="object 'Broken': vertex 1 coordinate y is nan"):
        host.check_mesh("Broken", [(0, 0, 0), (1, float("nan"), 0), (0, 1, 0)], [(0, 1, 2)])
    with pytest.raises(solstice.InvalidArgumentError, match="index 7 is out of range"):
        host.check_mesh("Far", quad, [(0, 1, 7)])


def test_sensor_grid_on_floors():
    # A 3 m × 2 m floor at 0.5 m: 6 × 4 cells, centres 0.25 m in, 0.8 m up.
    g = host.sensor_grid([(0, 0, 0), (3, 0, 0), (3, 2, 0), (0, 2, 0)], [(0, 1, 2), (0, 2, 3)], 0.5, 0.8)
    assert len(g) == 24 and len(g.cell_faces) == 24 and len(g.cell_vertices) == 96
    assert g.points[0] == (0.25, 0.25, 0.8, 0.0, 0.0, 1.0) and g.points[-1] == (2.75, 1.75, 0.8, 0.0, 0.0, 1.0)
    # Drawn upside down (normal -z) it still looks up; an L-shaped floor keeps only its cells.
    down = host.sensor_grid([(0, 0, 1), (0, 2, 1), (3, 2, 1), (3, 0, 1)], [(0, 1, 2), (0, 2, 3)], 0.5, 0.8)
    assert sorted(down.points) == sorted((x, y, 1.8, 0.0, 0.0, 1.0) for x, y, _, *_ in g.points)
    ell = [(0, 0, 0), (2, 0, 0), (2, 1, 0), (1, 1, 0), (1, 2, 0), (0, 2, 0)]
    el = host.sensor_grid(ell, [(0, 1, 2), (0, 2, 3), (0, 3, 4), (0, 4, 5)], 0.5, 0.75)
    assert len(el) == 12  # 3 m² of floor at 0.25 m² per cell
    assert all(not (x > 1 and y > 1) for x, y, *_ in el.points)
    # A sloped floor: sensors along its own normal.
    ramp = host.sensor_grid([(0, 0, 0), (2, 0, 0), (2, 2, 1), (0, 2, 1)], [(0, 1, 2), (0, 2, 3)], 0.5, 0.5)
    nz = 2 / math.sqrt(5)
    assert ramp.normal == pytest.approx((0.0, -1 / math.sqrt(5), nz))
    with pytest.raises(solstice.InvalidArgumentError, match="spacing"):
        host.sensor_grid(ell, [(0, 1, 2)], 0.0)
    with pytest.raises(solstice.InvalidArgumentError, match="falls on the floor"):
        host.sensor_grid([(0, 0, 0), (0.1, 0, 0), (0, 0.1, 0)], [(0, 1, 2)], 1.0)


def test_rad_writer_gives_the_library_its_own_scene(tmp_path):
    """A room written by RadWriter and loaded gives the same sensors as the same meshes added
    through the ABI; a failed export leaves the previous file as it was."""
    floor = [(0, 0, 0), (4, 0, 0), (4, 3, 0), (0, 3, 0)]
    ceiling = [(0, 0, 2.7), (0, 3, 2.7), (4, 3, 2.7), (4, 0, 2.7)]
    tris = [(0, 1, 2), (0, 2, 3)]
    mats = [host.plastic("floor", (0.2, 0.2, 0.2)), host.plastic("ceiling", (0.8, 0.8, 0.8))]
    sky = dict(latitude=36.1, longitude=-79.95, utc_offset_hours=-5, month=3, day=21, hour=12, dni=0, dhi=200)
    path = tmp_path / "Prüf raum" / "room.rad"
    path.parent.mkdir()
    with host.RadWriter(path) as rad:
        rad.comment("test room\nsecond line")
        for m in mats:
            rad.material(m)
        rad.mesh("Floor", "floor", floor, tris)
        rad.mesh("Ceiling", "ceiling", ceiling, tris)
        rad.sky(solstice.sky_rad_text("perez", **sky))
    assert rad.triangles == 4
    pts = [[1, 1, 0.8, 0, 0, 1], [3, 2, 0.8, 0, 0, -1]]
    with solstice.Scene(path) as a, solstice.Scene() as b:
        for m in mats:
            b.define_material(m)
        b.add_mesh(floor, tris, b.find_material("floor"))
        b.add_mesh(ceiling, tris, b.find_material("ceiling"))
        b.set_sky("perez", **sky)
        la, _ = a.sensors(pts, seed=5, min_samples=512, max_samples=512)
        lb, _ = b.sensors(pts, seed=5, min_samples=512, max_samples=512)
        assert list(la) == pytest.approx(list(lb), rel=1e-9)
        assert la[0] > 0 and la[1] > 0
    before = path.read_text()
    with pytest.raises(RuntimeError):
        with host.RadWriter(path) as rad:
            rad.material(mats[0])
            raise RuntimeError("host failed mid-export")
    assert path.read_text() == before
    assert [p.name for p in path.parent.iterdir()] == ["room.rad"]  # no temporary file left


def test_points_file_round_trip(tmp_path):
    pts = [(0.1, 0.2, 0.8, 0.0, 0.0, 1.0), (1 / 3, 2.5, 0.8, 0.0, 0.0, 1.0)]
    p = tmp_path / "grid.pts"
    host.write_points(p, pts)
    back = [tuple(float(x) for x in line.split()) for line in p.read_text().splitlines()]
    assert back == pts


def test_colour_scale_is_the_library_palette():
    assert host.colour_scale(0, 0, 100) == (0.0, 0.0, 1.0)
    assert host.colour_scale(100, 0, 100) == (1.0, 0.0, 0.0)
    assert host.colour_scale(250, 0, 100) == (1.0, 0.0, 0.0)
    r, g, b = host.colour_scale(37.5, 0, 100)  # green peaks at 0.375
    assert (r, g, b) == pytest.approx((0.0, 1.0, 0.0), abs=1e-3)
    legend = host.legend_entries(0, 100, 5)
    assert [v for v, _ in legend] == [0, 25, 50, 75, 100]
    with pytest.raises(solstice.InvalidArgumentError):
        host.colour_scale(float("nan"), 0, 1)


def test_render_paths_give_solstice_render_pixel_for_pixel(tmp_path):
    """A host's final render: a session with render_paths and N + 1 frames is `solstice render
    --passes N` of the same file and seed (the default session paths are another, faster
    estimator of the same image)."""
    import json
    import subprocess

    from conftest import cli_path

    exe = cli_path()
    if exe is None:
        pytest.skip("no solstice command line beside the library or above it")
    files = [OFFICE / "materials.rad", OFFICE / "office.rad", OFFICE / "sky_clear.rad"]
    view = solstice.View.from_file(OFFICE / "views" / "fisheye.vf")
    passes, seed = 4, 9
    with solstice.Scene(files[0]) as scene:
        for f in files[1:]:
            scene.load(f)
        figures = {}
        for render_paths in (True, False):
            with solstice.Session(scene, view, width=64, height=64, seed=seed, max_frames=passes + 1, render_paths=render_paths) as s:
                while not s.info.converged:
                    s.step(1000)
                figures[render_paths] = s.glare()
    out = subprocess.run(
        [str(exe), "render", *map(str, files), *view.to_string().split(), "-x", "64", "-y", "64", "--passes", str(passes),
         "--seed", str(seed), "-o", str(tmp_path / "r.hdr"), "--metrics", "--json", "--quiet"],
        check=True, capture_output=True, text=True,
    )
    cli = json.loads(out.stdout)
    assert figures[True].ev == pytest.approx(cli["ev"], rel=1e-12)
    assert figures[True].ev != figures[False].ev  # the session's own paths are other samples
    assert figures[False].ev == pytest.approx(cli["ev"], abs=4 * figures[False].ev_std_error)
    with pytest.raises(solstice.InvalidArgumentError, match="render_paths"):
        solstice.Session(solstice.Scene(), view, render_paths=2)
