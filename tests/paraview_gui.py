"""Run by ParaView's GUI under Xvfb (tests/test_paraview.py):
``xvfb-run -a paraview --script=paraview_gui.py``, with ``PVTEXMAP_GUI_OUT`` a folder.

Takes the one step docs/paraview.rst gives for the GUI (the plugin file run as
the startup script, which loads it), applies a filter of the *pvtexmap* menu to
a sphere, shows it in the GUI's render view, and writes OUT/gui.json: the
plugin's proxies registered for the menu, the filter's output, the screenshot.
Then it ends the GUI (``paraview --script`` keeps it open otherwise).
"""

import json
import os
import runpy
import traceback
from pathlib import Path

out = Path(os.environ["PVTEXMAP_GUI_OUT"])
result = {}
try:
    import pvtexmap
    from paraview import servermanager
    from paraview.simple import Render, SaveScreenshot, Show, Sphere

    plugin = Path(pvtexmap.__file__).parent / "paraview_plugin.py"
    loaded = runpy.run_path(str(plugin), run_name="__main__")  # what --script=plugin does
    definitions = servermanager.ProxyManager().GetProxyDefinitionManager()
    result["menu"] = sorted(
        name for name in ("pvtexmapTextureMapToSphere", "pvtexmapBakeNormalMap",
                          "pvtexmapTextureMapToCamera")
        if definitions.HasDefinition("filters", name))
    mapped = loaded["pvtexmapTextureMapToSphere"](Input=Sphere(ThetaResolution=16,
                                                               PhiResolution=12))
    mapped.UpdatePipeline()
    data = servermanager.Fetch(mapped)
    result["points"] = data.GetNumberOfPoints()
    result["tcoords"] = data.GetPointData().GetTCoords().GetName()
    Show(mapped)
    Render()
    SaveScreenshot(str(out / "gui.png"), ImageResolution=[200, 150])
    result["screenshot"] = (out / "gui.png").stat().st_size
except Exception:  # noqa: BLE001 (reported to the test, which fails on it)
    result["error"] = traceback.format_exc()
(out / "gui.json").write_text(json.dumps(result))
os._exit(0)  # the GUI's event loop would keep running after the script
