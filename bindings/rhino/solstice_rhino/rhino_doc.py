"""The Rhino-only part of live glare: RhinoDoc events → :class:`LiveGlare`, a display conduit
drawing the session's picture and DGP/Ev in the viewport, the active viewport as a view, the
document's sun as a sky, and what the ``SolsticeLiveGlare`` command toggles.

Everything here needs RhinoCommon (Rhino 8, CPython 3.9) and was NOT run where this package
is tested (see the README's list); the logic it calls — conversion, ABI edits, the event order
— is in :mod:`convert` and :mod:`live` and is tested with rhino3dm.
"""

from __future__ import annotations

import math
import time
from typing import Any, Optional

import Rhino  # type: ignore[import-not-found]
import System  # type: ignore[import-not-found]

import solstice

from . import convert
from .live import LiveGlare, RhinoEventOrder

_REFRESH_S = 0.3  # how often the viewport shows a newer picture


def view_of_viewport(viewport: Any, scale: float, fisheye: bool = True) -> solstice.View:
    """The viewport's camera as a RADIANCE view: a 180° fisheye (``-vta``, what DGP is defined
    for) along the camera direction, or its perspective frustum."""
    loc, d, up = viewport.CameraLocation, viewport.CameraDirection, viewport.CameraUp
    vp = (loc.X * scale, loc.Y * scale, loc.Z * scale)
    if fisheye:
        return solstice.View(kind="a", vp=vp, vd=(d.X, d.Y, d.Z), vu=(up.X, up.Y, up.Z), vh=180.0, vv=180.0)
    ok, _diag, half_v, half_h = viewport.GetCameraAngles()
    return solstice.View(kind="v", vp=vp, vd=(d.X, d.Y, d.Z), vu=(up.X, up.Y, up.Z),
                         vh=2 * math.degrees(half_h), vv=2 * math.degrees(half_v))


def sky_of_document(doc: Any) -> dict:
    """A CIE clear sky with sun for the document's sun (site and local date/time)."""
    sun = doc.Lights.Sun
    when = sun.GetDateTime(System.DateTimeKind.Local)
    return dict(kind="cie_clear_sun", latitude=sun.Latitude, longitude=sun.Longitude,
                utc_offset_hours=sun.TimeZone, month=when.Month, day=when.Day,
                hour=when.Hour + when.Minute / 60.0)


def bitmap_of(rgba: Any) -> Any:
    """A System.Drawing.Bitmap of an (h, w, 4) RGBA8 array (rows from the top)."""
    import numpy as np

    h, w = rgba.shape[:2]
    bgra = np.ascontiguousarray(rgba[:, :, [2, 1, 0, 3]]).tobytes()
    bmp = System.Drawing.Bitmap(w, h, System.Drawing.Imaging.PixelFormat.Format32bppArgb)
    rect = System.Drawing.Rectangle(0, 0, w, h)
    data = bmp.LockBits(rect, System.Drawing.Imaging.ImageLockMode.WriteOnly, bmp.PixelFormat)
    try:
        System.Runtime.InteropServices.Marshal.Copy(System.Array[System.Byte](bgra), 0, data.Scan0, len(bgra))
    finally:
        bmp.UnlockBits(data)
    return bmp


class GlareConduit(Rhino.Display.DisplayConduit):
    """Draws the latest picture in the viewport's top-left corner and DGP/Ev under it."""

    __namespace__ = "SolsticeRhino"  # pythonnet: .NET subclasses need a namespace

    def __init__(self):
        super().__init__()
        self.bitmap = None
        self.text = "Solstice: starting"

    def DrawForeground(self, e):  # noqa: N802 - RhinoCommon's name
        if self.bitmap is not None:
            e.Display.DrawBitmap(self.bitmap, 10, 10)
        e.Display.Draw2dText(self.text, System.Drawing.Color.White, Rhino.Geometry.Point2d(14, 26 + self._h()), False, 14)

    def _h(self) -> int:
        return self.bitmap.Size.Height if self.bitmap is not None else 0


class LiveSession:
    """What ``SolsticeLiveGlare`` starts: a :class:`LiveGlare` of the active document and view,
    its events subscribed, the conduit on, a refresh on Rhino's idle loop. :meth:`close` undoes
    all of it."""

    def __init__(self, doc: Any, width: int = 192, height: int = 192):
        self.doc = doc
        scale = convert.unit_scale(doc.ModelUnitSystem)[0]
        self.scale = scale
        self.viewport = doc.Views.ActiveView.ActiveViewport
        self.view = view_of_viewport(self.viewport, scale)
        self.live = LiveGlare(doc, self.view, sky=sky_of_document(doc), width=width, height=height)
        self.order = RhinoEventOrder(self.live)
        self.conduit = GlareConduit()
        self.conduit.Enabled = True
        self._last = 0.0
        self._camera = self._camera_key()
        R = Rhino.RhinoDoc
        self._handlers = [
            (R.AddRhinoObject, lambda s, e: self.order.add(e.TheObject)),
            (R.DeleteRhinoObject, lambda s, e: self.order.delete(e.ObjectId)),
            (R.ReplaceRhinoObject, lambda s, e: self.order.replace(e.NewRhinoObject)),
            (R.BeforeTransformObjects, lambda s, e: self.order.before_transform(
                [o.Id for o in e.Objects], e.Transform, e.ObjectsWillBeCopied)),
            (R.ModifyObjectAttributes, lambda s, e: self.order.attributes(e.RhinoObject, e.OldAttributes, e.NewAttributes)),
            (R.LayerTableEvent, self._layer_event),
        ]
        for event, handler in self._handlers:
            event += handler
        Rhino.RhinoApp.Idle += self._idle
        self.live.start()
        for m in self.live.messages:
            Rhino.RhinoApp.WriteLine(f"Solstice: {m.text}")

    def _layer_event(self, sender, e):
        if str(e.EventType).endswith("Modified") and e.OldState.IsVisible != e.NewState.IsVisible:
            self.live.on_layer_visibility(e.LayerIndex, e.NewState.IsVisible)

    def _camera_key(self):
        vp = self.viewport
        return (str(vp.CameraLocation), str(vp.CameraDirection), str(vp.CameraUp))

    def _idle(self, sender, e):
        if time.monotonic() - self._last < _REFRESH_S:
            return
        self._last = time.monotonic()
        if self._camera_key() != self._camera:  # the user looked elsewhere: restart the view
            self._camera = self._camera_key()
            self.live.session.set_view(view_of_viewport(self.viewport, self.scale))
        res = self.live.latest("falsecolor")
        self.conduit.bitmap = Rhino.Display.DisplayBitmap(bitmap_of(res.rgba))
        if res.glare is not None:
            g = res.glare
            self.conduit.text = (f"DGP {g.dgp:.3f} ± {g.dgp_std_error:.3f}   Ev {g.ev:.0f} ± {g.ev_std_error:.0f} lx"
                                 f"   frame {res.info.frames_total}{'' if res.current else ' (updating)'}")
        else:
            self.conduit.text = f"Solstice: {res.error or 'no figures yet'}"
        self.doc.Views.Redraw()

    def close(self) -> None:
        Rhino.RhinoApp.Idle -= self._idle
        for event, handler in self._handlers:
            event -= handler
        self.conduit.Enabled = False
        self.live.close()
        self.doc.Views.Redraw()


_SESSION: Optional[LiveSession] = None


def toggle(doc: Any) -> bool:
    """The ``SolsticeLiveGlare`` command: start live glare, or stop it if running; returns
    whether it runs now."""
    global _SESSION
    if _SESSION is not None:
        _SESSION.close()
        _SESSION = None
        return False
    _SESSION = LiveSession(doc)
    return True
