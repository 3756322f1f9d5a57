"""Annual — Grasshopper (Rhino 8 script component, Python 3).

Inputs:  S scene, P grid points (list), N normals (list; default up), EPW path, Samples
         (default 256), Seed
Outputs: sDA (% of sensors), ASE (% of sensors), DA (list, % of occupied hours per sensor),
         ASE_hours (list)
A year of daylight on a worker: the message shows the percentage done; a changed input makes
the library's progress callback return True, which stops the run; the result comes back by
expiring this component.
"""
# r: numpy
from solstice_rhino import components, ghglue

sDA = ASE = DA = ASE_hours = None
if S is not None and P and EPW:
    rays = components.sensor_rays(P, N, ghglue.unit_scale())
    samples, seed = int(Samples or 256), int(Seed or 1)
    key = ("annual", S.key, tuple(rays), str(EPW), samples, seed)
    work = components.annual_work(S, rays, str(EPW), samples=samples, seed=seed)
    state = ghglue.runner_for(ghenv).request(key, work)  # noqa: F821
    ghglue.report(ghenv, [], state)  # noqa: F821
    if state.status == "done":
        r = state.result
        sDA, ASE, DA, ASE_hours = r.sda, r.ase, [float(x) for x in r.da], [int(x) for x in r.ase_hours]
