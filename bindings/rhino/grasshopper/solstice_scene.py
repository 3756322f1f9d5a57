"""Solstice Scene — Grasshopper (Rhino 8 script component, Python 3).

Inputs:  G  geometry (list: meshes, Breps, Extrusions, SubDs)
         L  layer name per item (list, longest-list; default "default")
         M  RADIANCE material text or material name per item (list; default grey plastic)
         N  name per item, for messages (list, optional)
Outputs: S  the scene (solstice_rhino.components.SceneData, for Sensors / Live Glare / Annual)
         T  triangles, layers and materials, as text
Conversion is quick, so it runs in the solution itself; items that fail give a runtime message
naming them and are left out.
"""
# r: numpy
from solstice_rhino import components, ghglue

S = components.scene_data(G or [], L, M, ghglue.unit_scale(), N)
ghglue.report(ghenv, S.messages)  # noqa: F821 - ghenv is the component's
T = f"{sum(len(p.triangles) for p in S.parts)} triangles, {len(S.parts)} meshes, layers {S.layers}"
ghenv.Component.Message = f"{len(S.parts)} meshes"  # noqa: F821
