# Solstice workbench, GUI side: daylight autonomy and glare views computed by the Solstice
# library (see README.md). The commands are registered when the workbench is first activated,
# so that FreeCAD starts even where the `solstice` package is not installed.

import FreeCAD as App
import FreeCADGui as Gui


class SolsticeWorkbench(Gui.Workbench):
    MenuText = "Solstice"
    ToolTip = "Daylight autonomy and glare with the Solstice engine"

    def __init__(self):
        # FreeCAD runs this file without __file__ and with names defined here invisible to
        # methods: find this Mod folder's icons on sys.path (FreeCAD puts the folder there).
        import os
        import sys

        for folder in sys.path:
            icon = os.path.join(folder, "Resources", "icons", "Solstice.svg")
            if os.path.basename(os.path.normpath(folder)) == "Solstice" and os.path.isfile(icon):
                self.__class__.Icon = icon
                break

    def Initialize(self):
        try:
            from SolsticeFC import commands
        except ImportError as e:  # the solstice package is missing from FreeCAD's Python
            App.Console.PrintError(f"Solstice: {e}\n")
            return
        commands.register()
        translate = App.Qt.QT_TRANSLATE_NOOP if hasattr(App, "Qt") else (lambda _c, t: t)
        self.appendToolbar(translate("Workbench", "Solstice"), commands.COMMANDS)
        self.appendMenu(translate("Workbench", "&Solstice"), commands.COMMANDS)

    def Activated(self):
        pass

    def Deactivated(self):
        pass

    def GetClassName(self):
        return "Gui::PythonWorkbench"


Gui.addWorkbench(SolsticeWorkbench())
