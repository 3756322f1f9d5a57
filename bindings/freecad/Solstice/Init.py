# Solstice workbench, application side (runs in freecadcmd and the GUI alike).
# Nothing to register without the GUI: macros use `import SolsticeFC` (this folder is on
# sys.path once FreeCAD has loaded the Mod folder).
