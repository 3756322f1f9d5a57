"""Grasshopper glue shared by the components in ``grasshopper/*.py``: one
:class:`~solstice_rhino.runner.AsyncRunner` per component instance, runtime messages, the
document's unit scale, bitmaps.

The four functions at the top are the only lines that touch Rhino and Grasshopper themselves;
the tests replace them (see ``tests/test_grasshopper.py``), so the rest runs outside Rhino too.
"""

from __future__ import annotations

from typing import Any, Dict, List

from . import convert
from .runner import AsyncRunner, State


def _invoke_on_ui(fn) -> None:  # pragma: no cover - needs Rhino
    import Rhino  # type: ignore[import-not-found]
    import System  # type: ignore[import-not-found]

    Rhino.RhinoApp.InvokeOnUiThread(System.Action(fn))


def _document_units() -> Any:  # pragma: no cover - needs Rhino
    import Rhino  # type: ignore[import-not-found]

    return Rhino.RhinoDoc.ActiveDoc.ModelUnitSystem


def _add_message(component: Any, level: str, text: str) -> None:  # pragma: no cover - needs Grasshopper
    import Grasshopper  # type: ignore[import-not-found]

    component.AddRuntimeMessage(getattr(Grasshopper.Kernel.GH_RuntimeMessageLevel, level), text)


def _bitmap(rgba: Any) -> Any:  # pragma: no cover - needs Rhino
    from .rhino_doc import bitmap_of

    return bitmap_of(rgba)


# ------------------------------------------------------------------------------------------------

_RUNNERS: Dict[str, AsyncRunner] = {}


def runner_for(ghenv: Any) -> AsyncRunner:
    """This component's runner (made on its first solution): its results come back by
    ``ExpireSolution(True)`` on the UI thread, its progress by repainting the component."""
    comp = ghenv.Component
    key = str(comp.InstanceGuid)
    runner = _RUNNERS.get(key)
    if runner is None:
        def expire() -> None:
            if comp.OnPingDocument() is not None:  # still on a canvas
                comp.ExpireSolution(True)

        def redraw() -> None:
            comp.OnDisplayExpired(False)

        runner = _RUNNERS[key] = AsyncRunner(expire, schedule=_invoke_on_ui, redraw=redraw)
    return runner


def unit_scale() -> float:
    """Metres per unit of the active document."""
    return convert.unit_scale(_document_units())[0]


def report(ghenv: Any, messages: List[convert.Message], state: State = None) -> None:
    """Runtime messages (warnings and errors naming objects) and the progress line."""
    comp = ghenv.Component
    for m in messages:
        _add_message(comp, m.level, m.text)
    if state is not None:
        if state.status == "failed":
            _add_message(comp, "Error", state.error or "failed")
        comp.Message = state.message


def bitmap(rgba: Any) -> Any:
    return _bitmap(rgba) if rgba is not None else None
