"""A minimal test runner for scripts that FreeCAD executes (FreeCAD's Python has no pytest):
``@test`` registers a function; :func:`run` runs them in order, prints ``PASS``/``FAIL`` lines
and appends one JSON line per test to ``$SOLSTICE_FC_RESULTS`` as soon as it is known, so that
the shell runner can count results even if FreeCAD dies half-way."""

from __future__ import annotations

import json
import math
import os
import sys
import time
import traceback

_TESTS = []
_NOTES = []


def note(text: str) -> None:
    """A line about the current test (numbers worth seeing), shown by the runner."""
    _NOTES.append(text)
    print(text, file=sys.__stdout__, flush=True)


def test(fn):
    _TESTS.append(fn)
    return fn


def close(a, b, rel=0.0, abs_tol=0.0, what=""):
    """Assert ``a ≈ b`` with a message showing both numbers."""
    if not math.isclose(a, b, rel_tol=rel, abs_tol=abs_tol):
        raise AssertionError(f"{what}: {a!r} != {b!r} (rel {rel}, abs {abs_tol})")


def _record(entry: dict) -> None:
    path = os.environ.get("SOLSTICE_FC_RESULTS")
    if path:
        with open(path, "a", encoding="utf-8") as f:
            f.write(json.dumps(entry) + "\n")


def run(suite: str) -> int:
    """Run the registered tests; returns the number of failures."""
    failed = 0
    only = os.environ.get("SOLSTICE_FC_ONLY")
    for fn in _TESTS:
        if only and only not in fn.__name__:
            continue
        t0 = time.monotonic()
        _NOTES.clear()
        try:
            fn()
            ok, detail = True, ""
        except BaseException as e:  # noqa: BLE001 - a test's failure of any kind is reported
            ok, detail = False, "".join(traceback.format_exception(type(e), e, e.__traceback__))
            failed += 1
        dt = time.monotonic() - t0
        name = f"{suite}::{fn.__name__}"
        print(f"\n{'PASS' if ok else 'FAIL'} {name} ({dt:.1f} s)", file=sys.__stdout__, flush=True)
        if detail:
            print(detail, file=sys.__stdout__, flush=True)
        _record({"name": name, "ok": ok, "seconds": round(dt, 2), "notes": list(_NOTES), "detail": detail[-3000:]})
    return failed
