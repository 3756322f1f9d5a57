"""Acceptance test: the sample office built from NumPy arrays renders the same glare as the
office loaded from its RADIANCE file, within the reported standard errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

import solstice
from conftest import OFFICE, read_obj_groups, read_rad_definitions

SIZE = 128  # picture size: a frame takes ~0.25 s on two cores (~0.9 s at 256 × 256)
SECONDS = 1.0  # rendering time of the array-built session...
MIN_FRAMES = 5  # ...and at least this many frames, for standard errors from 4 path-traced frames
SEED = 11


def build_office_from_arrays() -> tuple[solstice.Scene, dict]:
    """The office from NumPy arrays: materials defined one by one from materials.rad's text,
    one mesh per `usemtl` run of office.obj, and the clear sky file."""
    scene = solstice.Scene()
    ids = {}
    for text in read_rad_definitions(OFFICE / "materials.rad"):
        name = text.split()[2]
        ids[name] = scene.define_material(text)
        assert scene.find_material(name) == ids[name]
    meshes = 0
    triangles = 0
    for material, verts, tris in read_obj_groups(OFFICE / "office.obj"):
        v = np.asarray(verts, dtype=np.float64)
        t = np.asarray(tris, dtype=np.int64)
        assert v.shape[1] == 3 and t.shape[1] == 3
        scene.add_mesh(v, t, ids[material])
        meshes += 1
        triangles += len(t)
    assert triangles == 230 and meshes > 10
    scene.load(OFFICE / "sky_clear.rad")
    return scene, ids


def build_office_from_files() -> solstice.Scene:
    scene = solstice.Scene()
    for f in ("materials.rad", "office.rad", "sky_clear.rad"):
        scene.load(OFFICE / f)
    return scene


def agree(a: float, se_a: float, b: float, se_b: float, k: float = 5.0, floor: float = 0.0) -> bool:
    """|a − b| within k combined standard errors (plus an absolute floor for ties at 0)."""
    return abs(a - b) <= k * math.hypot(se_a, se_b) + floor


def test_fisheye_view_file():
    view = solstice.View.from_string((OFFICE / "views" / "fisheye.vf").read_text())
    assert view.kind == 2 and view.vp == (1.2, 0.9, 1.2) and view.vd == (0.0, -1.0, 0.0)
    assert view.vh == 180.0 and view.vv == 180.0


# fisheye.vf: the glare view, facing the window with the sun in view (DGP saturates at 1).
# sunlit.vf: from the back of the room, the sun out of view (DGP ≈ 0.23): a DGP that can differ.
@pytest.mark.parametrize("view_file", ["fisheye.vf", "sunlit.vf"])
def test_office_from_numpy_arrays_matches_rad_file(view_file, tmp_path):
    view = solstice.View.from_string((OFFICE / "views" / view_file).read_text())

    scene, ids = build_office_from_arrays()
    v0 = scene.version
    with scene, solstice.Session(scene, view, width=SIZE, height=SIZE, seed=SEED) as session:
        assert session.scene is scene
        w, h = session.size
        assert (w, h) == (SIZE, SIZE)
        info = session.run(SECONDS, budget_ms=200)
        while info.frames_total < MIN_FRAMES:
            info = session.step(100)
        info = session.info
        assert info.frames_total >= MIN_FRAMES, info
        assert info.scene_version == v0

        rgba = session.read_rgba8()
        assert rgba.shape == (h, w, 4) and rgba.dtype == np.uint8
        assert (rgba[..., 3] == 255).all()
        lit = (rgba[..., :3].max(axis=2) > 10).mean()
        assert lit > 0.5, f"only {lit:.0%} of the pixels are not black"
        fc = session.read_rgba8("falsecolor")
        assert fc.shape == (h, w, 4) and (fc[..., :3] != rgba[..., :3]).any()

        rad = session.read_radiance()
        assert rad.shape == (h, w, 3) and rad.dtype == np.float32
        assert np.isfinite(rad).all() and (rad >= 0).all() and rad.max() > 1.0

        # A task region at the centre of the view and a cone towards desk 1 (unnamed).
        centre = session.add_region("rect", x0=w // 2 - 8, y0=h // 2 - 8, x1=w // 2 + 8, y1=h // 2 + 8, name="centre")
        desk = session.add_region("cone", direction=(0.5, -0.1, -0.6), half_angle_deg=10, surround_half_angle_deg=30)
        g = session.glare()
        assert g.frames == info.frames_total
        for name in ("ev", "dgp", "dgps", "ugr"):
            value, se = getattr(g, name), getattr(g, name + "_std_error")
            assert math.isfinite(value) and math.isfinite(se) and se >= 0, (name, value, se)
        # DGP is clipped to 1 (evalglare's); DGPs = 6.22e-5·Ev + 0.184 is not.
        assert 0.0 <= g.dgp <= 1.0 and g.dgps >= 0.184 and g.ev > 100
        assert g.n_sources >= 1
        assert g.ev_std_error > 0 and g.dgps_std_error > 0
        assert [r.name for r in g.regions] == ["centre", "region 1"] and (centre, desk) == (0, 1)
        for r in g.regions:
            assert r.tal > 0 and math.isfinite(r.tal_std_error) and r.contrast > 0
            assert abs(r.crd * r.contrast - 1) < 1e-9 and r.crv == max(r.contrast, r.crd) >= 1
        session.save_hdr(tmp_path / "office.hdr")
        assert (tmp_path / "office.hdr").read_bytes().startswith(b"#?RADIANCE")
        frames = info.frames_total

    # The same office loaded from office.rad, rendered for the same number of frames.
    with build_office_from_files() as ref_scene:
        with solstice.Session(ref_scene, view, width=SIZE, height=SIZE, seed=SEED, max_frames=frames) as ref:
            while not ref.step(500).converged:
                pass
            assert ref.info.frames_total == frames
            r = ref.glare()
            ref_rgba = ref.read_rgba8()
    print(f"{view_file}: arrays: DGP {g.dgp:.4f} ± {g.dgp_std_error:.4f}, Ev {g.ev:.0f} ± {g.ev_std_error:.0f} lx; "
          f"office.rad: DGP {r.dgp:.4f} ± {r.dgp_std_error:.4f}, Ev {r.ev:.0f} ± {r.ev_std_error:.0f} lx; "
          f"{frames} frames")
    assert agree(g.dgp, g.dgp_std_error, r.dgp, r.dgp_std_error, floor=1e-3), (g, r)
    assert agree(g.ev, g.ev_std_error, r.ev, r.ev_std_error, floor=1.0), (g, r)
    assert agree(g.dgps, g.dgps_std_error, r.dgps, r.dgps_std_error, floor=1e-3), (g, r)
    # Same geometry, same view: the tone-mapped pictures look alike (mean grey level).
    assert abs(float(rgba[..., :3].mean()) - float(ref_rgba[..., :3].mean())) < 8.0


def test_sensors_and_sky_from_arrays():
    """Sensors on the array-built office under a Perez sky set through the API."""
    scene, _ = build_office_from_arrays()
    with scene:
        scene.set_sky("perez", latitude=42.36, longitude=-71.06, utc_offset_hours=-5, month=3, day=21,
                      hour=10, dni=800, dhi=100)
        points = np.array([[1.8, 0.5, 0.8, 0, 0, 1], [1.8, 7.8, 0.8, 0, 0, 1]])
        lux, se = scene.sensors(points, time_budget_s=5, target_error=0.05)
        assert lux.shape == (2,) and se.shape == (2,)
        assert np.isfinite(lux).all() and (lux > 1).all() and (se >= 0).all()
        assert lux[0] > lux[1], "daylight falls off with depth"


def test_luminance_along_rays():
    """Scene.luminance: the uniform sky is 10 W/sr/m² in every direction (1790 cd/m²) and its
    ground glow 2 W/sr/m² (358 cd/m²); a luminance meter in the office looking at the sky
    through the window reads the sky times the glazing's transmissivity, less than outside."""
    with solstice.Scene() as scene:
        scene.load(str(OFFICE / "sky_uniform.rad"))
        rays = np.array([[0, 0, 0, 0, 0, 1], [5, -3, 2, 0, 0, -7]], dtype=float)
        cd, se = scene.luminance(rays, seed=3, target_error=0.01)
        assert cd.shape == (2,) and se.shape == (2,)
        assert abs(cd[0] - 1790.0) < 1e-3 * 1790.0 and abs(cd[1] - 358.0) < 1e-3 * 358.0, cd
        scene.load(str(OFFICE / "materials.rad"))
        scene.load(str(OFFICE / "office.rad"))
        inside, _ = scene.luminance([[1.8, 1.0, 1.2, -0.1, -1, 0.7]], seed=3, target_error=0.01)
        assert 0.6 * 1790.0 < inside[0] < 0.95 * 1790.0, inside
        with pytest.raises(solstice.InvalidArgumentError, match="rays"):
            scene.luminance([[0, 0, 0, 0, 0, 0]])


def test_display_filter_switches():
    """ABI 1.8: ``Session(display_filter=False)`` shows the unfiltered mean, byte for byte what
    ``read_rgba8(unfiltered=True)`` shows for one read of a filtered session; the radiance is the
    same either way; a bad value is refused naming the field."""
    view = solstice.View.from_string((OFFICE / "views" / "sunlit.vf").read_text())
    with build_office_from_files() as scene:
        shown = {}
        for flt in (True, False):
            with solstice.Session(scene, view, width=32, height=32, seed=5, display_filter=flt) as s:
                for _ in range(3):
                    s.step(0)
                shown[flt] = (s.read_rgba8(), s.read_rgba8(unfiltered=True), s.read_rgba8(), s.read_radiance())
                shown[flt, "fc"] = (s.read_rgba8("falsecolor"), s.read_rgba8("falsecolor", unfiltered=True))
        filtered, unfiltered, again, rad = shown[True]
        assert (filtered != unfiltered).any(), "after 2 full frames the filter changes the display"
        assert (again == filtered).all(), "unfiltered=True holds for one read only"
        off, off_flag, off_again, off_rad = shown[False]
        assert (off == unfiltered).all() and (off_flag == unfiltered).all() and (off_again == unfiltered).all()
        assert (rad == off_rad).all(), "the filter never touches the radiance"
        assert (shown[True, "fc"][1] == shown[False, "fc"][0]).all()
        assert (shown[True, "fc"][0] != shown[True, "fc"][1]).any()
        with pytest.raises(solstice.InvalidArgumentError, match="options->display_filter is 2"):
            solstice.Session(scene, view, width=8, height=8, display_filter=2)
