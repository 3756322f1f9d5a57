"""2. The .3dm room (a block-instanced desk placed twice, two layers and a sub-layer, a glass
pane) is the same scene as the .rad written by hand from the same numbers: the same triangles
with the same materials, and sensor lux equal to `solstice sensors` on the .rad with the same
seed and sample rule (target error), within the two results' stated standard errors.
4. Model units: a millimetre and a foot model give the metre model's lux."""

import math
import subprocess

import pytest
import solstice

import room
from solstice_rhino import convert

SEED = 5
TARGET = 0.01  # relative standard error per sensor, both sides (`--target-error`)


def _surfaces(triangles):
    """Surface area per (material type and numbers, plane): the scene's surfaces whatever
    diagonal split their quads. ``triangles``: (corner, corner, corner, material text)."""
    out = {}
    for a, b, c, text in triangles:
        w = text.split()
        mat = (w[1], tuple(round(float(x), 6) for x in w[6:]))
        n = [(b[1] - a[1]) * (c[2] - a[2]) - (b[2] - a[2]) * (c[1] - a[1]),
             (b[2] - a[2]) * (c[0] - a[0]) - (b[0] - a[0]) * (c[2] - a[2]),
             (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])]
        area2 = math.sqrt(sum(x * x for x in n))
        u = tuple(round(x / area2, 9) + 0.0 for x in n)
        plane = (u, round(sum(u[k] * a[k] for k in range(3)), 9) + 0.0)
        out[(mat, plane)] = out.get((mat, plane), 0.0) + area2 / 2
    return {k: round(v, 9) for k, v in out.items()}


def _converted_triangles(parts):
    return [tuple(p.vertices[i] for i in t) + (p.material.text,) for p in parts for t in p.triangles]


def _rad_triangles():
    """The hand-written room's triangles (room.write_rad's own geometry)."""
    mats = room.expected_materials()
    out = []

    def add(quads, text, m=None):
        v, tris = room.quads_to_mesh_arrays(quads)
        if m is not None:
            v = [room.apply(m, p) for p in v]
        out.extend((v[i], v[j], v[k], text) for i, j, k in tris)

    add(room.FLOOR, mats["floor"])
    add(room.CEILING, mats["room"])
    add(room.WALLS, mats["room"])
    add(room.PANE, mats["pane"])
    for rot, move in room.DESKS:
        m = room.placement(rot, move)
        add(room.box_quads(*room.DESK_TOP), mats["top"], m)
        add(room.box_quads(*room.DESK_LEG), mats["leg"], m)
    return out


def _cli_sensors(cli, rad):
    pts = "".join(" ".join(repr(float(c)) for c in p) + "\n" for p in room.POINTS)
    out = subprocess.run([cli, "sensors", "--seed", str(SEED), "--target-error", str(TARGET), "--stats", str(rad)],
                         input=pts, capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    rows = [line.split() for line in out.stdout.splitlines() if line.strip()]
    return [float(r[0]) for r in rows], [float(r[1]) for r in rows]


def _lux(path):
    with solstice.Scene() as scene:
        convert.load_3dm(path, scene)
        scene.set_sky(**room.SKY)
        r = scene.sensors(room.POINTS, seed=SEED, target_error=TARGET)
        return list(r.lux), list(r.std_error)


def test_same_triangles_and_materials_as_the_rad(room_3dm):
    path, _ = room_3dm
    doc = convert.Document(convert.read_3dm(path))
    parts = [p for obj in doc.objects() for p in convert.object_parts(doc, obj)[0]]
    conv, rad = _converted_triangles(parts), _rad_triangles()
    assert len(conv) == len(rad) == 68
    assert _surfaces(conv) == _surfaces(rad)
    corners = lambda tris: {tuple(round(c, 9) + 0.0 for c in p) for t in tris for p in t[:3]}  # noqa: E731
    assert corners(conv) == corners(rad)


def test_sensor_lux_equals_cli_on_the_rad(room_3dm, tmp_path, cli):
    path, _ = room_3dm
    rad = tmp_path / "room.rad"
    assert room.write_rad(rad) == 68
    cli_lux, cli_err = _cli_sensors(cli, rad)
    with solstice.Scene(rad) as scene:  # the library's own reading of the .rad
        r = scene.sensors(room.POINTS, seed=SEED, target_error=TARGET)
        lib_lux, lib_err = list(r.lux), list(r.std_error)
    lux, err = _lux(path)
    # Not bit-equal: the library's random paths follow the triangles hit, and the converted
    # desks split their faces along the other diagonal. So: equal within the stated errors.
    for k in range(len(lux)):
        assert err[k] <= 1.05 * TARGET * lux[k] and cli_err[k] <= 1.05 * TARGET * cli_lux[k]
        assert abs(lux[k] - cli_lux[k]) <= 3.0 * math.hypot(err[k], cli_err[k]), \
            f"sensor {k}: {lux[k]} ± {err[k]} vs CLI {cli_lux[k]} ± {cli_err[k]}"
        assert abs(lux[k] - lib_lux[k]) <= 3.0 * math.hypot(err[k], lib_err[k])
    assert lux[1] > 10 * lux[3]  # the sunlit patch by the window, the back of the room


@pytest.mark.parametrize("unit", ["Millimeters", "Feet"])
def test_model_units_give_the_metre_models_lux(tmp_path, unit):
    metre = tmp_path / "m.3dm"
    other = tmp_path / f"{unit}.3dm"
    room.write_3dm(metre, "Meters")
    room.write_3dm(other, unit)
    lux_m, err_m = _lux(metre)
    lux_u, err_u = _lux(other)
    # the same triangles up to rounding in the coordinates' last digits: the same numbers
    assert lux_u == pytest.approx(lux_m, rel=1e-9)
    assert err_u == pytest.approx(err_m, rel=1e-6)


def test_fixed_samples_give_the_rads_numbers_to_1e4(room_3dm):
    """With a fixed sample count both scenes take the same random paths: the converted scene
    and the library's reading of the .rad agree to 1e-4 relative (they differ only where a
    converted desk face is split along its other diagonal, about 1e-5 here), far inside the
    1 % standard errors."""
    path, _ = room_3dm
    rad = path.parent / "room fixed.rad"
    room.write_rad(rad)
    with solstice.Scene() as scene:
        convert.load_3dm(path, scene)
        scene.set_sky(**room.SKY)
        conv = scene.sensors(room.POINTS, seed=SEED, min_samples=1024, max_samples=1024)
    with solstice.Scene(rad) as scene:
        ref = scene.sensors(room.POINTS, seed=SEED, min_samples=1024, max_samples=1024)
    assert list(conv.lux) == pytest.approx(list(ref.lux), rel=1e-4)
