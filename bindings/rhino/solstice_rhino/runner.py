"""Long work off Grasshopper's UI thread (the pattern of Speckle's GH_AsyncComponent).

A component's ``SolveInstance`` calls :meth:`AsyncRunner.request` with a key made from its
inputs and a work function. A new key cancels the running work (its token's ``cancelled``
turns true: an annual run's progress callback returns it, a session loop checks it) and starts
the new work on a worker thread; the same key returns the state without starting anything.
When the work finishes — or publishes a partial result, as a refining session does — the runner
asks for a new solution through ``expire`` (in Grasshopper
``ghenv.Component.ExpireSolution(True)``), run by ``schedule`` on the UI thread
(``Rhino.RhinoApp.InvokeOnUiThread``); that solution finds the result under the same key.
Results of cancelled work are dropped. Progress goes to ``redraw`` (repaint the canvas so the
component's message shows it), at most every ``redraw_interval_s``.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from typing import Any, Callable, Optional

import solstice


class Token:
    """What the work sees: ``cancelled``, :meth:`progress` and :meth:`publish`."""

    def __init__(self, runner: "AsyncRunner"):
        self._runner = runner
        self._cancel = threading.Event()

    @property
    def cancelled(self) -> bool:
        return self._cancel.is_set()

    def cancel(self) -> None:
        self._cancel.set()

    def wait(self, seconds: float) -> bool:
        """Sleep up to ``seconds``; True if cancelled meanwhile."""
        return self._cancel.wait(seconds)

    def progress(self, fraction: float, text: Optional[str] = None) -> bool:
        """Report progress (0–1); returns ``cancelled``, so it serves as the progress callback
        of :meth:`solstice.Scene.annual` directly."""
        self._runner._progress(self, float(fraction), text)
        return self.cancelled

    def publish(self, value: Any) -> None:
        """A partial result (the work goes on): shown by the next solution."""
        self._runner._deliver(self, value, final=False)


@dataclass(frozen=True)
class State:
    """``status``: "idle", "running", "done", "failed" or "cancelled"; ``result`` the latest
    (partial while running) result, ``error`` the failure's text."""

    key: Any
    status: str
    progress: float
    result: Any
    error: Optional[str]
    text: Optional[str]

    @property
    def message(self) -> str:
        """The component's message line."""
        if self.status == "running":
            return self.text or f"{100 * self.progress:.0f} %"
        if self.status == "failed":
            return "failed"
        return {"done": "done", "cancelled": "cancelled", "idle": ""}[self.status]


class AsyncRunner:
    def __init__(
        self,
        expire: Callable[[], None],
        schedule: Optional[Callable[[Callable[[], None]], None]] = None,
        redraw: Optional[Callable[[], None]] = None,
        redraw_interval_s: float = 0.2,
    ):
        self._expire_cb = expire
        self._schedule = schedule or (lambda fn: fn())
        self._redraw = redraw
        self._redraw_interval = redraw_interval_s
        self._last_redraw = 0.0
        self._lock = threading.Lock()
        self._token: Optional[Token] = None
        self._thread: Optional[threading.Thread] = None
        self._expire_pending = False
        self._state = State(None, "idle", 0.0, None, None, None)
        self.expires = 0  # solutions requested (for tests and diagnostics)

    # -- the component's side -----------------------------------------------------------------

    def request(self, key: Any, work: Callable[[Token], Any]) -> State:
        """The state for inputs ``key``; starts ``work(token)`` on a worker when the key is new
        (cancelling the work of the previous key)."""
        with self._lock:
            self._expire_pending = False  # this is the solution that was asked for
            if key == self._state.key and self._state.status != "idle":
                return self._state
            if self._token is not None:
                self._token.cancel()
            token = self._token = Token(self)
            self._state = State(key, "running", 0.0, None, None, None)
            thread = threading.Thread(target=self._run, args=(token, work), name="solstice-worker", daemon=True)
            self._thread = thread
        thread.start()
        return self.state

    @property
    def state(self) -> State:
        with self._lock:
            return self._state

    def cancel(self) -> None:
        """Cancel the running work (the component was removed or disabled)."""
        with self._lock:
            if self._token is not None:
                self._token.cancel()
            if self._state.status == "running":
                self._state = State(self._state.key, "cancelled", self._state.progress, self._state.result, None, None)

    def join(self, timeout: Optional[float] = None) -> bool:
        """Wait for the current worker (tests); True if it ended."""
        t = self._thread
        if t is not None:
            t.join(timeout)
            return not t.is_alive()
        return True

    # -- the worker's side --------------------------------------------------------------------

    def _run(self, token: Token, work: Callable[[Token], Any]) -> None:
        try:
            value = work(token)
        except solstice.CancelledError:
            self._finish(token, "cancelled", None, None)
        except Exception as e:  # noqa: BLE001 - shown as the component's error message
            self._finish(token, "failed", None, str(e))
        else:
            if token.cancelled:
                self._finish(token, "cancelled", None, None)
            else:
                self._deliver(token, value, final=True)

    def _finish(self, token: Token, status: str, value: Any, error: Optional[str]) -> None:
        with self._lock:
            if token is not self._token:
                return  # superseded: nobody waits for it
            s = self._state
            self._state = State(s.key, status, 1.0 if status == "done" else s.progress,
                                value if status == "done" else s.result, error, None)
        if status != "cancelled":
            self._request_solution()

    def _deliver(self, token: Token, value: Any, final: bool) -> None:
        if final:
            self._finish(token, "done", value, None)
            return
        with self._lock:
            if token is not self._token or token.cancelled:
                return
            s = self._state
            self._state = State(s.key, s.status, s.progress, value, None, s.text)
        self._request_solution()

    def _progress(self, token: Token, fraction: float, text: Optional[str]) -> None:
        with self._lock:
            if token is not self._token or token.cancelled:
                return
            s = self._state
            self._state = State(s.key, s.status, fraction, s.result, None, text)
        now = time.monotonic()
        if self._redraw is not None and now - self._last_redraw >= self._redraw_interval:
            self._last_redraw = now
            self._schedule(self._redraw)

    def _request_solution(self) -> None:
        with self._lock:
            if self._expire_pending:
                return  # one is on its way; it will read the newest state
            self._expire_pending = True

        def expire() -> None:
            self.expires += 1
            self._expire_cb()

        self._schedule(expire)
