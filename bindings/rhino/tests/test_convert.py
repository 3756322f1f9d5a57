"""1. Conversion of a .3dm written with rhino3dm: triangles, block transforms, layers, materials;
5. bad input: a runtime message naming the object, the rest still computed."""

import math

import pytest
import rhino3dm as r3
import solstice
from solstice import host

import room
from solstice_rhino import convert


def _parts(path):
    doc = convert.Document(convert.read_3dm(path))
    out = {}
    for obj in doc.objects():
        parts, msgs = convert.object_parts(doc, obj)
        assert msgs == []
        out[obj.Attributes.Name] = parts
    return doc, out


def _kind_and_numbers(text):
    """A material text's type and real arguments (its name left aside)."""
    w = text.split()
    return w[1], [float(x) for x in w[6:]]


def _rounded(points, nd=9):
    return sorted(tuple(round(c, nd) + 0.0 for c in p) for p in points)


def test_triangle_counts_and_layers(room_3dm):
    path, _ = room_3dm
    doc, parts = _parts(path)
    counts = {name: [len(p.triangles) for p in ps] for name, ps in parts.items()}
    # quads split in two; a Brep box and an Extrusion box mesh to 12 triangles each
    assert counts == {"floor": [2], "ceiling": [2], "walls": [14], "pane": [2],
                      "desk 0": [12, 12], "desk 1": [12, 12]}
    layers = {name: [p.layer_id for p in ps] for name, ps in parts.items()}
    assert layers == {"floor": [1], "ceiling": [1], "walls": [1], "pane": [2],
                      "desk 0": [3, 3], "desk 1": [3, 3]}
    assert [doc.layer_path(i) for i in range(3)] == ["Room", "Room::Glazing", "Furniture"]
    assert doc.layer_chain(1) == [1, 0]


def test_block_instances_placed_with_their_transforms(room_3dm):
    path, _ = room_3dm
    _, parts = _parts(path)
    for n, (rot, move) in enumerate(room.DESKS):
        m = room.placement(rot, move)
        top, leg = parts[f"desk {n}"]
        for part, box in ((top, room.DESK_TOP), (leg, room.DESK_LEG)):
            want = {tuple(round(c, 9) + 0.0 for c in room.apply(m, p)) for q in room.box_quads(*box) for p in q}
            got = {tuple(round(c, 9) + 0.0 for c in p) for p in part.vertices}
            assert got == want, f"desk {n} {part.key}"
    # the rotated desk really is rotated: its top spans 0.6 m in x and 1.2 m in y
    xs = [p[0] for p in parts["desk 1"][0].vertices]
    ys = [p[1] for p in parts["desk 1"][0].vertices]
    assert max(xs) - min(xs) == pytest.approx(0.6) and max(ys) - min(ys) == pytest.approx(1.2)


def test_materials_user_text_layer_colour_glass(room_3dm):
    path, _ = room_3dm
    _, parts = _parts(path)
    mats = room.expected_materials()
    assert parts["floor"][0].material.text == room.FLOOR_TEXT  # object text beats the layer's
    assert "on the object" in parts["floor"][0].material.source
    assert parts["ceiling"][0].material.text == room.ROOM_TEXT  # the layer's text
    assert "layer 'Room'" in parts["ceiling"][0].material.source
    # the sub-layer's render material is 80 % transparent: glass (not the parent's text)
    kind, tn = _kind_and_numbers(parts["pane"][0].material.text)
    assert kind == "glass" and tn == pytest.approx([solstice.glass_transmissivity(0.8)] * 3, rel=1e-5)
    # render material colour and object colour, sRGB → linear plastic
    for part, rgb in ((parts["desk 0"][0], room.WOOD_SRGB), (parts["desk 0"][1], room.LEG_SRGB)):
        kind, nums = _kind_and_numbers(part.material.text)
        lin = [host.srgb_to_linear(c / 255) for c in rgb]
        assert kind == "plastic" and nums == pytest.approx(lin + [0, 0], abs=1e-6)
    assert _kind_and_numbers(parts["desk 1"][0].material.text) == _kind_and_numbers(mats["top"])


def test_hidden_parent_layer_hides_sub_layer(tmp_path):
    model, ids = room.build_model()
    model.Layers[0].Visible = False  # "Room": its sub-layer "Glazing" goes too
    path = tmp_path / "hidden.3dm"
    model.Write(str(path), 8)
    with solstice.Scene() as scene:
        meshes = convert.load_3dm(path, scene)
    assert set(meshes) == {ids["desk0"], ids["desk0"] + "#1", ids["desk1"], ids["desk1"] + "#1"}


def test_nested_blocks_multiply_transforms():
    model = r3.File3dm()
    model.Settings.ModelUnitSystem = r3.UnitSystem.Meters
    tri = r3.Mesh()
    for p in ((0, 0, 0), (1, 0, 0), (0, 1, 0)):
        tri.Vertices.Add(*p)
    tri.Faces.AddFace(0, 1, 2)
    inner = model.InstanceDefinitions.Add("inner", "", "", "", r3.Point3d(0, 0, 0), (tri,), (r3.ObjectAttributes(),))
    ref = r3.InstanceReference(model.InstanceDefinitions[inner].Id, r3.Transform.Translation(10, 0, 0))
    outer = model.InstanceDefinitions.Add("outer", "", "", "", r3.Point3d(0, 0, 0), (ref,), (r3.ObjectAttributes(),))
    scale2 = r3.Transform.Scale(r3.Point3d(0, 0, 0), 2.0)
    model.Objects.AddInstanceObject(r3.InstanceReference(model.InstanceDefinitions[outer].Id, scale2))
    doc = convert.Document(model)
    (obj,) = list(doc.objects())
    (part,), msgs = convert.object_parts(doc, obj)
    assert msgs == [] and _rounded(part.vertices) == _rounded([(20, 0, 0), (22, 0, 0), (20, 2, 0)])


def test_curved_brep_meshed_on_its_surface():
    model = r3.File3dm()
    model.Settings.ModelUnitSystem = r3.UnitSystem.Meters
    model.Objects.AddBrep(r3.Brep.CreateFromSphere(r3.Sphere(r3.Point3d(1, 2, 3), 0.5)))
    doc = convert.Document(model)
    (part,), msgs = convert.object_parts(doc, next(iter(doc.objects())))
    assert msgs == [] and len(part.triangles) >= 64
    for p in part.vertices:
        assert math.dist(p, (1, 2, 3)) == pytest.approx(0.5, abs=1e-9)


def test_bad_input_named_and_rest_computed(tmp_path):
    model, ids = room.build_model()
    bad = r3.Mesh()
    for p in ((1, 1, 1), (2, 1, 1), (1, float("nan"), 1)):
        bad.Vertices.Add(*p)
    bad.Faces.AddFace(0, 1, 2)
    a = r3.ObjectAttributes()
    a.Name = "nan mesh"
    nan_id = str(model.Objects.AddMesh(bad, a))
    b = r3.ObjectAttributes()
    b.Name = "empty brep"
    empty_id = str(model.Objects.AddBrep(r3.Brep(), b))
    c = r3.ObjectAttributes()
    c.Name = "typo"
    c.SetUserString("radiance", "void plastik typo 0 0 5 .5 .5 .5 0 0")
    typo_id = room.add_mesh_object(model, [[(1.5, 4, 0.01), (2.5, 4, 0.01), (2.5, 4.5, 0.01), (1.5, 4.5, 0.01)]], 0, "typo",
                                   "void plastik typo 0 0 5 .5 .5 .5 0 0")
    name_id = room.add_mesh_object(model, [[(0.2, 4, 0.01), (0.6, 4, 0.01), (0.6, 4.5, 0.01), (0.2, 4.5, 0.01)]], 0, "unknown name",
                                   "no_such_material")
    path = tmp_path / "bad.3dm"
    model.Write(str(path), 8)
    messages = []
    with solstice.Scene() as scene:
        meshes = convert.load_3dm(path, scene, messages=messages)
        scene.set_sky(**room.SKY)
        lux = scene.sensors(room.POINTS, seed=5).lux
    text = "\n".join(m.text for m in messages)
    assert f"'nan mesh ({nan_id})'" in text and "NaN" in text.replace("nan", "NaN")
    assert any(m.level == "Error" and "nan mesh" in m.text for m in messages)
    assert f"'empty brep ({empty_id})': an empty Brep" in text
    assert f"'typo ({typo_id})'" in text and "default grey" in text
    assert f"'unknown name ({name_id})'" in text and "no_such_material" in text
    # the rest is there and computed: the good objects, the typo'd ones in grey
    assert nan_id not in meshes and typo_id in meshes and name_id in meshes
    assert ids["pane"] in meshes and len(meshes) == 10
    assert all(math.isfinite(x) and x > 100 for x in lux)


def test_empty_brep_in_memory_is_named():
    model = r3.File3dm()
    a = r3.ObjectAttributes()
    a.Name = "nothing"
    oid = str(model.Objects.AddBrep(r3.Brep(), a))
    doc = convert.Document(model)
    objs = list(doc.objects())
    parts, msgs = convert.object_parts(doc, objs[0])
    assert parts == [] and msgs and f"'nothing ({oid})'" in msgs[0].text and "empty Brep" in msgs[0].text


def test_unit_table():
    assert convert.unit_scale(r3.UnitSystem.Inches) == (0.0254, None)
    assert convert.unit_scale(r3.UnitSystem.Centimeters) == (0.01, None)
    scale, note = convert.unit_scale(r3.UnitSystem.None_ if hasattr(r3.UnitSystem, "None_") else "UnitSystem.None")
    assert scale == 1.0 and "read as metres" in note
