"""3. LiveGlare with a recorded event sequence while its session renders in the background:
one ABI edit per event (no reloads), the picture of the final scene version, and the final DGP
equal to a fresh session's on the final scene within the stated errors."""

import math
import types

import rhino3dm as r3
import solstice

import room
from solstice_rhino import LiveGlare, convert

VIEW = "-vta -vp 2 3.5 1.2 -vd 0 -1 0 -vu 0 0 1 -vh 180 -vv 180"
SESSION = dict(width=128, height=128, seed=3, max_frames=6)
SHADE_TEXT = "void plastic shade_grey 0 0 5 0.2 0.2 0.2 0 0"
SCREEN_TEXT = "void plastic screen_black 0 0 5 0.02 0.02 0.02 0 0"
MOVES, STEP = 20, 0.05  # the shade slides 1 m east in 20 moves


def _shade(dx=0.0):
    return room.box_quads((0.8 + dx, -0.6, 1.0), (2.0 + dx, -0.5, 2.6))  # outside the window


SCREEN = [[(1.6, 1.5, 0.0), (2.4, 1.5, 0.0), (2.4, 1.5, 1.6), (1.6, 1.5, 1.6)]]
PLANT = room.box_quads((0.2, 0.2, 0.0), (0.6, 0.6, 1.2))


def _add(model, quads, layer, name, text=None, colour=None):
    oid = room.add_mesh_object(model, quads, layer, name, text)
    if colour is not None:
        a = model.Objects.FindId(oid).Attributes
        a.ColorSource = r3.ObjectColorSource.ColorFromObject
        a.ObjectColor = colour
    return oid


def _final_model():
    """The document as the events leave it, built afresh."""
    model, _ = room.build_model()
    _add(model, _shade(MOVES * STEP), 2, "shade", SHADE_TEXT)
    _add(model, SCREEN, 0, "screen", SCREEN_TEXT)
    _add(model, PLANT, 2, "plant", colour=(40, 140, 40, 255))
    model.Layers[1].Visible = False
    return model


def test_recorded_events_one_edit_each_and_final_dgp():
    model, ids = room.build_model()
    with LiveGlare(model, VIEW, sky=room.SKY, **SESSION) as live:
        assert live.messages == []
        scene = live.scene
        first = live.wait(SESSION["max_frames"], timeout_s=60)
        assert first.converged and first.scene_version == scene.version
        start = live.latest()
        live.start()
        steps = []  # per event: (version delta, edits delta, definitions delta)

        def event(fn, *args):
            v, e, d = scene.version, live.edits, live.loader.definitions
            out = fn(*args)
            steps.append((scene.version - v, live.edits - e, live.loader.definitions - d))
            return out

        # 1–3: three objects added (the document gains them, then tells us)
        shade = _add(model, _shade(), 2, "shade", SHADE_TEXT)
        event(live.on_add, model.Objects.FindId(shade))
        screen = _add(model, SCREEN, 0, "screen")
        event(live.on_add, model.Objects.FindId(screen))
        plant = _add(model, PLANT, 2, "plant", colour=(40, 140, 40, 255))
        event(live.on_add, model.Objects.FindId(plant))
        # 4–23: the shade moved 20 times (Rhino reports each transform)
        for _ in range(MOVES):
            event(live.on_transform, shade, r3.Transform.Translation(STEP, 0, 0))
        # 24: the glazing sub-layer hidden; 25: the screen's material changed
        event(live.on_layer_visibility, 1, False)
        event(live.on_material, screen, SCREEN_TEXT)

        assert live.events == 25 and live.messages == []
        assert all(e == 1 for _, e, _ in steps), steps
        assert all(v == e + d for v, e, d in steps), steps  # nothing else touched the scene
        # new material texts were defined once: the shade's, the plant's colour, the screen's
        assert [d for _, _, d in steps] == [1, 0, 1] + [0] * MOVES + [0, 1]
        calls = [c for _, c, _ in live.edit_log]
        assert calls == ["sol_mesh_add"] * 3 + ["sol_mesh_set_transform"] * MOVES + [
            "sol_layer_set_visible", "sol_mesh_set_material"]
        # the accumulated transform is the 20 moves
        assert live.transforms[shade][0][3] == pytest_approx(MOVES * STEP)

        info = live.wait(SESSION["max_frames"], timeout_s=120)
        live.stop()
        final = live.latest()
        assert info.scene_version == scene.version == final.info.scene_version and final.current
        assert final.info.frames_total == SESSION["max_frames"] and final.glare is not None
        assert final.rgba.shape == (128, 128, 4)

    with solstice.Scene() as fresh_scene:
        convert.load_document(convert.Document(_final_model()), fresh_scene)
        fresh_scene.set_sky(**room.SKY)
        with solstice.Session(fresh_scene, VIEW, **SESSION) as fresh:
            while not fresh.step(1000).converged:
                pass
            g = fresh.glare()
    f = final.glare
    assert abs(f.dgp - g.dgp) <= 3 * math.hypot(f.dgp_std_error, g.dgp_std_error) + 1e-12, (f, g)
    assert abs(f.ev - g.ev) <= 3 * math.hypot(f.ev_std_error, g.ev_std_error), (f, g)
    # ...and the edits mattered: without the pane the view's illuminance changed clearly
    s = start.glare
    assert abs(s.ev - f.ev) > 5 * math.hypot(s.ev_std_error, f.ev_std_error)


def pytest_approx(x):
    import pytest

    return pytest.approx(x, abs=1e-12)


def test_replace_delete_and_a_bad_event():
    model, ids = room.build_model()
    with LiveGlare(model, VIEW, sky=room.SKY, width=64, height=64, max_frames=2) as live:
        v = live.scene.version
        screen = _add(model, SCREEN, 0, "screen")
        live.on_add(model.Objects.FindId(screen))
        live.on_transform(screen, r3.Transform.Translation(0, 1, 0))
        # the screen's geometry edited in place: Rhino's replace event brings the same id with
        # new geometry in world coordinates (the transform above is already in it)
        moved = [[(x, y + 1.0, z + 0.1) for x, y, z in q] for q in SCREEN]
        new_mesh = r3.Mesh()
        for q in moved:
            b = len(new_mesh.Vertices)
            for p in q:
                new_mesh.Vertices.Add(*p)
            new_mesh.Faces.AddFace(b, b + 1, b + 2, b + 3)
        replacement = types.SimpleNamespace(Geometry=new_mesh, Attributes=model.Objects.FindId(screen).Attributes)
        live.on_replace(replacement)
        live.on_delete(ids["ceiling"])
        live.on_delete("not-an-object")  # nothing to do
        assert [c for _, c, _ in live.edit_log] == [
            "sol_mesh_add", "sol_mesh_set_transform", "sol_mesh_replace", "sol_mesh_remove"]
        assert live.scene.version == v + len(live.edit_log)  # ROOM_TEXT was already defined
        # the scene now holds the screen where the replace put it (not moved twice): a sensor
        # facing it reads what a fresh scene of that document reads
        probe = [(2.0, 2.9, 0.9, 0, -1, 0), (2.0, 2.4, 0.9, 0, 1, 0)]
        got = live.scene.sensors(probe, seed=9, target_error=0.01)
        fresh_model, fresh_ids = room.build_model()
        fresh_model.Objects.Delete(fresh_model.Objects.FindId(fresh_ids["ceiling"]).Attributes.Id)
        _add(fresh_model, moved, 0, "screen")
        with solstice.Scene() as fresh:
            convert.load_document(convert.Document(fresh_model), fresh)
            fresh.set_sky(**room.SKY)
            want = fresh.sensors(probe, seed=9, target_error=0.01)
        for k in range(2):
            assert abs(got.lux[k] - want.lux[k]) <= 3 * math.hypot(got.std_error[k], want.std_error[k]), (got, want)
        # a NaN mesh added: a message naming it, no edit
        bad = r3.Mesh()
        for p in ((0, 0, 1), (1, 0, 1), (0, float("nan"), 1)):
            bad.Vertices.Add(*p)
        bad.Faces.AddFace(0, 1, 2)
        a = r3.ObjectAttributes()
        a.Name = "broken"
        bad_id = str(model.Objects.AddMesh(bad, a))
        before = live.scene.version
        live.on_add(model.Objects.FindId(bad_id))
        live.on_material(screen, "void plastic oops 0 0 5 1 2")  # bad text: kept its material
        live.on_transform(screen, r3.Transform.Scale(r3.Point3d(0, 0, 0), 0.0))  # singular: refused
        assert live.scene.version == before
        text = "\n".join(m.text for m in live.messages)
        assert "on_transform: sol_mesh_set_transform" in text and "not applied" in text
        assert f"broken ({bad_id})" in text and "kept its material" in text
        # the rest still renders
        assert live.wait(2, timeout_s=30).converged
        res = live.latest()
        assert res.glare is not None and res.current and res.glare.ev > 0


def test_layer_hierarchy_events():
    model, ids = room.build_model()
    model.Layers[1].Visible = False  # "Room::Glazing" off when the document opens
    with LiveGlare(model, VIEW, sky=room.SKY, width=32, height=32, max_frames=1) as live:
        assert ids["pane"] in live.meshes  # loaded, on a hidden layer, so that showing is one edit
        # a sensor by the window, facing out: the pane's glass cuts what it sees of the sky
        window_lux = lambda: live.scene.sensors([(2.0, 0.5, 1.6, 0, -1, 0)], seed=2, target_error=0.01).lux[0]  # noqa: E731
        open_lux = window_lux()
        live.on_layer_visibility(1, True)
        glazed_lux = window_lux()
        live.on_layer_visibility(0, False)  # the parent off: it and its sub-layer go
        live.on_layer_visibility(1, True)   # already on, still hidden by its parent: no edit
        live.on_layer_visibility(0, True)
        assert [(n, c, w) for n, c, w in live.edit_log] == [
            (1, "sol_layer_set_visible", "Room::Glazing"),
            (2, "sol_layer_set_visible", "Room"), (2, "sol_layer_set_visible", "Room::Glazing"),
            (4, "sol_layer_set_visible", "Room"), (4, "sol_layer_set_visible", "Room::Glazing")]
        assert 0.6 * open_lux < glazed_lux < 0.9 * open_lux  # 80 % transmittance glass
