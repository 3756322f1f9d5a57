"""Solstice for Rhino 8 and Grasshopper: Rhino geometry into Solstice scenes (:mod:`convert`),
live glare driven by document events (:mod:`live`), and the worker that keeps Grasshopper
components responsive (:mod:`runner`). Runs on RhinoCommon inside Rhino and on rhino3dm
outside it; the Rhino-only glue is in :mod:`rhino_doc`."""

from .convert import Document, Message, Options, load_3dm, load_document
from .live import LiveGlare
from .runner import AsyncRunner

__all__ = ["AsyncRunner", "Document", "LiveGlare", "Message", "Options", "load_3dm", "load_document"]
