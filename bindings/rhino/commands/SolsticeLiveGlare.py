"""SolsticeLiveGlare — a Rhino 8 command script (Python 3): starts live glare in the active
viewport (a false-colour fisheye picture and DGP/Ev, refining in the background and following
every edit of the document), or stops it when it runs. Make it a command with an alias:
SolsticeLiveGlare → ! _-ScriptEditor _Run "<path>/SolsticeLiveGlare.py"  (see the README)."""
# r: numpy
import Rhino
import scriptcontext as sc

from solstice_rhino import rhino_doc

running = rhino_doc.toggle(sc.doc)
Rhino.RhinoApp.WriteLine("Solstice live glare " + ("on" if running else "off"))
