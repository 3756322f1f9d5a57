"""Live Glare — Grasshopper (Rhino 8 script component, Python 3).

Inputs:  S scene, Sky, Eye (point), Dir (vector), Up (vector, default Z), Size (pixels, default
         128), Frames (refinement stops after this many, default 64), Seed
Outputs: DGP, DGP_err, Ev, Ev_err (lux), UGR, UGR_err, Image (System.Drawing.Bitmap, false
         colour), Frame
A 180° fisheye session refines on a worker; every half second its figures and picture come out
(the component expires itself on the UI thread); an upstream change stops it and starts anew.
"""
# r: numpy
from solstice_rhino import components, ghglue

DGP = DGP_err = Ev = Ev_err = UGR = UGR_err = Image = Frame = None
if S is not None and Sky is not None and Eye is not None and Dir is not None:
    view = components.view_from_camera(Eye, Dir, Up or (0, 0, 1), unit_scale=ghglue.unit_scale())
    size, frames, seed = int(Size or 128), int(Frames or 64), int(Seed or 1)
    key = ("live", S.key, repr(sorted(Sky.items())), view.to_string(), size, frames, seed)
    work = components.live_work(S, Sky, view, width=size, height=size, seed=seed, max_frames=frames)
    state = ghglue.runner_for(ghenv).request(key, work)  # noqa: F821
    ghglue.report(ghenv, [], state)  # noqa: F821
    snap = state.result
    if snap is not None:
        Frame, Image = snap.frames, ghglue.bitmap(snap.rgba)
        if snap.glare is not None:
            g = snap.glare
            DGP, DGP_err, Ev, Ev_err, UGR, UGR_err = g.dgp, g.dgp_std_error, g.ev, g.ev_std_error, g.ugr, g.ugr_std_error
        elif snap.error:
            ghglue.report(ghenv, [components.Message("Warning", snap.error)])  # noqa: F821
