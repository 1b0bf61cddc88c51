"""Build a pipeline in ParaView on a run's fields.xdmf, as a user would in the GUI, and
save it with ParaView's own "Save Catalyst State" code (version-2 script format).

Usage: pvpython export_state.py FIELDS_XDMF OUT_SCRIPT

The reader is named "fluid", the channel demvof publishes the grid on; the state has a
PNG extractor on a render view and a VTP extractor on the alpha = 0.5 contour, both
writing to the default extracts folder "datasets".
"""
import sys

from paraview.simple import *
from paraview import catalyst
from paraview.detail import catalyst_export

xdmf, out_script = sys.argv[1], sys.argv[2]
fluid = XDMFReader(registrationName="fluid", FileNames=[xdmf])
points = CellDatatoPointData(registrationName="points", Input=fluid)
surface = Contour(registrationName="surface", Input=points)
surface.ContourBy = ["POINTS", "alpha"]
surface.Isosurfaces = [0.5]
view = CreateView("RenderView")
view.ViewSize = [400, 300]
Show(surface, view)
png = CreateExtractor("PNG", view, registrationName="PNG1")
png.Writer.FileName = "user_view_{timestep:06d}.png"
png.Writer.ImageResolution = [400, 300]
vtp = CreateExtractor("VTP", surface, registrationName="VTP1")
vtp.Writer.FileName = "user_surface_{timestep:06d}.vtp"
options = catalyst.Options()
catalyst_export.save_catalyst_state(out_script, options)
print("saved", out_script)
