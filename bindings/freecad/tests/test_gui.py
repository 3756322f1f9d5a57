"""The workbench in FreeCAD's GUI under ``xvfb-run freecad``: run by ``run_tests.sh``. Drives
the commands and task panels the way a user does (select faces, run the command, fill in the
panel, OK), checks the results in the document, and saves screenshots for the README."""

from __future__ import annotations

import os
import sys
import traceback

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
OUT = os.environ.get("SOLSTICE_FC_OUT") or "/tmp"
EPW = os.environ.get("SOLSTICE_FC_EPW") or os.path.normpath(
    os.path.join(HERE, "..", "..", "..", "samples", "office", "weather", "USA_NC_Greensboro.723170_TMY3.epw"))
SEED = 3


def main() -> int:
    import FreeCAD as App
    import FreeCADGui as Gui
    from pivy import coin
    from PySide import QtGui

    import solstice
    import SolsticeFC
    from solstice import host

    import room
    from cli import assert_same_as_cli, cli_annual
    from harness import close, note, run, test

    def fresh_doc(name):
        for d in list(App.listDocuments().values()):
            App.closeDocument(d.Name)
        doc = App.newDocument(name)
        Gui.activateWorkbench("SolsticeWorkbench")
        return doc

    def process_events():
        for _ in range(3):
            QtGui.QApplication.processEvents()

    @test
    def test_workbench_registers_its_commands():
        assert "SolsticeWorkbench" in Gui.listWorkbenches(), list(Gui.listWorkbenches())
        fresh_doc("Wb")
        assert Gui.activeWorkbench().name() == "SolsticeWorkbench"
        for name in ("Solstice_DaylightAutonomy", "Solstice_GlareView"):
            assert name in Gui.listCommands(), name
        bars = [b.windowTitle() for b in Gui.getMainWindow().findChildren(QtGui.QToolBar)]
        assert "Solstice" in bars, bars

    @test
    def test_materials_from_the_view_colour_and_transparency():
        doc = fresh_doc("Colours")
        objects = room.build(doc, glass_by_transparency=True)
        objects["WallNorth"].ViewObject.ShapeColor = (0.8, 0.4, 0.2)
        warnings = []
        got = SolsticeFC.collect(doc, warn=warnings.append)
        mats = {m.name: m.material for m in got.meshes}
        assert mats["Pane"] == "fc_glass_ffffff_t70", mats
        assert got.materials["fc_glass_ffffff_t70"] == host.glass("fc_glass_ffffff_t70", (0.7, 0.7, 0.7))
        wall = mats["WallNorth"]
        assert got.materials[wall] == host.plastic(wall, host.srgb_to_linear((0.8, 0.4, 0.2))), got.materials[wall]
        assert mats["Floor"] == "room_floor"  # SolsticeMaterial wins over the colour
        assert not [w for w in warnings if "no view" in w], warnings

    @test
    def test_daylight_autonomy_command_makes_grid_legend_and_sheet():
        import SolsticeFC.commands as commands

        doc = fresh_doc("DA")
        objects = room.build(doc, glass_by_transparency=True)
        floor, face = room.floor_top(objects)
        Gui.Selection.clearSelection()
        Gui.Selection.addSelection(floor, face)
        Gui.runCommand("Solstice_DaylightAutonomy")
        process_events()
        panel = commands.active_panel
        assert panel is not None and Gui.Control.activeDialog()
        panel.epw.edit.setText(EPW)
        panel.spacing.setValue(0.5)
        panel.samples.setValue(256)
        panel.seed.setValue(SEED)
        values = panel.values()
        assert panel.accept(), panel.status.text()
        process_events()
        assert not Gui.Control.activeDialog() and commands.active_panel is None
        r = panel.result
        # The panel computes what the macro API computes with the same values.
        api = SolsticeFC.daylight_autonomy(doc, [(floor, face)], EPW, spacing=0.5, samples=256, seed=SEED,
                                           da_threshold=values["da_threshold"],
                                           ase_threshold=values["ase_threshold"], ase_hours=values["ase_hours"],
                                           warn=lambda _: None)
        assert (api.sda, api.ase, api.da_mean, api.da) == (r.sda, r.ase, r.da_mean, r.da)
        # ... and what `solstice annual` gives on the exported file (materials from the view's
        # colours and Transparency here).
        rad = os.path.join(OUT, "gui room.rad")
        SolsticeFC.export_scene(doc, rad, warn=lambda _: None)
        assert_same_as_cli(r, *cli_annual(rad, r.points, EPW, os.path.join(OUT, "cli gui"), samples=256, seed=SEED))
        grid, sheet = panel.objects.grid, panel.objects.sheet
        assert grid.Mesh.CountFacets == 2 * len(r.points) == 160
        colours = grid.SolsticeFaceColors
        assert len(colours) == 160 and grid.ViewObject.Coloring
        for k in (0, 37, 79):
            want = host.colour_scale(r.da[k], 0.0, 100.0)
            for a, b in zip(colours[2 * k][:3], want):
                close(a, b, abs_tol=1e-6, what=f"sensor {k} colour")
        assert doc.getObject(sheet.Name) is not None
        close(float(sheet.get("B3")), r.sda, abs_tol=1e-9, what="sheet sDA")
        close(float(sheet.get("B4")), r.ase, abs_tol=1e-9, what="sheet ASE")
        head = next(row for row in range(1, 60) if sheet.getContents(f"A{row}").lstrip("'") == "sensor")
        close(float(sheet.get(f"E{head + 1}")), r.da[0], abs_tol=1e-9, what="sheet DA of sensor 0")
        assert int(sheet.get(f"F{head + 80}")) == r.ase_hours[79]
        labels = [a.LabelText[0] for a in panel.objects.labels]
        assert "0 %" in labels and "100 %" in labels and any("50 % (sDA" in t for t in labels), labels
        # A picture for the README: the grid from above, roof and walls out of the way.
        for name in ("Ceiling", "SouthAbove"):
            objects[name].Visibility = False
        view = Gui.ActiveDocument.ActiveView
        view.viewTop()
        view.fitAll()
        process_events()
        view.saveImage(os.path.join(OUT, "da_grid.png"), 1000, 760, "White")
        assert os.path.getsize(os.path.join(OUT, "da_grid.png")) > 10000
        note(f"GUI DA: sDA {r.sda:.1f} %, ASE {r.ase:.1f} %, DA mean {r.da_mean:.2f} %")

    @test
    def test_panel_bad_epw_and_cancel_leave_no_result():
        import SolsticeFC.commands as commands

        doc = fresh_doc("Bad")
        objects = room.build(doc)
        Gui.Selection.clearSelection()
        Gui.Selection.addSelection(*room.floor_top(objects))
        n_objects = len(doc.Objects)
        Gui.runCommand("Solstice_DaylightAutonomy")
        panel = commands.active_panel
        missing = os.path.join(OUT, "Wetter ö", "fehlt.epw")
        panel.epw.edit.setText(missing)
        assert not panel.accept()
        assert "fehlt.epw" in panel.status.text(), panel.status.text()
        assert len(doc.Objects) == n_objects and Gui.Control.activeDialog()
        # Cancel pressed during the run: the panel's own reject(), as its Cancel button calls it.
        panel.epw.edit.setText(EPW)
        panel.samples.setValue(64)
        original = panel.on_progress
        panel.on_progress = lambda f: (panel.reject(), original(f))[1]
        assert not panel.accept()
        assert "Cancelled" in panel.status.text() and panel.result is None, panel.status.text()
        assert len(doc.Objects) == n_objects and Gui.Control.activeDialog()
        assert panel.reject()  # not running: closes
        process_events()
        assert not Gui.Control.activeDialog()

    @test
    def test_glare_view_command_at_the_camera():
        import SolsticeFC.commands as commands

        doc = fresh_doc("Glare")
        room.build(doc, glass_by_transparency=True)
        view = Gui.ActiveDocument.ActiveView
        view.setCameraType("Perspective")
        cam = view.getCameraNode()
        cam.position.setValue(2000, 3500, 1200)
        cam.pointAt(coin.SbVec3f(2000, 0, 1200), coin.SbVec3f(0, 0, 1))
        process_events()
        Gui.runCommand("Solstice_GlareView")
        panel = commands.active_panel
        assert panel is not None
        pos, d, up, perspective = panel.camera
        assert perspective and max(abs(a - b) for a, b in zip(pos, (2000, 3500, 1200))) < 1e-3, pos
        assert abs(d[1] + 1) < 1e-6, d
        panel.epw.edit.setText(EPW)
        panel.epw_hour.setValue(4213)
        panel.size.setValue(96)
        panel.passes.setValue(3)
        assert panel.accept(), panel.status.text()
        process_events()
        g = panel.result.glare
        text = panel.dialog.figures.text()
        assert "DGP" in text and f"{g.dgp:.3f}" in text, text
        api = SolsticeFC.glare_view(doc, SolsticeFC.fisheye_view(pos, d, up), solstice.Weather(EPW).sky(4213),
                                    size=96, passes=3, warn=lambda _: None)
        assert (api.glare.dgp, api.glare.ev) == (g.dgp, g.ev)
        assert 0 < g.dgp < 1 and g.ev > 0
        panel.dialog.grab().save(os.path.join(OUT, "glare_view.png"))
        panel.dialog.close()
        note(f"GUI glare: DGP {g.dgp:.3f} ± {g.dgp_std_error:.3f}, Ev {g.ev:.0f} ± {g.ev_std_error:.0f} lx")

    return run("gui")


# FreeCAD runs this file once its window is up; os._exit ends FreeCAD without its save prompts.
try:
    code = 1 if main() else 0
except BaseException:  # noqa: BLE001 - setup failures must still end FreeCAD
    traceback.print_exc(file=sys.__stdout__)
    code = 1
sys.__stdout__.flush()
os._exit(code)
