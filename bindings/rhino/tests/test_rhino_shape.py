"""What can be checked of the Rhino-only side outside Rhino: the sources parse as Python 3.9
(Rhino 8's CPython), conversion runs on RhinoCommon's API shape (rhino3dm objects seen through
RhinoCommon's names: `ObjectId`, `Layer.IsVisible`, `Count`, `MeshFace.A…D`,
`InstanceDefinition.GetObjects`), and Rhino's event order (replace = replace + delete + add,
transform = before-transform + replace) becomes one LiveGlare event each."""

import ast
import pathlib
import types

import pytest
import rhino3dm as r3
import room
from solstice_rhino import LiveGlare, convert
from solstice_rhino.live import RhinoEventOrder

ROOT = pathlib.Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("path", sorted(p.relative_to(ROOT).as_posix() for p in ROOT.glob("**/*.py") if "tests" not in p.parts))
def test_sources_parse_as_python_3_9(path):
    ast.parse((ROOT / path).read_text(encoding="utf-8"), filename=path, feature_version=(3, 9))


# -- RhinoCommon's shape, over rhino3dm objects ----------------------------------------------------


class _Wrap:
    def __init__(self, inner):
        self._inner = inner

    def __getattr__(self, name):
        return getattr(self._inner, name)


class RcAttributes(_Wrap):
    @property
    def ObjectId(self):  # noqa: N802
        return self._inner.Id

    @property
    def Id(self):  # noqa: N802 - RhinoCommon's ObjectAttributes has no Id
        raise AttributeError("Id")


class RcLayer(_Wrap):
    @property
    def IsVisible(self):  # noqa: N802
        return self._inner.Visible


class RcTable:
    """Indexable with Count and no len(), as pythonnet shows RhinoCommon tables."""

    def __init__(self, items):
        self._items = list(items)
        self.Count = len(self._items)

    def __getitem__(self, i):
        return self._items[i]

    def __iter__(self):
        return iter(self._items)

    def __len__(self):
        raise TypeError("RhinoCommon tables have Count")


class RcFace:
    def __init__(self, t):
        self.A, self.B, self.C, self.D = t


class RcMesh(_Wrap):
    @property
    def Faces(self):  # noqa: N802
        f = self._inner.Faces
        return RcTable(RcFace(f[i]) for i in range(len(f)))


class RcObject:
    def __init__(self, obj, doc):
        g = obj.Geometry
        self.Geometry = RcMesh(g) if convert.enum_name(g.ObjectType) == "Mesh" else g
        self.Attributes = RcAttributes(obj.Attributes)


class RcIdef(_Wrap):
    def __init__(self, inner, model):
        super().__init__(inner)
        self._model = model

    def GetObjects(self):  # noqa: N802
        return [RcObject(self._model.Objects.FindId(i), None) for i in self._inner.GetObjectIds()]


class RcIdefTable:
    def __init__(self, model):
        self._model = model

    def Find(self, idef_id, ignore_deleted):  # noqa: N802 - no FindId here
        return RcIdef(self._model.InstanceDefinitions.FindId(idef_id), self._model)


class RcDoc:
    """A RhinoDoc's shape: ModelUnitSystem on the document, tables with Count."""

    def __init__(self, model):
        self.ModelUnitSystem = model.Settings.ModelUnitSystem
        self.Layers = RcTable(RcLayer(model.Layers[i]) for i in range(len(model.Layers)))
        self.Materials = RcTable(model.Materials[i] for i in range(len(model.Materials)))
        self.InstanceDefinitions = RcIdefTable(model)
        self.Objects = RcTable(RcObject(o, self) for o in model.Objects if not o.Attributes.IsInstanceDefinitionObject)


def test_conversion_on_rhinocommon_shape_equals_rhino3dm():
    model, ids = room.build_model("Millimeters")
    plain = convert.Document(model)
    shaped = convert.Document(RcDoc(model))
    a = {p.key: (p.layer_id, p.material.text, p.vertices, p.triangles)
         for o in plain.objects() for p in convert.object_parts(plain, o)[0]}
    b = {p.key: (p.layer_id, p.material.text, p.vertices, p.triangles)
         for o in shaped.objects() for p in convert.object_parts(shaped, o)[0]}
    assert a == b and len(a) == 8 and ids["desk1"] + "#1" in b
    assert shaped.layer_path(1) == "Room::Glazing" and shaped.scale == 0.001


# -- Rhino's event order ---------------------------------------------------------------------------


def test_rhino_event_order_gives_one_event_each():
    model, ids = room.build_model()
    with LiveGlare(model, "-vta -vp 2 3.5 1.2 -vd 0 -1 0 -vh 180 -vv 180", sky=room.SKY, width=32, height=32,
                   max_frames=1) as live:
        order = RhinoEventOrder(live)
        floor = model.Objects.FindId(ids["floor"])
        # Move: BeforeTransformObjects, then Replace, Delete, Add (same id)
        xf = r3.Transform.Translation(0, 0, 0.01)
        order.before_transform([ids["floor"]], xf)
        order.replace(floor)
        order.delete(ids["floor"])
        order.add(floor)
        # an edit of the geometry (e.g. a control point): Replace, Delete, Add
        moved = types.SimpleNamespace(Geometry=floor.Geometry, Attributes=floor.Attributes)
        order.replace(moved)
        order.delete(ids["floor"])
        order.add(moved)
        # a copy-transform leaves the original alone; a real delete deletes
        order.before_transform([ids["ceiling"]], xf, copies=True)
        order.delete(ids["ceiling"])
        # the user text changes: a material event
        old = floor.Attributes
        new = r3.ObjectAttributes()
        new.LayerIndex, new.Name = old.LayerIndex, old.Name
        new.SetUserString("radiance", "void plastic darker 0 0 5 .1 .1 .1 0 0")
        new_attrs = types.SimpleNamespace(**{k: getattr(new, k) for k in ("LayerIndex", "Name", "Visible", "Mode",
                                                                           "MaterialSource", "ColorSource", "MaterialIndex")},
                                          Id=old.Id, GetUserString=new.GetUserString)
        order.attributes(floor, old, new_attrs)
        calls = [c for _, c, _ in live.edit_log]
        assert calls == ["sol_mesh_set_transform", "sol_mesh_replace", "sol_mesh_remove", "sol_mesh_set_material"]
        assert live.events == 4
