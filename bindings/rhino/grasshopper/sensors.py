"""Sensors — Grasshopper (Rhino 8 script component, Python 3).

Inputs:  S scene, Sky, P points (list), N normals (list; default up), Seed (int, default 1)
Outputs: Lux (list), Err (list: standard error, lux)
Runs on a worker, in one library call (the numbers of `solstice sensors --seed` on the same
scene); a changed input starts the new run at once and the stale result is dropped; the result
comes back by expiring this component.
"""
# r: numpy
from solstice_rhino import components, ghglue

Lux = Err = None
if S is not None and Sky is not None and P:
    rays = components.sensor_rays(P, N, ghglue.unit_scale())
    seed = int(Seed) if Seed is not None else 1
    key = ("sensors", S.key, repr(sorted(Sky.items())), tuple(rays), seed)
    state = ghglue.runner_for(ghenv).request(key, components.sensors_work(S, Sky, rays, seed=seed))  # noqa: F821
    ghglue.report(ghenv, [], state)  # noqa: F821
    if state.status == "done":
        Lux, Err = state.result.lux, state.result.std_error
