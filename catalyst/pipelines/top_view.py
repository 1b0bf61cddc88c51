# script-version: 2.0
# The free surface seen from above, coloured by its height, with the vessel and
# impeller under it: the vortex of the paper's Fig 13.
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import demvof_pipeline as dp
from paraview.simple import *

fluid = dp.producer("fluid")
vessel = dp.producer("vessel")
impeller = dp.producer("impeller")

surface = Contour(registrationName="top_surface", Input=fluid)
surface.ContourBy = ["POINTS", "alpha"]  # the adaptor sends alpha at the points too
surface.Isosurfaces = [0.5]
surface.ComputeScalars = 0
height = Calculator(registrationName="surface_height", Input=surface)
height.ResultArrayName = "height"
height.Function = "coordsZ"

view = dp.render_view()
_, lut, bar = dp.show_coloured(view, height, "height", "Viridis (matplotlib)", "surface height z (m)")
bar.RangeLabelFormat = "%-#6.4g"
dp.show_vessel(view, vessel, impeller)
dp.show_outline(view, fluid)
label = dp.time_label(view)
dp.png_extractor(view, "top_view")
_placed = False


def catalyst_execute(info):
    global _placed
    dp.set_time_label(label, info)
    b = dp.bounds(fluid)
    if not _placed:
        dp.place_flat_camera(view, b, [0.0, 0.0, 1.0], [0.0, 1.0, 0.0], 0, 1)
        _placed = True
    # colour the top of the liquid: from the vortex bottom (or four cells below the
    # highest point) to the highest point; the walls below keep the lowest colour
    height.UpdatePipeline()
    if height.GetDataInformation().GetNumberOfPoints() > 0:
        top = height.PointData["height"].GetRange()[1]
        h = dp.cell_size(fluid)
        depth = dp.field_value(fluid, "vortex_depth", dp.field_value(fluid, "surface_height_range", 0.0))
        lut.RescaleTransferFunction(top - max(1.2 * depth, 4.0 * h), top)
    if dp.extract_due(info):
        dp.save_extract("top_view", height, info, "vtp")


options = dp.options()
