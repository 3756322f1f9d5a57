"""The workbench's GUI commands and task panels (imported by InitGui when the workbench is
activated). The panels only collect values and show results; the work is in
:mod:`SolsticeFC.api`. No modal dialogs: errors go to the panel's status line and the report
view, so that a script (the GUI test) can drive the panels."""

from __future__ import annotations

import math
import os

import FreeCAD as App
import FreeCADGui as Gui
from PySide import QtCore, QtGui

from . import defaults
from .api import daylight_autonomy, fisheye_view, glare_view
from .results import show_daylight

ICONS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "Resources", "icons")

try:
    QT_TRANSLATE_NOOP = App.Qt.QT_TRANSLATE_NOOP
    translate = App.Qt.translate
except AttributeError:  # FreeCAD before 0.20
    def QT_TRANSLATE_NOOP(_context, text):
        return text

    def translate(_context, text):
        return text

#: The open task panel (for scripts and tests that drive it).
active_panel = None


def _report_error(text: str) -> None:
    App.Console.PrintError(f"Solstice: {text}\n")


def _spin(value, lo, hi, decimals=2, step=0.1, suffix=""):
    s = QtGui.QDoubleSpinBox()
    s.setDecimals(decimals)
    s.setRange(lo, hi)
    s.setSingleStep(step)
    s.setValue(value)
    if suffix:
        s.setSuffix(suffix)
    return s


def _int_spin(value, lo, hi):
    s = QtGui.QSpinBox()
    s.setRange(lo, hi)
    s.setValue(int(value))
    return s


class _FileField(QtGui.QWidget):
    """A path line edit with a browse button."""

    def __init__(self, caption, pattern, text=""):
        super().__init__()
        row = QtGui.QHBoxLayout(self)
        row.setContentsMargins(0, 0, 0, 0)
        self.edit = QtGui.QLineEdit(text)
        button = QtGui.QPushButton("…")
        button.clicked.connect(lambda: self._browse(caption, pattern))
        row.addWidget(self.edit)
        row.addWidget(button)

    def _browse(self, caption, pattern):
        path, _ = QtGui.QFileDialog.getOpenFileName(self, caption, os.path.dirname(self.edit.text()), pattern)
        if path:
            self.edit.setText(path)

    def text(self):
        return self.edit.text().strip()


class _RunningPanel:
    """What both panels share: a form, a progress bar, a status line, Cancel while running."""

    title = ""

    def __init__(self):
        self.form = QtGui.QWidget()
        self.form.setWindowTitle(self.title)
        self.layout = QtGui.QFormLayout(self.form)
        self.progress = QtGui.QProgressBar()
        self.progress.setRange(0, 1000)
        self.status = QtGui.QLabel("")
        self.status.setWordWrap(True)
        self.running = False
        self.cancel_requested = False
        self.result = None

    def _finish_form(self):
        self.layout.addRow(self.progress)
        self.layout.addRow(self.status)

    def on_progress(self, fraction) -> bool:
        """The library's progress callback: update the bar, let Qt handle Cancel clicks."""
        self.progress.setValue(int(1000 * max(0.0, min(1.0, fraction))))
        QtGui.QApplication.processEvents()
        return self.cancel_requested

    def say(self, text, error=False):
        self.status.setText(text)
        (App.Console.PrintError if error else App.Console.PrintMessage)(f"Solstice: {text}\n")

    def compute(self, work):
        """``work()``'s result, or None after saying why there is none (cancelled, or the
        library's or the file system's error): a failed run claims no result."""
        import solstice

        try:
            return work()
        except solstice.CancelledError:
            self.progress.setValue(0)
            self.say(translate("Solstice", "Cancelled: no result."))
        except (solstice.SolsticeError, OSError, ValueError, TypeError) as e:
            self.say(str(e), error=True)
        return None

    def getStandardButtons(self):
        return int(QtGui.QDialogButtonBox.Ok | QtGui.QDialogButtonBox.Cancel)

    def accept(self):
        if self.running:
            return False
        self.running, self.cancel_requested = True, False
        try:
            done = self.run()
        finally:
            self.running = False
        if done:
            self._close()
        return done

    def reject(self):
        if self.running:  # Cancel while computing: stop the library, keep the panel
            self.cancel_requested = True
            self.say(translate("Solstice", "Cancelling…"))
            return False
        self._close()
        return True

    def _close(self):
        global active_panel
        active_panel = None
        Gui.Control.closeDialog()

    def run(self) -> bool:  # pragma: no cover - overridden
        raise NotImplementedError


# ------------------------------------------------------------------------------------------------
# Daylight autonomy


def selected_faces():
    """The selection as ``daylight_autonomy`` takes it: (object, [face names]) or objects."""
    out = []
    for sel in Gui.Selection.getSelectionEx():
        names = [n for n in sel.SubElementNames if n.startswith("Face")]
        out.append((sel.Object, names) if names else sel.Object)
    return out


class DaylightAutonomyPanel(_RunningPanel):
    title = QT_TRANSLATE_NOOP("Solstice", "Solstice daylight autonomy")

    def __init__(self, doc, faces):
        super().__init__()
        self.doc, self.faces = doc, faces
        d = defaults.annual_options()
        tr = lambda s: translate("Solstice", s)  # noqa: E731
        self.epw = _FileField(tr("Weather file"), "EnergyPlus weather (*.epw);;RADIANCE weather (*.wea)")
        self.spacing = _spin(0.5, 0.05, 10.0, 2, 0.1, " m")
        self.height = _spin(0.8, 0.0, 10.0, 2, 0.05, " m")
        self.da_threshold = _spin(d["da_threshold"], 1.0, 100000.0, 0, 50.0, " lx")
        self.ase_threshold = _spin(d["ase_threshold"], 1.0, 100000.0, 0, 100.0, " lx")
        self.ase_hours = _int_spin(d["ase_hours"], 1, 8760)
        self.samples = _int_spin(d["samples"], 1, 1 << 20)
        self.seed = _int_spin(1, 0, 2 ** 31 - 1)
        self.legend_min = _spin(0.0, 0.0, 100.0, 0, 5.0, " %")
        self.legend_max = _spin(100.0, 0.0, 100.0, 0, 5.0, " %")
        self.layout.addRow(QtGui.QLabel(tr("{} floor item(s) selected").format(len(faces))))
        for label, widget in (
            (tr("Weather (EPW)"), self.epw), (tr("Grid spacing"), self.spacing), (tr("Height above floor"), self.height),
            (tr("DA threshold"), self.da_threshold), (tr("ASE threshold"), self.ase_threshold),
            (tr("ASE hours"), self.ase_hours), (tr("Samples per sensor"), self.samples), (tr("Seed"), self.seed),
            (tr("Legend from"), self.legend_min), (tr("Legend to"), self.legend_max),
        ):
            self.layout.addRow(label, widget)
        self._finish_form()

    def values(self) -> dict:
        return dict(epw=self.epw.text(), spacing=self.spacing.value(), height=self.height.value(),
                    da_threshold=self.da_threshold.value(), ase_threshold=self.ase_threshold.value(),
                    ase_hours=self.ase_hours.value(), samples=self.samples.value(), seed=self.seed.value(),
                    legend=(self.legend_min.value(), self.legend_max.value()))

    def run(self) -> bool:
        v = self.values()
        lo, hi = v.pop("legend")
        if not hi > lo:
            self.say(translate("Solstice", "The legend's upper value must be above its lower value."), error=True)
            return False
        if not v["epw"]:
            self.say(translate("Solstice", "Choose a weather file (EPW)."), error=True)
            return False
        self.say(translate("Solstice", "Computing a year of daylight…"))
        epw = v.pop("epw")
        result = self.compute(lambda: daylight_autonomy(self.doc, self.faces, epw, progress=self.on_progress, **v))
        if result is None:
            return False
        self.result = result
        self.doc.openTransaction("Solstice daylight autonomy")  # one undo step for all results
        try:
            self.objects = show_daylight(self.doc, result, lo, hi)
        finally:
            self.doc.commitTransaction()
        self.say(translate("Solstice", "sDA {:.1f} %, ASE {:.1f} %, DA mean {:.1f} % ({} sensors)").format(
            result.sda, result.ase, result.da_mean, len(result.points)))
        return True


class DaylightAutonomyCommand:
    def GetResources(self):
        return {
            "Pixmap": os.path.join(ICONS, "Solstice_DaylightAutonomy.svg"),
            "MenuText": QT_TRANSLATE_NOOP("Solstice_DaylightAutonomy", "Daylight autonomy"),
            "ToolTip": QT_TRANSLATE_NOOP(
                "Solstice_DaylightAutonomy",
                "Select floor faces, then compute a year of daylight (sDA, ASE, DA, UDI) on a sensor grid over them"),
        }

    def IsActive(self):
        return App.ActiveDocument is not None and not Gui.Control.activeDialog()

    def Activated(self):
        global active_panel
        faces = selected_faces()
        if not faces:
            _report_error(translate("Solstice", "Daylight autonomy: select the floor faces first"))
            return
        active_panel = DaylightAutonomyPanel(App.ActiveDocument, faces)
        Gui.Control.showDialog(active_panel)


# ------------------------------------------------------------------------------------------------
# Glare view


def camera_of(view):
    """(position mm, direction, up, is_perspective) of a 3D view's camera."""
    from pivy import coin

    cam = view.getCameraNode()
    rot = cam.orientation.getValue()
    pos = cam.position.getValue().getValue()
    d = rot.multVec(coin.SbVec3f(0, 0, -1)).getValue()
    up = rot.multVec(coin.SbVec3f(0, 1, 0)).getValue()
    return pos, d, up, view.getCameraType() == "Perspective"


class GlareImageDialog(QtGui.QDialog):
    """The session's false-colour (or tone-mapped) image with DGP and Ev ± standard errors."""

    def __init__(self, result, parent=None):
        super().__init__(parent)
        self.setWindowTitle(translate("Solstice", "Solstice glare view"))
        self.result = result
        w, h = result.size
        self._images = {}
        for mode, rgba in (("falsecolor", result.falsecolor), ("tonemap", result.tonemap)):
            data = bytes(rgba.tobytes() if hasattr(rgba, "tobytes") else rgba)
            self._images[mode] = (data, QtGui.QImage(data, w, h, 4 * w, QtGui.QImage.Format_RGBA8888))
        layout = QtGui.QVBoxLayout(self)
        self.picture = QtGui.QLabel()
        layout.addWidget(self.picture)
        g = result.glare
        self.figures = QtGui.QLabel(translate("Solstice", "DGP {:.3f} ± {:.3f} · Ev {:.0f} ± {:.0f} lx · {} frames").format(
            g.dgp, g.dgp_std_error, g.ev, g.ev_std_error, result.frames))
        layout.addWidget(self.figures)
        self.toggle = QtGui.QCheckBox(translate("Solstice", "False colour"))
        self.toggle.setChecked(True)
        self.toggle.toggled.connect(self._show)
        layout.addWidget(self.toggle)
        self._show(True)

    def _show(self, falsecolor):
        _data, image = self._images["falsecolor" if falsecolor else "tonemap"]
        self.picture.setPixmap(QtGui.QPixmap.fromImage(image).scaled(
            512, 512, QtCore.Qt.KeepAspectRatio, QtCore.Qt.SmoothTransformation))


class GlareViewPanel(_RunningPanel):
    title = QT_TRANSLATE_NOOP("Solstice", "Solstice glare view")

    def __init__(self, doc, camera):
        super().__init__()
        self.doc, self.camera = doc, camera
        s, o = defaults.sky(), defaults.session_options()
        tr = lambda t: translate("Solstice", t)  # noqa: E731
        self.epw = _FileField(tr("Weather file"), "EnergyPlus weather (*.epw);;RADIANCE weather (*.wea)")
        self.epw_hour = _int_spin(4213, 1, 8784)
        self.kind = QtGui.QComboBox()
        self.kind.addItems(["perez (EPW hour)", "cie_clear_sun", "cie_intermediate_sun", "cie_overcast", "uniform"])
        self.latitude = _spin(s["latitude"], -90, 90, 2, 1.0, " °")
        self.longitude = _spin(s["longitude"], -180, 180, 2, 1.0, " ° E")
        self.utc_offset = _spin(s["utc_offset_hours"], -14, 14, 1, 1.0, " h")
        self.month, self.day = _int_spin(s["month"], 1, 12), _int_spin(s["day"], 1, 31)
        self.hour = _spin(s["hour"], 0, 24, 2, 0.5, " h")
        self.size = _int_spin(256, 16, 2048)
        self.passes = _int_spin(8, 1, 10000)
        self.fc_min = _spin(o["falsecolor_min"], 0.001, 1e7, 1, 10.0, " cd/m²")
        self.fc_max = _spin(o["falsecolor_max"], 0.001, 1e7, 0, 1000.0, " cd/m²")
        pos, d, _up, perspective = camera
        self.layout.addRow(QtGui.QLabel(tr("Fisheye (-vta, 180°) at the camera: {:.2f} {:.2f} {:.2f} m").format(
            *(c * 0.001 for c in pos))))
        if not perspective:
            self.layout.addRow(QtGui.QLabel(tr("The view is orthographic: its camera stands outside the model. "
                                               "Switch to a perspective view inside the room.")))
        for label, widget in (
            (tr("Sky"), self.kind), (tr("Weather (EPW)"), self.epw), (tr("EPW hour (1–8760)"), self.epw_hour),
            (tr("Latitude"), self.latitude), (tr("Longitude"), self.longitude), (tr("UTC offset"), self.utc_offset),
            (tr("Month"), self.month), (tr("Day"), self.day), (tr("Hour (local)"), self.hour),
            (tr("Image size"), self.size), (tr("Passes"), self.passes),
            (tr("False colour from"), self.fc_min), (tr("False colour to"), self.fc_max),
        ):
            self.layout.addRow(label, widget)
        self._finish_form()
        self.dialog = None

    def sky(self) -> dict:
        import solstice

        kind = self.kind.currentText().split()[0]
        if kind == "perez":
            if not self.epw.text():
                raise ValueError(translate("Solstice", "Choose a weather file (EPW) for the Perez sky, or a CIE sky."))
            with solstice.Weather(self.epw.text()) as w:
                return w.sky(self.epw_hour.value())
        return dict(kind=kind, latitude=self.latitude.value(), longitude=self.longitude.value(),
                    utc_offset_hours=self.utc_offset.value(), month=self.month.value(), day=self.day.value(),
                    hour=self.hour.value())

    def run(self) -> bool:
        pos, d, up, _ = self.camera

        def render():
            sky = self.sky()
            view = fisheye_view(pos, d, up)
            self.say(translate("Solstice", "Rendering…"))
            return glare_view(self.doc, view, sky, size=self.size.value(), passes=self.passes.value(),
                              progress=self.on_progress, falsecolor_min=self.fc_min.value(),
                              falsecolor_max=self.fc_max.value())

        result = self.compute(render)
        if result is None:
            return False
        self.result = result
        g = result.glare
        self.say(translate("Solstice", "DGP {:.3f} ± {:.3f}, Ev {:.0f} ± {:.0f} lx").format(
            g.dgp, g.dgp_std_error, g.ev, g.ev_std_error))
        self.dialog = GlareImageDialog(result, Gui.getMainWindow())
        self.dialog.show()
        return True


class GlareViewCommand:
    def GetResources(self):
        return {
            "Pixmap": os.path.join(ICONS, "Solstice_GlareView.svg"),
            "MenuText": QT_TRANSLATE_NOOP("Solstice_GlareView", "Glare view"),
            "ToolTip": QT_TRANSLATE_NOOP(
                "Solstice_GlareView",
                "A fisheye view from the active 3D view's camera: false-colour image, DGP and Ev"),
        }

    def IsActive(self):
        doc = Gui.ActiveDocument
        return doc is not None and hasattr(doc.ActiveView, "getCameraNode") and not Gui.Control.activeDialog()

    def Activated(self):
        global active_panel
        camera = camera_of(Gui.ActiveDocument.ActiveView)
        if not all(math.isfinite(c) for c in list(camera[0]) + list(camera[1])):
            _report_error(translate("Solstice", "Glare view: the camera position is not finite"))
            return
        active_panel = GlareViewPanel(App.ActiveDocument, camera)
        Gui.Control.showDialog(active_panel)


COMMANDS = ["Solstice_DaylightAutonomy", "Solstice_GlareView"]


def register():
    Gui.addCommand("Solstice_DaylightAutonomy", DaylightAutonomyCommand())
    Gui.addCommand("Solstice_GlareView", GlareViewCommand())
