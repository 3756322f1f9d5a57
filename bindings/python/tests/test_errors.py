"""Errors, lifetimes, the ABI check, edits during background rendering, and the NumPy-free
fallback."""

from __future__ import annotations

import array
import gc
import math
import os
import shutil
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import solstice
from solstice import _core, _ffi
from conftest import OFFICE

GREY = "void plastic grey 0 0 5 .5 .5 .5 0 0"
BLACK = "void plastic black 0 0 5 0 0 0 0 0"
# A unit square in the z = 0 plane, facing up.
SQUARE_V = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
SQUARE_T = [[0, 1, 2], [0, 2, 3]]
SMALL_VIEW = "-vtv -vp 0.5 0.5 2 -vd 0 0 -1 -vu 0 1 0 -vh 60 -vv 60"
# Glare needs a fisheye here: evalglare's check (which the library applies) refuses perspective
# pictures whose corners are all black, as frame 0 of SMALL_VIEW's are (see the README).
FISHEYE_VIEW = "-vta -vp 0.5 0.5 2 -vd 0 0 -1 -vu 0 1 0 -vh 180 -vv 180"


@pytest.fixture
def scene():
    with solstice.Scene() as s:
        s.set_sky("uniform", zenith_radiance=10)
        yield s


def expect(exc_type, *fragments):
    """pytest.raises that also checks the message holds every fragment."""

    class _Ctx:
        def __enter__(self):
            self.ctx = pytest.raises(exc_type)
            self.info = self.ctx.__enter__()
            return self.info

        def __exit__(self, *exc):
            handled = self.ctx.__exit__(*exc)
            message = str(self.info.value)
            for f in fragments:
                assert f in message, f"{f!r} not in {message!r}"
            return handled

    return _Ctx()


# ------------------------------------------------------------------------------------------------
# Versions and the ABI check


def test_versions():
    assert solstice.version().startswith("solstice ")
    major, minor = solstice.abi_version()
    assert major == solstice.ABI_MAJOR == 1 and minor >= 0
    assert Path(solstice.library_path()).is_file()


def test_abi_major_is_checked():
    _ffi.check_abi(1 << 16 | 7)  # any minor of major 1 is fine
    with expect(solstice.LibraryError, "ABI 2.0", "major 1"):
        _ffi.check_abi(2 << 16)
    with expect(solstice.LibraryError, "ABI 0.3"):
        _ffi.check_abi(3)


@pytest.fixture(scope="module")
def fake_lib(tmp_path_factory):
    """A shared library exporting only sol_abi_version, returning major 2."""
    if shutil.which("gcc") is None:
        pytest.skip("gcc is needed to build a fake library")
    d = tmp_path_factory.mktemp("fake")
    src = d / "fake.c"
    src.write_text("unsigned sol_abi_version(void) { return 2u << 16; }\n")
    so = d / "libfake.so"
    subprocess.run(["gcc", "-shared", "-fPIC", "-o", str(so), str(src)], check=True)
    return so


def test_wrong_library_is_refused(fake_lib, tmp_path):
    with expect(solstice.LibraryError, "ABI 2.0", str(fake_lib)):
        _ffi.load_library(fake_lib)
    with expect(solstice.LibraryError, "not found"):
        _ffi.load_library(tmp_path / "missing.so")
    not_a_lib = tmp_path / "garbage.so"
    not_a_lib.write_bytes(b"not an ELF file")
    with expect(solstice.LibraryError, "cannot load"):
        _ffi.load_library(not_a_lib)
    # A real library that is not Solstice (libm has no sol_abi_version).
    import ctypes.util

    libm = ctypes.util.find_library("m")
    if libm:
        with expect(solstice.LibraryError, "not a Solstice library"):
            _ffi.load_library(libm if os.path.isabs(libm) else _find_abs(libm))


def _find_abs(name: str) -> str:
    for d in ("/lib/x86_64-linux-gnu", "/usr/lib/x86_64-linux-gnu", "/lib64", "/usr/lib64", "/lib", "/usr/lib"):
        if os.path.exists(os.path.join(d, name)):
            return os.path.join(d, name)
    pytest.skip(f"cannot locate {name}")


def test_import_fails_with_wrong_major(fake_lib):
    """SOLSTICE_LIB is honoured and `import solstice` refuses another ABI major."""
    env = dict(os.environ, SOLSTICE_LIB=str(fake_lib))
    code = textwrap.dedent(
        """
        try:
            import solstice
        except Exception as e:
            print(type(e).__name__, e)
        else:
            print("imported")
        """
    )
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.startswith("LibraryError") and "ABI 2.0" in out.stdout, out.stdout + out.stderr


# ------------------------------------------------------------------------------------------------
# Invalid inputs: each raises the status's exception with the library's message


def test_mesh_errors(scene):
    grey = scene.define_material(GREY)
    v0 = scene.version
    bad = np.array(SQUARE_V, dtype=float)
    bad[1, 2] = np.nan
    with expect(solstice.InvalidArgumentError, "sol_mesh_add", "vertex 1", "coordinate z", "NaN") as e:
        scene.add_mesh(bad, SQUARE_T, grey)
    assert e.value.status == _ffi.SOL_STATUS_INVALID_ARGUMENT
    assert e.value.status_name == "SOL_STATUS_INVALID_ARGUMENT"
    assert isinstance(e.value, ValueError) and isinstance(e.value, solstice.SolsticeError)
    with expect(solstice.InvalidArgumentError, "sol_mesh_add", "triangle 1 index 4 is out of range"):
        scene.add_mesh(SQUARE_V, [[0, 1, 2], [0, 2, 4]], grey)
    with expect(solstice.InvalidArgumentError, "sol_mesh_add", "no material 999"):
        scene.add_mesh(SQUARE_V, SQUARE_T, 999)
    with expect(solstice.InvalidArgumentError, "vertex 0", "inf"):
        scene.add_mesh([[math.inf, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], grey)
    # Shapes and C ranges are checked before the call.
    with expect(solstice.InvalidArgumentError, "vertices has shape"):
        scene.add_mesh([[0, 0], [1, 0]], [[0, 1, 0]], grey)
    with expect(solstice.InvalidArgumentError, "triangles holds -1"):
        scene.add_mesh(SQUARE_V, [[0, 1, -1]], grey)
    with expect(solstice.InvalidArgumentError, "dtype float"):
        scene.add_mesh(SQUARE_V, [[0, 1, 2.5]], grey)
    with expect(solstice.InvalidArgumentError, "material is -1"):
        scene.add_mesh(SQUARE_V, SQUARE_T, -1)
    assert scene.version == v0, "failed edits must not change the scene"

    m = scene.add_mesh(SQUARE_V, SQUARE_T, grey, layer=3)
    assert scene.version == v0 + 1
    with expect(solstice.InvalidArgumentError, "sol_mesh_replace", "vertex 0"):
        scene.replace_mesh(m, [[np.nan, 0, 0]], [])
    with expect(solstice.InvalidArgumentError, "sol_mesh_set_transform", "singular"):
        scene.set_transform(m, np.diag([0.0, 0.0, 0.0, 1.0]))
    with expect(solstice.InvalidArgumentError, "sol_mesh_set_transform", "last row"):
        scene.set_transform(m, [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [1, 0, 0, 1]])
    with expect(solstice.InvalidArgumentError, "non-finite"):
        scene.set_transform(m, [[1, 0, 0, np.nan], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    with expect(solstice.InvalidArgumentError, "matrix has 3 rows"):
        scene.set_transform(m, np.eye(4)[:3])
    with expect(solstice.InvalidArgumentError, "sol_mesh_set_material", "no material 77"):
        scene.set_material(m, 77)
    with expect(solstice.InvalidArgumentError, "sol_mesh_set_material", "no mesh 50"):
        scene.set_material(50, grey)
    with expect(solstice.InvalidArgumentError, "sol_layer_set_visible", "'visible' is 2"):
        scene.set_layer_visible(3, 2)
    scene.remove_mesh(m)
    with expect(solstice.InvalidArgumentError, "sol_mesh_remove", f"mesh {m} was removed"):
        scene.remove_mesh(m)


def test_material_load_and_sky_errors(scene, tmp_path):
    with expect(solstice.ParseError, "sol_material_define"):
        scene.define_material("void plastic half 0 0 5 1 2")
    with expect(solstice.InvalidArgumentError, "sol_material_define", "exactly one definition"):
        scene.define_material(GREY + "\n" + BLACK)
    with expect(solstice.InvalidArgumentError, "sol_material_find", "'nonesuch'"):
        scene.find_material("nonesuch")
    with expect(solstice.SolsticeIOError, "sol_scene_load", "/nonexistent/x.rad") as e:
        scene.load("/nonexistent/x.rad")
    assert isinstance(e.value, OSError)
    (tmp_path / "scene.xyz").write_text("")
    with expect(solstice.InvalidArgumentError, ".xyz"):
        scene.load(tmp_path / "scene.xyz", layer=2)
    (tmp_path / "broken.rad").write_text("void plastic p\n0\n0\n5 1 1 1 0 0\np polygon x\n0\n0\n7 0 0 0 1 0\n")
    with expect(solstice.ParseError, "broken.rad"):
        scene.load(tmp_path / "broken.rad")
    with expect(solstice.InvalidArgumentError, "sol_sky_set", "sky->kind is 99"):
        scene.set_sky(99)
    with expect(solstice.InvalidArgumentError, "kind is 'sunny'"):
        scene.set_sky("sunny")
    with expect(solstice.InvalidArgumentError, "sky->month is 13"):
        scene.set_sky("cie_overcast", month=13)
    with expect(solstice.InvalidArgumentError, "sky->latitude"):
        scene.set_sky("perez", latitude=math.nan, dni=100, dhi=50)
    with expect(solstice.InvalidArgumentError, "sky->zenith_radiance"):
        scene.set_sky("uniform", zenith_radiance=-1)
    with expect(solstice.InvalidArgumentError, "sol_sensors_compute", "rays[8]", "sensor 1"):
        scene.sensors([[0, 0, 0, 0, 0, 1], [0, 0, math.nan, 0, 0, 1]])
    with expect(solstice.InvalidArgumentError, "options->use_portals"):
        scene.sensors([[0, 0, 0, 0, 0, 1]], use_portals=2)
    with expect(solstice.InvalidArgumentError, "points has shape"):
        scene.sensors([[0, 0, 0, 1]])
    lux, se = scene.sensors(np.zeros((0, 6)))
    assert len(lux) == 0 and len(se) == 0


def test_view_errors():
    for text, fragment in (
        ("-vtq", "sol_view_parse"),
        ("-vp 1 2", "sol_view_parse"),
        ("hello world", "'hello' is not a view option"),
        ("-vta -vd 0 0 0", "sol_view_parse"),
    ):
        with expect(solstice.SolsticeError, fragment):
            solstice.View.from_string(text)
    with expect(solstice.InvalidArgumentError, "View.kind is 'fisheye'"):
        solstice.View(kind="fisheye")
    v = solstice.View.from_string("VIEW= -vth -vp 1 2 3 -vd 0 -1 0 -vh 170 -vv 170")
    assert (v.kind, v.vp, v.vh) == (3, (1.0, 2.0, 3.0), 170.0)
    assert solstice.View.from_string(v.to_string()) == v
    d = solstice.View.default()
    assert (d.kind, d.vd, d.vh) == (0, (0.0, 1.0, 0.0), 45.0)
    assert solstice.View(kind="a") .kind == 2


def test_session_errors(scene, tmp_path):
    grey = scene.define_material(GREY)
    scene.add_mesh(SQUARE_V, SQUARE_T, grey)
    bad_view = solstice.View.from_string(SMALL_VIEW)
    bad_view.vd = (0, 0, 0)
    with expect(solstice.InvalidArgumentError, "sol_session_new", "view"):
        solstice.Session(scene, bad_view)
    nan_view = solstice.View.from_string(SMALL_VIEW)
    nan_view.vh = math.nan
    with expect(solstice.InvalidArgumentError, "sol_session_new", "non-finite"):
        solstice.Session(scene, nan_view)
    wrong_kind = solstice.View.from_string(SMALL_VIEW)
    wrong_kind.kind = 9
    with expect(solstice.InvalidArgumentError, "view->kind is 9"):
        solstice.Session(scene, wrong_kind)
    with expect(solstice.InvalidArgumentError, "options->stop_metric is 9"):
        solstice.Session(scene, SMALL_VIEW, stop_metric=9)
    with expect(solstice.InvalidArgumentError, "stop_metric is 'speed'"):
        solstice.Session(scene, SMALL_VIEW, stop_metric="speed")
    with expect(solstice.InvalidArgumentError, "options->stop_target"):
        solstice.Session(scene, SMALL_VIEW, stop_metric="dgp", stop_target=0)
    with expect(solstice.InvalidArgumentError, "options->width/height"):
        solstice.Session(scene, SMALL_VIEW, width=0)
    with expect(solstice.InvalidArgumentError, "options->falsecolor_min/max"):
        solstice.Session(scene, SMALL_VIEW, falsecolor_min=100, falsecolor_max=10)
    with expect(solstice.InvalidArgumentError, "options->min_weight"):
        solstice.Session(scene, SMALL_VIEW, min_weight=2)
    with expect(solstice.InvalidArgumentError, "engine is 'cuda'"):
        solstice.Session(scene, SMALL_VIEW, engine="cuda")
    with expect(solstice.InvalidArgumentError, "options->engine is 7"):
        solstice.Session(scene, SMALL_VIEW, engine=7)
    # The CPU engine, chosen or by default, says so in every frame's info (ABI 1.7).
    with solstice.Session(scene, SMALL_VIEW, width=8, height=8, engine="cpu") as s:
        assert s.step(0).engine == "cpu" and s.info.engine == "cpu"

    with solstice.Session(scene, SMALL_VIEW, width=32, height=32, max_frames=3) as s:
        with expect(solstice.InvalidArgumentError, "sol_session_glare", "no frame"):
            s.glare()
        with expect(solstice.InvalidArgumentError, "sol_session_read_rgba8", "no frame"):
            s.read_rgba8()
        with expect(solstice.InvalidArgumentError, "sol_session_save_hdr"):
            s.save_hdr(tmp_path / "x.hdr")
        with expect(solstice.InvalidArgumentError, "sol_session_step", "budget_ms"):
            s.step(math.nan)
        s.step(0)
        with expect(solstice.InvalidArgumentError, "'mode' is 5"):
            s.read_rgba8(5)
        with expect(solstice.InvalidArgumentError, "mode is 'sepia'"):
            s.read_rgba8("sepia")
        with expect(solstice.InvalidArgumentError, "region->kind is 7"):
            s.add_region(7)
        with expect(solstice.InvalidArgumentError, "region rectangle", "outside the 32×32"):
            s.add_region("rect", x0=0, y0=0, x1=40, y1=10)
        with expect(solstice.InvalidArgumentError, "region->direction"):
            s.add_region("cone", direction=(0, 0, 0), half_angle_deg=5)
        with expect(solstice.InvalidArgumentError, "region->half_angle_deg"):
            s.add_region("cone", direction=(0, 0, -1), half_angle_deg=0)
        with expect(solstice.SolsticeIOError, "sol_session_save_hdr", "/nonexistent/dir/x.hdr"):
            s.save_hdr("/nonexistent/dir/x.hdr")
        with expect(solstice.InvalidArgumentError, "sol_session_set_view"):
            s.set_view(bad_view)
        s.start()
        with expect(solstice.InvalidArgumentError, "sol_session_step", "background"):
            s.step(10)
        s.stop()
        s.stop()  # stopping a stopped session does nothing


def test_closed_handles(scene):
    grey = scene.define_material(GREY)
    scene.add_mesh(SQUARE_V, SQUARE_T, grey)
    s = solstice.Session(scene, SMALL_VIEW, width=16, height=16)
    s.close()
    s.close()  # idempotent
    assert s.closed
    for call in (lambda: s.step(1), lambda: s.info, lambda: s.read_rgba8(), lambda: s.glare(), s.start):
        with expect(solstice.ClosedError, "the session is closed") as e:
            call()
        assert e.value.status_name == "SOL_STATUS_INVALID_ARGUMENT"

    other = solstice.Scene()
    other.close()
    assert other.closed and "closed" in repr(other)
    for call in (
        lambda: other.version,
        lambda: other.add_mesh(SQUARE_V, SQUARE_T, 0),
        lambda: other.load(OFFICE / "materials.rad"),
        lambda: other.set_layer_visible(0, False),
        lambda: solstice.Session(other, SMALL_VIEW),
    ):
        with expect(solstice.ClosedError, "the scene is closed"):
            call()


def test_session_outlives_closed_scene():
    """A session keeps its Scene object and the library keeps the scene's contents."""
    scene = solstice.Scene()
    scene.set_sky("uniform", zenith_radiance=10)
    grey = scene.define_material(GREY)
    scene.add_mesh(SQUARE_V, SQUARE_T, grey)
    session = solstice.Session(scene, SMALL_VIEW, width=16, height=16)
    assert session.scene is scene
    scene.close()
    del scene
    gc.collect()
    assert session.step(1).frames_total >= 1
    assert session.read_radiance().max() > 0
    session.close()


def test_context_managers_free_deterministically():
    with solstice.Scene() as scene:
        with solstice.Session(scene, SMALL_VIEW, width=8, height=8) as s:
            pass
        assert s.closed and not scene.closed
    assert scene.closed


# ------------------------------------------------------------------------------------------------
# Edits while a session renders in the background


def test_edits_during_background_session(scene):
    grey = scene.define_material(GREY)
    black = scene.define_material(BLACK)
    floor = scene.add_mesh([[-5, -5, 0], [5, -5, 0], [5, 5, 0], [-5, 5, 0]], SQUARE_T, grey)
    box = scene.add_mesh(SQUARE_V, SQUARE_T, black, layer=1)
    with solstice.Session(scene, FISHEYE_VIEW, width=32, height=32) as s:
        s.start()
        s.start()  # starting a running session does nothing
        seen = []
        versions = [scene.version]
        for k in range(8):
            if k % 2:
                scene.set_layer_visible(1, k % 4 == 1)
            else:
                t = np.eye(4)
                t[0, 3] = 0.1 * k
                scene.set_transform(box, t)
            scene.set_material(floor, grey if k % 3 else black)
            versions.append(scene.version)
            assert versions[-1] > versions[-2]
            time.sleep(0.02)
            info = s.info
            seen.append(info.scene_version)
            if info.frames_total:
                assert s.read_rgba8().shape == (32, 32, 4)
                assert math.isfinite(s.glare().ev)
        # The background thread catches up with the last version.
        deadline = time.monotonic() + 20
        while s.info.scene_version != scene.version or s.info.frames_total < 1:
            assert time.monotonic() < deadline, "the session never rendered the last version"
            time.sleep(0.01)
        s.stop()
        seen.append(s.info.scene_version)
        assert seen == sorted(seen), f"image versions went backwards: {seen}"
        assert all(v in versions or v == 0 for v in seen), (seen, versions)
        assert s.info.scene_version == versions[-1]


# ------------------------------------------------------------------------------------------------
# Without NumPy: lists in, array.array / bytes out


def test_without_numpy(monkeypatch, scene):
    monkeypatch.setattr(_core, "np", None)
    grey = scene.define_material(GREY)
    scene.add_mesh(SQUARE_V, SQUARE_T, grey)  # nested lists
    flat = scene.add_mesh([c for v in SQUARE_V for c in v], [i for t in SQUARE_T for i in t], grey)
    scene.set_transform(flat, [1, 0, 0, 2, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1])
    with expect(solstice.InvalidArgumentError, "vertices[1] has 2 values"):
        scene.add_mesh([[0, 0, 0], [1, 0]], [[0, 1, 0]], grey)
    with expect(solstice.InvalidArgumentError, "triangles[0] is -2"):
        scene.add_mesh(SQUARE_V, [[0, 1, -2]], grey)
    lux, se = scene.sensors([[0.5, 0.5, 1, 0, 0, 1]], target_error=0.05)
    assert isinstance(lux, array.array) and lux[0] > 1000 and se[0] >= 0
    with solstice.Session(scene, SMALL_VIEW, width=16, height=16, max_frames=2) as s:
        s.step(100)
        rgba = s.read_rgba8()
        assert isinstance(rgba, bytes) and len(rgba) == 16 * 16 * 4
        rad = s.read_radiance()
        assert isinstance(rad, array.array) and rad.typecode == "f" and len(rad) == 16 * 16 * 3
        assert max(rad) > 0
