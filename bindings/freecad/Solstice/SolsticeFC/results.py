"""Daylight results in the document: a grid mesh coloured per sensor by DA, a legend beside it
(colour bar, values, the sDA criterion line) and a spreadsheet of the figures. All objects
go into one group and carry the property ``SolsticeRole``, so that exports leave them out.
Colours come from the library's palette (``solstice.host.colour_scale``); values from the
result. Works in ``freecadcmd`` too (the colours are stored on the mesh object)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import FreeCAD as App
import Mesh
from solstice import host

from .scene import MM_TO_M, ROLE_PROPERTY

M_TO_MM = 1.0 / MM_TO_M
LEGEND_SEGMENTS = 20  # colour bar resolution
COLOUR_PROPERTY = "SolsticeFaceColors"


def translate(context: str, text: str) -> str:
    try:
        return App.Qt.translate(context, text)
    except Exception:  # freecadcmd without Qt
        return text


@dataclass
class ResultObjects:
    group: object
    grid: object
    legend: object
    labels: list
    sheet: object


def _tag(obj, role: str) -> None:
    obj.addProperty("App::PropertyString", ROLE_PROPERTY, "Solstice", "What this object shows (not exported)")
    setattr(obj, ROLE_PROPERTY, role)
    obj.setEditorMode(ROLE_PROPERTY, 1)


def _coloured_mesh(doc, name: str, label: str, quads, vertices_m, colours, role: str):
    """A Mesh::Feature of quads (two triangles each) with one colour per quad, stored in a
    colour-list property that the mesh view shows per face (``Coloring``)."""
    points = [App.Vector(*(c * M_TO_MM for c in v)) for v in vertices_m]
    facets, face_colours = [], []
    for quad, colour in zip(quads, colours):
        a, b, c, d = quad
        facets += [(a, b, c), (a, c, d)]
        face_colours += [tuple(colour)] * 2
    obj = doc.addObject("Mesh::Feature", name)
    obj.Label = label
    obj.Mesh = Mesh.Mesh((points, facets))
    _tag(obj, role)
    obj.addProperty("App::PropertyColorList", COLOUR_PROPERTY, "Solstice", "Colour of each facet")
    setattr(obj, COLOUR_PROPERTY, face_colours)
    vo = getattr(obj, "ViewObject", None)
    if vo is not None:
        vo.Lighting = "Two side"
        vo.LineColor = (0.2, 0.2, 0.2)
    return obj


def _show_colours(obj) -> None:
    """Turn on per-facet colours (after a recompute: the view needs the mesh first)."""
    vo = getattr(obj, "ViewObject", None)
    if vo is not None and hasattr(vo, "Coloring"):
        vo.Coloring = False  # toggled, so that the view reads the colour list again
        vo.Coloring = True


def _annotation(doc, text, position_m, role: str):
    a = doc.addObject("App::Annotation", "SolsticeLabel")
    a.LabelText = [text]
    a.Position = App.Vector(*(c * M_TO_MM for c in position_m))
    _tag(a, role)
    vo = getattr(a, "ViewObject", None)
    if vo is not None:
        vo.FontSize = 14
        vo.TextColor = (0.0, 0.0, 0.0)
    return a


def _legend(doc, result, lo, hi, mark, title):
    """A vertical colour bar at the grid's +x side, its values, and a black line at ``mark``."""
    xs = [v[0] for v in result.grid.cell_vertices]
    ys = [v[1] for v in result.grid.cell_vertices]
    z = max(v[2] for v in result.grid.cell_vertices)
    x0, x1 = max(xs) + 0.4, max(xs) + 0.7
    y0 = min(ys)
    length = max(max(ys) - y0, 1.0)
    vertices, quads, colours = [], [], []

    def quad(ya, yb, colour, xa=x0, xb=x1):
        base = len(vertices)
        vertices.extend([(xa, ya, z), (xb, ya, z), (xb, yb, z), (xa, yb, z)])
        quads.append((base, base + 1, base + 2, base + 3))
        colours.append(colour)

    for k in range(LEGEND_SEGMENTS):
        mid = lo + (hi - lo) * (k + 0.5) / LEGEND_SEGMENTS
        quad(y0 + length * k / LEGEND_SEGMENTS, y0 + length * (k + 1) / LEGEND_SEGMENTS, host.colour_scale(mid, lo, hi))
    labels = []
    for value, _colour in host.legend_entries(lo, hi, 6):
        y = y0 + length * (value - lo) / (hi - lo)
        labels.append(_annotation(doc, f"{value:g} %", (x1 + 0.1, y, z), "legend"))
    if mark is not None and lo < mark < hi:
        y = y0 + length * (mark - lo) / (hi - lo)
        quad(y - 0.015, y + 0.015, (0.0, 0.0, 0.0), x0 - 0.1, x1 + 0.1)
        labels.append(_annotation(doc, translate("Solstice", "— {} % (sDA criterion)").format(f"{mark:g}"),
                                  (x1 + 0.6, y, z), "legend"))
    labels.append(_annotation(doc, title, (x0, y0 + length + 0.3, z), "legend"))
    legend = _coloured_mesh(doc, "SolsticeLegend", translate("Solstice", "DA legend"), quads, vertices, colours,
                            "legend")
    return legend, labels


def _sheet(doc, result):
    sheet = doc.addObject("Spreadsheet::Sheet", "SolsticeDAResults")
    sheet.Label = translate("Solstice", "Daylight autonomy results")
    _tag(sheet, "da_table")
    rows = [
        ("sDA (%)", result.sda), ("ASE (%)", result.ase), ("DA mean (%)", result.da_mean),
        ("cDA mean (%)", result.cda_mean), ("UDI below (%)", result.udi[0]), ("UDI within (%)", result.udi[1]),
        ("UDI above (%)", result.udi[2]), ("occupied hours", result.occupied_hours), ("sensors", len(result.points)),
        ("grid spacing (m)", result.grid.spacing), ("grid height (m)", result.grid.height),
    ] + [(k, v) for k, v in sorted(result.options.items()) if not isinstance(v, (tuple, list))]
    sheet.set("A1", "'" + translate("Solstice", "Solstice daylight autonomy"))
    sheet.set("A2", "'EPW")
    sheet.set("B2", "'" + result.epw)
    for r, (name, value) in enumerate(rows, start=3):
        sheet.set(f"A{r}", "'" + name)
        sheet.set(f"B{r}", repr(float(value)) if isinstance(value, float) else str(value))
    head = len(rows) + 4
    for col, name in zip("ABCDEF", ("sensor", "x (m)", "y (m)", "z (m)", "DA (%)", "ASE hours")):
        sheet.set(f"{col}{head}", "'" + name)
    for k, (p, da, ase) in enumerate(zip(result.points, result.da, result.ase_hours)):
        r = head + 1 + k
        for col, value in zip("ABCDEF", (k, p[0], p[1], p[2], da, ase)):
            sheet.set(f"{col}{r}", repr(float(value)) if isinstance(value, float) else str(value))
    return sheet, head


def show_daylight(doc, result, lo: float = 0.0, hi: float = 100.0, mark: Optional[float] = None) -> ResultObjects:
    """Add the result's grid (coloured by DA on ``lo``–``hi`` %), legend (``mark``, default the
    sDA criterion of 50 %, drawn as a line) and spreadsheet to ``doc``, in one group."""
    mark = result.options.get("sda_percent", 50.0) if mark is None else mark
    colours = [host.colour_scale(da, lo, hi) for da in result.da]
    title = translate("Solstice", "DA (%): sDA {sda:.1f} %, ASE {ase:.1f} %").format(sda=result.sda, ase=result.ase)
    group = doc.addObject("App::DocumentObjectGroup", "SolsticeResults")
    group.Label = translate("Solstice", "Solstice results")
    _tag(group, "group")
    grid = _coloured_mesh(doc, "SolsticeDA", translate("Solstice", "DA grid"), result.grid.cell_faces,
                          result.grid.cell_vertices, colours, "da_grid")
    legend, labels = _legend(doc, result, lo, hi, mark, title)
    sheet, _ = _sheet(doc, result)
    for obj in [grid, legend, *labels, sheet]:
        group.addObject(obj)
    doc.recompute()
    for obj in (grid, legend):
        _show_colours(obj)
    return ResultObjects(group, grid, legend, labels, sheet)
