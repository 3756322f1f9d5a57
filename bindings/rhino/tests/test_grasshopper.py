"""The Grasshopper component scripts run as Grasshopper runs them — globals for inputs, a
``ghenv`` — with rhino3dm geometry and the four Rhino-touching lines of ``ghglue`` replaced
(UI thread = a queue, document units, runtime messages, bitmaps). A solution starts the work,
the worker's result expires the component, the next solution outputs it."""

import pathlib
import time
import uuid

import pytest
import rhino3dm as r3

import room
from solstice_rhino import ghglue

GH = pathlib.Path(__file__).resolve().parents[1] / "grasshopper"


class FakeComponent:
    def __init__(self, script, inputs, ui):
        self.InstanceGuid = uuid.uuid4()
        self.Message = ""
        self.messages = []
        self.solutions = 0
        self.script, self.inputs, self.ui = script, inputs, ui
        self.outputs = {}

    # Grasshopper's API as the glue uses it
    def OnPingDocument(self):  # noqa: N802
        return object()

    def OnDisplayExpired(self, redraw):  # noqa: N802
        pass

    def ExpireSolution(self, recompute):  # noqa: N802
        assert recompute is True
        self.solve()

    def AddRuntimeMessage(self, level, text):  # noqa: N802
        self.messages.append((level, text))

    def solve(self):
        self.solutions += 1
        env = type("GhEnv", (), {"Component": self})()
        g = dict(self.inputs, ghenv=env, __name__="__main__")
        src = (GH / self.script).read_text(encoding="utf-8")
        exec(compile(src, str(GH / self.script), "exec"), g)
        self.outputs = g
        return g


class Ui:
    def __init__(self):
        self.queue = []

    def schedule(self, fn):
        self.queue.append(fn)

    def run_until(self, cond, timeout=60):
        end = time.monotonic() + timeout
        while not cond():
            while self.queue:
                self.queue.pop(0)()
            if cond() or time.monotonic() > end:
                break
            time.sleep(0.02)
        return cond()


@pytest.fixture
def ui(monkeypatch):
    u = Ui()
    monkeypatch.setattr(ghglue, "_invoke_on_ui", u.schedule)
    monkeypatch.setattr(ghglue, "_document_units", lambda: "UnitSystem.Meters")
    monkeypatch.setattr(ghglue, "_add_message", lambda comp, level, text: comp.AddRuntimeMessage(level, text))
    monkeypatch.setattr(ghglue, "_bitmap", lambda rgba: ("bitmap", rgba.shape))
    return u


def _scene(ui):
    """The room's geometry as Grasshopper would pass it, plus a broken item."""
    geoms, layers, mats, names = [], [], [], []
    for label, quads, text in (("floor", room.FLOOR, room.FLOOR_TEXT), ("ceiling", room.CEILING, room.ROOM_TEXT),
                               ("walls", room.WALLS, room.ROOM_TEXT)):
        m = r3.Mesh()
        for q in quads:
            b = len(m.Vertices)
            for p in q:
                m.Vertices.Add(*p)
            m.Faces.AddFace(b, b + 1, b + 2, b + 3)
        geoms.append(m)
        layers.append("room")
        mats.append(text)
        names.append(label)
    geoms.append(r3.Brep.CreateFromBox(r3.Box(r3.BoundingBox(r3.Point3d(1, 2, 0.7), r3.Point3d(2, 3, 0.74)))))
    layers.append("furniture")
    mats.append("void plastic desk 0 0 5 .4 .3 .2 0 0")
    names.append("desk")
    bad = r3.Mesh()
    for p in ((0, 0, 1), (1, 0, 1), (0, float("nan"), 1)):
        bad.Vertices.Add(*p)
    bad.Faces.AddFace(0, 1, 2)
    geoms.append(bad)
    names.append("broken")
    comp = FakeComponent("solstice_scene.py", dict(G=geoms, L=layers, M=mats, N=names), ui)
    return comp, comp.solve()["S"]


def test_scene_and_sky_components(ui, epw):
    comp, S = _scene(ui)
    assert len(S.parts) == 4 and S.layers == {"room": 1, "furniture": 2}
    assert [p.layer_id for p in S.parts] == [1, 1, 1, 2]
    assert any(level == "Error" and "broken (item 4)" in text for level, text in comp.messages)
    assert comp.Message == "4 meshes"
    sky = FakeComponent("sky.py", dict(EPW=epw, Hour=4000, Kind=None, Lat=None, Lon=None, TZ=None, Month=None,
                                       Day=None, Time=None, DNI=None, DHI=None), ui).solve()
    assert sky["Sky"]["kind"] == "perez" and sky["Sky"]["month"] == 6 and "void" in sky["Text"]


def test_sensors_component_result_by_expire(ui):
    _, S = _scene(ui)
    comp = FakeComponent("sensors.py", dict(S=S, Sky=dict(room.SKY), P=[p[:3] for p in room.POINTS], N=None, Seed=5), ui)
    first = comp.solve()
    assert first["Lux"] is None and comp.Message != "done"  # the work runs on a worker
    assert ui.run_until(lambda: comp.outputs.get("Lux") is not None)
    assert comp.solutions == 2 and comp.Message == "done"  # one expire, one more solution
    lux = comp.outputs["Lux"]
    assert len(lux) == 4 and all(x > 0 for x in lux) and len(comp.outputs["Err"]) == 4


def test_live_glare_and_annual_components(ui, epw):
    _, S = _scene(ui)
    live = FakeComponent("live_glare.py", dict(S=S, Sky=dict(room.SKY), Eye=(2, 3.5, 1.2), Dir=(0, -1, 0), Up=None,
                                               Size=64, Frames=6, Seed=3), ui)
    live.solve()
    assert ui.run_until(lambda: live.Message == "done", 60)
    out = live.outputs
    assert out["Frame"] == 6 and 0 < out["DGP"] < 1 and out["DGP_err"] > 0 and out["Ev"] > 0
    assert out["Image"] == ("bitmap", (64, 64, 4))
    ann = FakeComponent("annual.py", dict(S=S, P=[p[:3] for p in room.POINTS], N=None, EPW=epw, Samples=64, Seed=1), ui)
    ann.solve()
    assert ui.run_until(lambda: ann.outputs.get("sDA") is not None, 60)
    assert 0 <= ann.outputs["sDA"] <= 100 and len(ann.outputs["DA"]) == 4
    # a changed input (another grid) while running cancels and restarts: the new result wins
    ann.inputs["P"] = [p[:3] for p in room.POINTS[:2]]
    ann.solve()
    assert ui.run_until(lambda: ann.outputs.get("DA") is not None and len(ann.outputs["DA"]) == 2, 60)
