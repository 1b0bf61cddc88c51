# script-version: 2.0
# Vertical mid-plane (normal y, through the domain centre): velocity magnitude with the
# in-plane velocity as arrows and the free surface as a black line, seen face-on: the
# view of the paper's Fig 10.
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import demvof_pipeline as dp
from paraview.simple import *

fluid = dp.producer("fluid")

# only the two cell layers around the mid-plane are converted and cut (cheap on any grid)
slab = ExtractSubset(registrationName="mid_slab", Input=fluid)
point_data = CellDatatoPointData(registrationName="ms_point_data", Input=slab)
point_data.ProcessAllArrays = 0
point_data.CellDataArraytoprocess = ["velocity"]
point_data.PassCellData = 0
plane = Slice(registrationName="mid_plane", Input=point_data)
plane.SliceType = "Plane"
plane.SliceType.Normal = [0.0, 1.0, 0.0]
plane.Triangulatetheslice = 0
# the velocity in the plane (x and z components) for the arrows
in_plane = Calculator(registrationName="in_plane_velocity", Input=plane)
in_plane.ResultArrayName = "in_plane_velocity"
in_plane.Function = "velocity_X*iHat + velocity_Z*kHat"
arrows = Glyph(registrationName="velocity_arrows", Input=in_plane, GlyphType="Arrow")
arrows.OrientationArray = ["POINTS", "in_plane_velocity"]
arrows.ScaleArray = ["POINTS", "in_plane_velocity"]
arrows.GlyphMode = "Every Nth Point"
arrows.Stride = 3
surface_line = Contour(registrationName="mid_plane_surface", Input=plane)
surface_line.ContourBy = ["POINTS", "alpha"]
surface_line.Isosurfaces = [0.5]

view = dp.render_view()
view.OrientationAxesVisibility = 0
_, lut, _ = dp.show_coloured(view, plane, ("velocity", "Magnitude"), "Rainbow Uniform", "|u| (m/s)")
dp.show_solid(view, arrows, [0.1, 0.1, 0.1])
dp.show_solid(view, surface_line, [0.0, 0.0, 0.0]).LineWidth = 2.5
label = dp.time_label(view)
dp.png_extractor(view, "mid_slice")
_placed = False


def catalyst_execute(info):
    global _placed
    dp.set_time_label(label, info)
    b = dp.bounds(fluid)
    if not _placed:
        e = fluid.GetDataInformation().GetExtent()
        mid = (e[2] + e[3]) // 2
        slab.VOI = [e[0], e[1], max(e[2], mid - 1), min(e[3], mid + 1), e[4], e[5]]
        plane.SliceType.Origin = [0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5])]
        dp.place_flat_camera(view, b, [0.0, -1.0, 0.0], [0.0, 0.0, 1.0], 0, 2)
        _placed = True
    # arrows: the fastest as long as four cells
    in_plane.UpdatePipeline()
    r = in_plane.PointData["in_plane_velocity"].GetRange(-1)
    h = dp.cell_size(fluid)
    arrows.ScaleFactor = 4.0 * h / r[1] if r[1] > 0 else 1.0
    lut.RescaleTransferFunction(0.0, max(r[1], 1e-12))
    if dp.extract_due(info):
        dp.save_extract("mid_slice", plane, info, "vtp")


options = dp.options()
