"""Shared by the annual benchmarks: repository paths, the unit sky dome, and RADIANCE 6.0a from the
project's .venv (pyradiance) or $SOLSTICE_RADIANCE put on PATH and RAYPATH."""
import os
import shutil
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OFFICE = os.path.join(ROOT, 'samples', 'office')
EPW = os.path.join(OFFICE, 'weather', 'USA_NC_Greensboro.723170_TMY3.epw')
# One unit glow for sky and ground: reinhart.cal's bin 0 collects every direction with Dz < 0.
SKYDOME = 'void glow skyglow\n0\n0\n4 1 1 1 0\n\nskyglow source skydome\n0\n0\n4 0 0 1 360\n'


def log(msg):
    print(msg, flush=True)


def setup_radiance(tools=('oconv', 'rcontrib', 'gendaymtx', 'dctimestep', 'rmtxop')):
    """Puts RADIANCE on PATH/RAYPATH; exits naming the first missing tool. Returns its directory."""
    p = os.environ.get('SOLSTICE_RADIANCE') or os.path.join(ROOT, '.venv', 'lib', 'python3.11',
                                                            'site-packages', 'pyradiance')
    os.environ['PATH'] = os.path.join(p, 'bin') + os.pathsep + os.environ.get('PATH', '')
    os.environ['RAYPATH'] = '.' + os.pathsep + os.path.join(p, 'lib')
    for tool in tools:
        if not shutil.which(tool):
            sys.exit(f'{tool} not found: set SOLSTICE_RADIANCE to the pyradiance package directory')
    return p
