"""Materials of Rhino objects as RADIANCE text, first found: user text ``radiance`` on the
object (a block part: the part, then the instance), then on its own layer (RADIANCE text, or the
bare name of a material already in the scene; parent layers' text is not inherited); the render
material (its own ``radiance`` user text, else glass when its transparency is ≥ 0.5, else its
diffuse colour as plastic); the display colour as plastic; else grey
``solstice.host.DEFAULT_MATERIAL``. Colours are sRGB bytes → linear (``host.srgb_to_linear``); a
black display colour (Rhino's default layer colour) counts as no colour.

``doc`` is a :class:`solstice_rhino.convert.Document`; rhino3dm and RhinoCommon alike.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional, Tuple

from solstice import host

#: The user-text key holding an object's or layer's RADIANCE material.
USER_TEXT_KEY = "radiance"
#: Render materials at least this transparent become glass.
GLASS_TRANSPARENCY = 0.5
#: The most a clear pane can transmit (RADIANCE transmissivity 1; `sol_glass_transmissivity`).
GLASS_T_MAX = host.GLASS_MAX_TRANSMITTANCE


@dataclass
class Material:
    """Where a part's material comes from: RADIANCE ``text`` (or a bare material ``name``)
    and, for messages, ``source``."""

    text: str
    source: str

    @property
    def is_name(self) -> bool:
        return len(self.text.split()) == 1


def enum_name(value: Any) -> str:
    """``ObjectMaterialSource.MaterialFromLayer`` → ``"MaterialFromLayer"`` (both APIs)."""
    return str(value).split(".")[-1]


def rgba(colour: Any) -> Tuple[int, int, int, int]:
    """A colour as (r, g, b, a) bytes: rhino3dm gives tuples, RhinoCommon System.Drawing.Color."""
    if isinstance(colour, (tuple, list)):
        c = list(colour) + [255] * (4 - len(colour))
        return int(c[0]), int(c[1]), int(c[2]), int(c[3])
    return int(colour.R), int(colour.G), int(colour.B), int(colour.A)


def _user_text(owner: Any) -> Optional[str]:
    text = owner.GetUserString(USER_TEXT_KEY) if owner is not None else None
    return text.strip() if text and text.strip() else None


def _colour_material(tag: str, colour: Any, source: str) -> Optional[Material]:
    r, g, b, _ = rgba(colour)
    if (r, g, b) == (0, 0, 0):
        return None  # Rhino's default layer colour: no colour chosen
    lin = host.srgb_to_linear((r / 255.0, g / 255.0, b / 255.0))
    return Material(host.plastic(f"rhino_{tag}_{r:02x}{g:02x}{b:02x}", lin), source)


def _render_material(doc: Any, index: int) -> Optional[Material]:
    mat = doc.material(index)
    if mat is None:
        return None
    name = host.radiance_name(f"rhino_{mat.Name or index}")
    text = _user_text(mat)
    if text:
        return Material(text, f"user text on render material '{mat.Name}'")
    t = float(mat.Transparency)
    if t >= GLASS_TRANSPARENCY:
        tt = min(t, GLASS_T_MAX)
        return Material(host.glass(name, (tt, tt, tt)), f"render material '{mat.Name}' (transparency {t:g})")
    r, g, b, _ = rgba(mat.DiffuseColor)
    lin = host.srgb_to_linear((r / 255.0, g / 255.0, b / 255.0))
    return Material(host.plastic(name, lin), f"render material '{mat.Name}'")


def _material_index(doc: Any, attrs: Any, parent: Any) -> int:
    src = enum_name(attrs.MaterialSource)
    if src == "MaterialFromObject":
        return int(attrs.MaterialIndex)
    if src == "MaterialFromParent" and parent is not None:
        return _material_index(doc, parent, None)
    layer = doc.layer(int(attrs.LayerIndex))
    return int(layer.RenderMaterialIndex) if layer is not None else -1


def _display_colour(doc: Any, attrs: Any, parent: Any) -> Optional[Material]:
    src = enum_name(attrs.ColorSource)
    if src == "ColorFromObject":
        return _colour_material("colour", attrs.ObjectColor, "object colour")
    if src == "ColorFromParent" and parent is not None:
        return _display_colour(doc, parent, None)
    if src == "ColorFromMaterial":
        mat = doc.material(_material_index(doc, attrs, parent))
        if mat is not None:
            return _colour_material("colour", mat.DiffuseColor, f"colour of material '{mat.Name}'")
    layer = doc.layer(int(attrs.LayerIndex))
    if layer is None:
        return None
    return _colour_material("colour", layer.Color, f"colour of layer '{doc.layer_path(int(attrs.LayerIndex))}'")


def material_of(doc: Any, attrs: Any, parent: Any = None) -> Material:
    """The material of an object (``parent``: the block instance holding it, if any)."""
    for owner, what in ((attrs, "object"), (parent, "block instance")):
        text = _user_text(owner)
        if text:
            return Material(text, f"user text '{USER_TEXT_KEY}' on the {what}")
    li = int(attrs.LayerIndex)
    text = _user_text(doc.layer(li))  # the object's own layer only: a sub-layer is not its parent
    if text:
        return Material(text, f"user text '{USER_TEXT_KEY}' on layer '{doc.layer_path(li)}'")
    found = _render_material(doc, _material_index(doc, attrs, parent))
    if found is None:
        found = _display_colour(doc, attrs, parent)
    return found or Material(host.DEFAULT_MATERIAL, "default grey")

