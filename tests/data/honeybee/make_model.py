"""Build the Honeybee test model and translate it into a Radiance model folder.

The model: a 4 m x 6 m x 3 m shoebox office with two windows on its south wall (-y), one static
with a 0.6 m overhang, one in a dynamic aperture group with two states (clear and darker
glass), a 1 m sensor grid at 0.8 m and one view. Written as honeybee-radiance's own
`translate model-to-rad-folder` writes it (model_to_rad_folder), into ./model/.

Also writes ./octree_from_folder.txt: the oconv command line that
`honeybee-radiance octree from-folder model --dry-run` prints (the files, in order, that
Honeybee's recipes give rtrace), for the test that Solstice reads the same files.

Usage: .venv/bin/python tests/data/honeybee/make_model.py [OUT]   (honeybee-radiance installed)
OUT (default: this folder) receives model/ and octree_from_folder.txt; tests/honeybee.rs writes a
fresh copy there to check that the committed folder is what the installed Honeybee writes.
"""
import os
import shutil
import subprocess
import sys

# Honeybee writes a file's modifiers in the order of a Python set of names: fix the string hash
# so that every run writes the same bytes.
if os.environ.get('PYTHONHASHSEED') != '0':
    os.environ['PYTHONHASHSEED'] = '0'
    os.execv(sys.executable, [sys.executable] + sys.argv)

from honeybee.aperture import Aperture
from honeybee.model import Model
from honeybee.room import Room
from honeybee_radiance.dynamic import RadianceSubFaceState
from honeybee_radiance.modifier.material import Glass
from honeybee_radiance.view import View
from honeybee_radiance.writer import model_to_rad_folder
from ladybug_geometry.geometry3d import Face3D, Point3D

HERE = os.path.abspath(sys.argv[1]) if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))

room = Room.from_box('Office', 4, 6, 3, origin=Point3D(0, 0, 0))
south = [f for f in room.faces if abs(f.normal.y + 1) < 1e-6][0]

# Static window (west half of the wall) with an overhang: scene/shades.rad.
static = Aperture('StaticWindow', Face3D([Point3D(0.4, 0, 0.9), Point3D(1.8, 0, 0.9),
                                          Point3D(1.8, 0, 2.4), Point3D(0.4, 0, 2.4)]))
static.overhang(0.6, indoor=False)
south.add_aperture(static)

# Dynamic window (east half): aperture_group/, blacked out in Honeybee's static octree.
dynamic = Aperture('DynamicWindow', Face3D([Point3D(2.2, 0, 0.9), Point3D(3.6, 0, 0.9),
                                            Point3D(3.6, 0, 2.4), Point3D(2.2, 0, 2.4)]))
dynamic.properties.radiance.dynamic_group_identifier = 'EastPane'
dynamic.properties.radiance.states = [
    RadianceSubFaceState(Glass.from_single_transmittance('clear_glass_0.70', 0.70)),
    RadianceSubFaceState(Glass.from_single_transmittance('dark_glass_0.20', 0.20)),
]
south.add_aperture(dynamic)

grid = room.properties.radiance.generate_sensor_grid(1.0, offset=0.8)
model = Model('Shoebox', [room])
model.properties.radiance.add_sensor_grid(grid)
model.properties.radiance.add_view(
    View('Interior', (2, 5.5, 1.2), (0, -1, 0), (0, 0, 1), h_size=80, v_size=60))

out = os.path.join(HERE, 'model')
if os.path.isdir(out):
    shutil.rmtree(out)
tmp = os.path.join(HERE, '_translate')
model_to_rad_folder(model, tmp)
shutil.move(os.path.join(tmp, 'model'), out)
shutil.rmtree(tmp)

cli = os.path.join(os.path.dirname(sys.executable), 'honeybee-radiance')
dry = subprocess.run([cli, 'octree', 'from-folder', 'model', '--dry-run'], cwd=HERE,
                     capture_output=True, text=True, check=True).stdout
with open(os.path.join(HERE, 'octree_from_folder.txt'), 'w') as f:
    f.write(dry.strip() + '\n')
print(dry.strip())
