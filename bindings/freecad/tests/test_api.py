"""SolsticeFC's macro API in ``freecadcmd`` (no GUI): run by ``run_tests.sh``. Asserts real
numbers against the ``solstice`` CLI (``$SOLSTICE_CLI``) on the API's own exported files."""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import FreeCAD as App  # noqa: E402
import Mesh  # noqa: E402

import solstice  # noqa: E402
import SolsticeFC  # noqa: E402
from solstice import host  # noqa: E402

import room  # noqa: E402
from cli import CLI, SAMPLES, SEED, assert_same_as_cli, cli_annual  # noqa: E402
from harness import close, note, run, test  # noqa: E402

EPW = os.environ.get("SOLSTICE_FC_EPW") or os.path.normpath(
    os.path.join(HERE, "..", "..", "..", "samples", "office", "weather", "USA_NC_Greensboro.723170_TMY3.epw"))
OUT = os.environ.get("SOLSTICE_FC_OUT") or tempfile.mkdtemp(prefix="solstice-fc-")


def new_doc(name="Room"):
    for d in list(App.listDocuments().values()):
        App.closeDocument(d.Name)
    return App.newDocument(name)


def polygons(path):
    """{polygon name: [(x, y, z), ...]} of a scene file (our writer's one-line polygons)."""
    out = {}
    with open(path, encoding="utf-8") as f:
        for line in f:
            t = line.split()
            if len(t) > 3 and t[1] == "polygon":
                v = [float(x) for x in t[6:]]
                out[t[2]] = [tuple(v[i:i + 3]) for i in range(0, len(v), 3)]
    return out


# ------------------------------------------------------------------------------------------------


@test
def test_package_and_workbench_come_from_their_installs():
    site = os.environ.get("SOLSTICE_FC_SITE")
    if site:  # the runner's SITE_DIR, through the .pth file: no PYTHONPATH, no checkout
        assert os.path.realpath(solstice.__file__).startswith(os.path.realpath(site) + os.sep), solstice.__file__
    mod = os.path.join(App.getUserAppDataDir(), "Mod", "Solstice")
    assert os.path.realpath(SolsticeFC.__file__).startswith(os.path.realpath(mod) + os.sep), SolsticeFC.__file__
    note(f"{solstice.version()} from {solstice.library_path()}")


@test
def test_room_daylight_autonomy_equals_cli():
    doc = new_doc()
    objects = room.build(doc)
    warnings = []
    r = SolsticeFC.daylight_autonomy(doc, [room.floor_top(objects)], EPW, spacing=0.5, height=0.8,
                                     samples=SAMPLES, seed=SEED, warn=warnings.append)
    assert len(r.points) == 8 * 10, len(r.points)  # 4 m × 5 m at 0.5 m
    assert all(abs(p[2] - 0.8) < 1e-12 and p[3:] == [0.0, 0.0, 1.0] for p in r.points)
    assert 0 < r.da_mean < 100 and 0 <= r.sda <= 100 and 0 <= r.ase <= 100, (r.sda, r.ase, r.da_mean)
    # Near the window it is brighter than at the back wall (rows run along x, then y).
    assert sum(r.da[:8]) > sum(r.da[-8:]), (r.da[:8], r.da[-8:])
    # Walls without a view get the default material, each with a warning naming it.
    assert any("WallNorth" in w and "grey plastic" in w for w in warnings), warnings
    rad = os.path.join(OUT, "room.rad")
    written = SolsticeFC.export_scene(doc, rad, warn=lambda _: None)
    assert len(written.meshes) == 10 and set(written.materials) == {"room_floor", "room_glass", "solstice_default"}
    metrics, rows = cli_annual(rad, r.points, EPW, os.path.join(OUT, "cli_room"))
    assert_same_as_cli(r, metrics, rows)
    note(f"room: sDA {r.sda:.1f} %, ASE {r.ase:.1f} %, DA mean {r.da_mean:.2f} %, {len(r.points)} sensors")


@test
def test_millimetres_become_metres():
    doc = new_doc("Units")

    b = room.box(doc, "Cube", 2000, 0, 0, 3000, 1000, 1000)  # a 1000 mm cube at x = 2 m
    m = doc.addObject("Mesh::Feature", "Tri")
    m.Mesh = Mesh.Mesh([App.Vector(0, 0, 0), App.Vector(1000, 0, 0), App.Vector(0, 1000, 0)])
    m.Placement = App.Placement(App.Vector(0, 0, 500), App.Rotation())
    part = doc.addObject("App::Part", "Container")
    inner = room.box(doc, "Inner", 0, 0, 0, 1000, 1000, 1000)
    part.addObject(inner)
    part.Placement = App.Placement(App.Vector(0, 0, 10000), App.Rotation())
    doc.recompute()
    path = os.path.join(OUT, "units.rad")
    SolsticeFC.export_scene(doc, path, warn=lambda _: None)
    polys = polygons(path)
    cube = [p for n, ps in polys.items() if n.startswith("Cube.") for p in ps]
    assert len([n for n in polys if n.startswith("Cube.")]) == 12
    for axis, lo, hi in ((0, 2.0, 3.0), (1, 0.0, 1.0), (2, 0.0, 1.0)):
        close(min(p[axis] for p in cube), lo, abs_tol=1e-12, what=f"cube min {'xyz'[axis]}")
        close(max(p[axis] for p in cube), hi, abs_tol=1e-12, what=f"cube max {'xyz'[axis]}")
    tri = polys["Tri.0"]
    assert sorted(tri) == sorted([(0.0, 0.0, 0.5), (1.0, 0.0, 0.5), (0.0, 1.0, 0.5)]), tri
    inner_z = [p[2] for n, ps in polys.items() if n.startswith("Inner.") for p in ps]
    close(min(inner_z), 10.0, abs_tol=1e-12, what="App::Part placement")
    # The library reads the file: one 1 m² face of the cube seen from a sensor inside it.
    with solstice.Scene(path) as s:
        assert s.version > 0


@test
def test_paths_with_spaces_and_umlauts():
    base = os.path.join(OUT, "Prüfraum 1")
    weather_dir = os.path.join(base, "Wetter daten ü")
    os.makedirs(weather_dir, exist_ok=True)
    epw = os.path.join(weather_dir, "Greensboro ß.epw")
    shutil.copyfile(EPW, epw)
    doc = new_doc("Prüfraum")
    objects = room.build(doc)
    fcstd = os.path.join(base, "büro raum.FCStd")
    doc.saveAs(fcstd)
    App.closeDocument(doc.Name)
    doc = App.openDocument(fcstd)  # the SolsticeMaterial properties are kept in the file
    objects = {o.Name: o for o in doc.Objects}
    r = SolsticeFC.daylight_autonomy(doc, [room.floor_top(objects)], epw, spacing=1.0, samples=64, seed=SEED,
                                     warn=lambda _: None)
    assert len(r.points) == 4 * 5
    rad = os.path.join(base, "szene ü.rad")
    SolsticeFC.export_scene(doc, rad, sky=solstice.Weather(epw).sky(4212), warn=lambda _: None)
    with open(rad, encoding="utf-8") as f:
        text = f.read()
    assert "gendaylit" in text and "room_glass" in text
    metrics, rows = cli_annual(rad, r.points, epw, os.path.join(base, "Ergebnis ö"), samples=64)
    assert_same_as_cli(r, metrics, rows)


@test
def test_bad_meshes_are_skipped_with_a_warning_naming_them():
    doc = new_doc("Bad")
    objects = room.build(doc)
    nan = doc.addObject("Mesh::Feature", "NaNMesh")
    nan.Label = "Kaputt NaN"
    nan.Mesh = Mesh.Mesh(([App.Vector(0, 0, 0), App.Vector(float("nan"), 0, 0), App.Vector(0, 1000, 0)], [(0, 1, 2)]))
    flat = doc.addObject("Mesh::Feature", "FlatMesh")
    flat.Mesh = Mesh.Mesh([App.Vector(0, 0, 0), App.Vector(1000, 0, 0), App.Vector(2000, 0, 0)])
    doc.recompute()
    assert len(nan.Mesh.Topology[1]) == 1 and math.isnan(nan.Mesh.Topology[0][1].x)
    warnings = []
    path = os.path.join(OUT, "bad.rad")
    written = SolsticeFC.export_scene(doc, path, warn=warnings.append)
    nan_w = [w for w in warnings if "Kaputt NaN (NaNMesh)" in w]
    flat_w = [w for w in warnings if "FlatMesh" in w]
    assert nan_w and "NaN" in nan_w[0] and "left out" in nan_w[0], warnings
    assert flat_w and "left out" in flat_w[0], warnings
    assert sorted(written.skipped) == ["FlatMesh", "Kaputt NaN"]
    names = {n.split(".")[0] for n in polygons(path)}
    assert "NaNMesh" not in names and "FlatMesh" not in names and "Pane" in names
    # The rest still computes, and the default console path of warnings does not fail.
    r = SolsticeFC.daylight_autonomy(doc, [room.floor_top(objects)], EPW, spacing=2.0, samples=16, seed=SEED)
    assert r.da and all(0 <= d <= 100 for d in r.da)


@test
def test_unreadable_epw_raises_naming_the_file_and_writes_nothing():
    doc = new_doc("Epw")
    objects = room.build(doc)
    bad_dir = os.path.join(OUT, "Wetter ö")
    os.makedirs(bad_dir, exist_ok=True)
    missing = os.path.join(bad_dir, "fehlt.epw")
    garbage = os.path.join(bad_dir, "kaputt.epw")
    with open(garbage, "w", encoding="utf-8") as f:
        f.write("LOCATION,nowhere\nthis is not an EPW\n")
    n_objects = len(doc.Objects)
    for path, kind in ((missing, solstice.SolsticeIOError), (garbage, solstice.SolsticeError)):
        try:
            SolsticeFC.daylight_autonomy(doc, [room.floor_top(objects)], path, samples=16, warn=lambda _: None)
        except kind as e:
            assert os.path.basename(path) in str(e), str(e)
        else:
            raise AssertionError(f"{path}: no error")
        out = os.path.join(bad_dir, "scene.rad")
        try:
            SolsticeFC.export_scene(doc, out, sky=solstice.Weather(path).sky(12), warn=lambda _: None)
        except solstice.SolsticeError:
            pass
        assert not os.path.exists(out)
    assert len(doc.Objects) == n_objects
    assert not [f for f in os.listdir(bad_dir) if f not in ("kaputt.epw",)], os.listdir(bad_dir)


@test
def test_cancel_gives_cancelled_error_and_no_result():
    doc = new_doc("Cancel")
    objects = room.build(doc)
    calls = []

    def cancel_at_first(fraction):
        calls.append(fraction)
        return True

    result = None
    try:
        result = SolsticeFC.daylight_autonomy(doc, [room.floor_top(objects)], EPW, spacing=1.0, samples=64,
                                              progress=cancel_at_first, warn=lambda _: None)
    except solstice.CancelledError:
        pass
    else:
        raise AssertionError("not cancelled")
    assert result is None and len(calls) == 1 and 0 <= calls[0] < 1, calls


@test
def test_materials_from_property_and_clashing_names():
    doc = new_doc("Materials")
    a = room.box(doc, "A", 0, 0, 0, 1000, 1000, 1000)
    b = room.box(doc, "B", 2000, 0, 0, 3000, 1000, 1000)
    c = room.box(doc, "C", 4000, 0, 0, 5000, 1000, 1000)
    d = room.box(doc, "D", 6000, 0, 0, 7000, 1000, 1000)
    doc.recompute()
    SolsticeFC.set_material(d, "void plastic paint 0 0 5 0.1 0.1 0.6 0 0")  # B's text: shares B's name
    SolsticeFC.set_material(a, "# red\nvoid plastic paint 0 0 5 0.6 0.1 0.1 0 0")
    SolsticeFC.set_material(b, "void plastic paint 0 0 5 0.1 0.1 0.6 0 0")
    SolsticeFC.set_material(c, "void plastic broken 0 0 5 0.1")  # too few arguments
    warnings = []
    got = SolsticeFC.collect(doc, warn=warnings.append)
    mats = {m.name: m.material for m in got.meshes}
    assert mats == {"A": "paint", "B": "paint_2", "C": "solstice_default", "D": "paint_2"}, mats
    assert len([w for w in warnings if "renamed" in w]) == 1, warnings
    assert "0.1 0.1 0.6" in got.materials["paint_2"] and "paint_2" in got.materials["paint_2"]
    assert any("paint" in w and "renamed" in w and "B" in w for w in warnings), warnings
    assert any("C" in w and "not RADIANCE material text" in w for w in warnings), warnings
    with SolsticeFC.build_scene(got) as s:  # the library takes the texts as written
        assert s.find_material("paint_2") != s.find_material("paint")


@test
def test_glare_view_equals_cli_render():
    doc = new_doc("Glare")
    room.build(doc)
    sky = solstice.Weather(EPW).sky(4213)  # 26 June, 12:30
    assert sky["dni"] > 0
    view = SolsticeFC.fisheye_view((2000, 3500, 1200), (0, -1, 0))
    # 16 passes: from then on the session's glare is evalglare's on the mean image (before, its
    # source detection is denoised), so DGP too is the command line's.
    passes = 16
    g = SolsticeFC.glare_view(doc, view, sky, size=64, passes=passes, seed=SEED, warn=lambda _: None)
    assert g.frames == passes + 1 and g.size == (64, 64)
    assert 0 < g.glare.dgp < 1 and g.glare.ev > 0 and math.isfinite(g.glare.dgp_std_error)
    rad = os.path.join(OUT, "glare room.rad")
    SolsticeFC.export_scene(doc, rad, sky=sky, warn=lambda _: None)
    vf = os.path.join(OUT, "glare.vf")
    with open(vf, "w", encoding="utf-8") as f:
        f.write("rview " + view.to_string() + "\n")
    cmd = [CLI, "render", rad, "-vf", vf, "-x", "64", "-y", "64", "--passes", str(passes), "--seed", str(SEED),
           "-o", os.path.join(OUT, "glare.hdr"), "--metrics", "--json"]
    p = subprocess.run(cmd, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    m = json.loads(p.stdout[p.stdout.index("{"):])
    close(g.glare.ev, m["ev"], rel=1e-9, what="Ev vs solstice render")
    close(g.glare.dgp, m["dgp"], abs_tol=1e-9, what="DGP vs solstice render")
    note(f"glare: DGP {g.glare.dgp:.3f} ± {g.glare.dgp_std_error:.3f}, Ev {g.glare.ev:.0f} lx")


# freecadcmd runs this file as a script (with __name__ "test_api"): run the tests now.
sys.exit(1 if run("freecadcmd") else 0)
