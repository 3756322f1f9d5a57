"""The irradiance cache from Python: build, sensors through it with the bias stated, save and
load, and the refusals (another scene, a truncated file)."""

from __future__ import annotations

import pytest
import solstice

BOX = """void glow sky_glow
0
0
4 10 10 10 0
sky_glow source sky
0
0
4 0 0 1 180
void plastic grey
0
0
5 {g} {g} {g} 0 0
grey polygon floor
0
0
12 0 0 0 2 0 0 2 2 0 0 2 0
grey polygon w0
0
0
12 0 0 0 0 2 0 0 2 2 0 0 2
grey polygon w1
0
0
12 2 0 0 2 0 2 2 2 2 2 2 0
grey polygon w2
0
0
12 0 0 0 0 0 2 2 0 2 2 0 0
grey polygon w3
0
0
12 0 2 0 2 2 0 2 2 2 0 2 2
"""

POINTS = [[0.5, 0.5, 0.8, 0, 0, 1], [1.5, 0.5, 0.8, 0, 0, 1], [0.5, 1.5, 0.8, 0, 0, 1], [1.5, 1.5, 0.3, 0, 0, 1]]


def box_scene(tmp_path, grey, name):
    p = tmp_path / name
    p.write_text(BOX.format(g=grey))
    s = solstice.Scene()
    s.load(p)
    return s


def test_cache_round_trip_and_refusals(tmp_path):
    with box_scene(tmp_path, 0.5, "box.rad") as scene:
        seen = []
        cache = scene.build_cache(POINTS, gather_samples=64, bounces=2, seed=4, progress=seen.append)
        assert seen and all(0.0 <= f <= 1.0 for f in seen)
        info = cache.info()
        assert info["records"] > 0 and info["bounces"] == 2
        r = scene.sensors(POINTS, cache=cache, validation_sensors=4, target_error=0.05, seed=3)
        assert isinstance(r, solstice.CachedSensors)
        plain = scene.sensors(POINTS, target_error=0.02, seed=3)
        for i in range(len(POINTS)):
            # Cache and path tracing agree within the stated bias and both standard errors.
            total = (r.cache_bias_std_error[i] ** 2 + r.std_error[i] ** 2 + plain.std_error[i] ** 2) ** 0.5
            assert abs(r.lux[i] - plain.lux[i] - r.cache_bias[i]) <= 4 * total + 0.02 * plain.lux[i]
        path = tmp_path / "box.cache"
        cache.save(path)
        back = solstice.Cache.load(scene, path)
        assert back.info()["records"] == info["records"]
        with box_scene(tmp_path, 0.4, "other.rad") as other:
            with pytest.raises(solstice.SceneMismatchError, match="another scene"):
                solstice.Cache.load(other, path)
        cut = tmp_path / "cut.cache"
        cut.write_bytes(path.read_bytes()[:60])
        with pytest.raises(solstice.ParseError, match="truncated"):
            solstice.Cache.load(scene, cut)
        with pytest.raises(solstice.CancelledError):
            scene.build_cache(POINTS, gather_samples=16, progress=lambda f: True)
        cache.close()
        back.close()


def test_session_cache_mode_states_its_error_and_follows_edits(tmp_path):
    # An open-topped box under a glowing sky, seen from inside looking down: frames read a cache
    # built for the view and state its error; after an edit the session derives a cache for the
    # edited scene; a session of another scene never reads the cache.
    scene = box_scene(tmp_path, 0.5, "box.rad")
    other = box_scene(tmp_path, 0.7, "other.rad")
    view = solstice.View(vp=(1.0, 1.0, 1.5), vd=(0.0, 0.0, -1.0), vu=(0.0, 1.0, 0.0), vh=100.0, vv=100.0)
    cache = scene.build_cache(views=[view], gather_samples=64, bounces=2, seed=3)
    session = solstice.Session(scene, view, width=48, height=48, seed=2, cache=cache)
    elsewhere = solstice.Session(other, view, width=48, height=48, seed=2, cache=cache)
    cache.close()  # the sessions keep their own references
    session.step(0)  # frame 0: the direct-only preview
    info = session.step(0)
    assert info.cache_state == "cached"
    g = session.glare()
    assert g.cached and g.ev > 0
    # Stated, finite, and a small part of Ev on this simple box (the cache's error).
    assert 0 < g.ev_cache_bias_std_error < 0.1 * g.ev
    assert abs(g.ev_cache_bias) < 0.1 * g.ev
    red = scene.define_material("void plastic red 0 0 5 .5 .1 .1 0 0")
    scene.add_mesh([[0.5, 0.5, 0.1], [1, 0.5, 0.1], [1, 1, 0.1]], [[0, 1, 2]], red)
    session.step(0)
    assert session.step(0).cache_state == "cached"
    g = session.glare()
    assert g.cached and 0 < g.ev_cache_bias_std_error < 0.1 * g.ev
    elsewhere.step(0)
    assert elsewhere.step(0).cache_state == "stale"
    assert not elsewhere.glare().cached
