"""6. The async runner (GH_AsyncComponent's pattern) with plain threads: a changed input cancels
the running work, results arrive through the expire callback on the "UI thread" (a queue
this test drains), and the Grasshopper work functions (sensors, annual, live glare) run under it."""

import threading
import time

import pytest
import solstice

import room
from solstice_rhino import AsyncRunner, components, convert


class UiThread:
    """Grasshopper's UI thread as a queue: `schedule` queues, `drain` runs."""

    def __init__(self):
        self.queue, self.lock = [], threading.Lock()

    def schedule(self, fn):
        with self.lock:
            self.queue.append(fn)

    def drain(self):
        with self.lock:
            todo, self.queue = self.queue, []
        for fn in todo:
            fn()
        return len(todo)


def _component():
    """A runner wired as a component wires it: expire → 'SolveInstance' reads the state."""
    ui = UiThread()
    solved = []
    runner = None

    def expire():
        solved.append(runner.state)

    runner = AsyncRunner(expire, schedule=ui.schedule)
    return runner, ui, solved


def _until(cond, timeout=30.0):
    end = time.monotonic() + timeout
    while not cond():
        if time.monotonic() > end:
            return False
        time.sleep(0.01)
    return True


def test_changed_input_cancels_running_work_and_result_arrives_by_expire():
    runner, ui, solved = _component()
    seen = {}
    started = threading.Event()

    def slow(token):
        started.set()
        while not token.wait(0.01):
            token.progress(0.5, "halfway")
        seen["a_cancelled"] = token.cancelled
        return "result of a"  # too late: nobody may see it

    st = runner.request("inputs a", slow)
    assert st.status == "running" and st.result is None
    assert started.wait(5)
    assert _until(lambda: runner.state.progress == 0.5)
    assert runner.state.message == "halfway"
    # the same inputs again (a re-solve): nothing new starts
    assert runner.request("inputs a", slow).status == "running"
    # the input changes: a is cancelled, b starts
    runner.request("inputs b", lambda token: "result of b")
    assert runner.join(5)
    assert _until(lambda: seen.get("a_cancelled") is True)
    assert ui.drain() == 1  # exactly one solution asked for
    assert [(s.key, s.status, s.result) for s in solved] == [("inputs b", "done", "result of b")]
    # the solution it triggered reads the result under the same key
    st = runner.request("inputs b", lambda token: pytest.fail("must not run again"))
    assert (st.status, st.result, st.message) == ("done", "result of b", "done")
    time.sleep(0.05)
    assert ui.drain() == 0 and runner.expires == 1


def test_failure_is_reported_not_raised():
    runner, ui, solved = _component()

    def bad(token):
        raise solstice.InvalidArgumentError("object 'x': vertex 0 coordinate z is nan")

    runner.request(1, bad)
    runner.join(5)
    ui.drain()
    assert solved[-1].status == "failed" and "vertex 0" in solved[-1].error


def _room_data(tmp_path):
    path = tmp_path / "room.3dm"
    room.write_3dm(path)
    doc = convert.Document(convert.read_3dm(path))
    parts = [p for obj in doc.objects() for p in convert.object_parts(doc, obj)[0]]
    return components.SceneData(parts, {}, [], "room")


def test_annual_cancelled_through_its_progress_callback(tmp_path, epw):
    data = _room_data(tmp_path)
    runner, ui, solved = _component()
    rays = [tuple(float(c) for c in p) for p in room.POINTS] * 8
    outcome = {}
    annual = components.annual_work(data, rays, epw, samples=256, seed=1)
    reported, changed = threading.Event(), threading.Event()

    class Held:
        """The token, its first progress report held until the input has changed (so that
        the run is surely under way when it is cancelled, on any machine)."""

        def __init__(self, token):
            self.token = token

        def progress(self, fraction, text=None):
            reported.set()
            changed.wait(10)
            return self.token.progress(fraction, text)

    def watched(token):
        try:
            return annual(Held(token))
        except solstice.CancelledError as e:
            outcome["cancelled"] = str(e)
            raise

    runner.request("grid 1", watched)
    assert reported.wait(30)
    runner.request("grid 2", lambda token: "other")  # the grid changed
    changed.set()
    assert runner.join(30) and _until(lambda: "cancelled" in outcome, 30)
    ui.drain()
    assert [s.result for s in solved] == ["other"]
    # uncancelled, the same work completes with real numbers
    runner2, ui2, solved2 = _component()
    runner2.request("grid 1", components.annual_work(data, rays[:4], epw, samples=64, seed=1))
    assert runner2.join(60)
    ui2.drain()
    res = solved2[-1].result
    assert solved2[-1].status == "done" and 0 <= res.sda <= 100 and len(res.da) == 4


def test_live_glare_work_publishes_while_refining(tmp_path):
    data = _room_data(tmp_path)
    runner, ui, solved = _component()
    view = components.view_from_camera((2, 3.5, 1.2), (0, -1, 0))
    runner.request("live", components.live_work(data, room.SKY, view, width=64, height=64, max_frames=8, interval_s=0.05))
    assert runner.join(60)
    ui.drain()
    final = solved[-1]
    assert final.status == "done" and final.result.converged and final.result.frames == 8
    g = final.result.glare
    assert 0 < g.dgp < 1 and g.dgp_std_error > 0 and g.ev > 0 and final.result.rgba.shape == (64, 64, 4)


def test_sensors_work_matches_a_direct_call(tmp_path):
    data = _room_data(tmp_path)
    sky = components.sky_fields(**{k: v for k, v in room.SKY.items()})
    rays = components.sensor_rays([p[:3] for p in room.POINTS], [p[3:] for p in room.POINTS])
    runner, ui, solved = _component()
    runner.request("s", components.sensors_work(data, sky, rays * 3, seed=5))
    assert runner.join(30)
    ui.drain()
    scene, _ = data.build(sky)
    direct = scene.sensors(rays * 3, seed=5)
    scene.close()
    assert solved[-1].result.lux == pytest.approx(list(direct.lux), rel=1e-12)
