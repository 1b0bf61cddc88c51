# script-version: 2.0
# Free surface (alpha = 0.5) with the particles as spheres coloured by their initial
# height band (bottom blue, middle yellow, top red) and the vessel seen through: the
# view of the paper's Figs 5, 9 and 12.
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import demvof_pipeline as dp
from paraview.simple import *

fluid = dp.producer("fluid")
particles = dp.producer("particles")
vessel = dp.producer("vessel")
impeller = dp.producer("impeller")

surface = Contour(registrationName="free_surface", Input=fluid)
surface.ContourBy = ["POINTS", "alpha"]  # the adaptor sends alpha at the points too
surface.Isosurfaces = [0.5]
surface.ComputeScalars = 0

view = dp.render_view()
dp.show_solid(view, surface, [0.45, 0.7, 0.95], opacity=0.55)
dp.show_vessel(view, vessel, impeller)
dp.show_outline(view, fluid)
dp.show_particles(view, particles)
label = dp.time_label(view)
dp.png_extractor(view, "free_surface")
_camera_set = False


def catalyst_execute(info):
    global _camera_set
    dp.set_time_label(label, info)
    if not _camera_set:
        # oblique view from the front, a little above, framing what there is to see at
        # the start: the liquid down to the bottom of the domain, the particles, the vessel
        box = dp.union_bounds([surface, particles, vessel], fluid)
        box[4] = dp.bounds(fluid)[4]
        dp.place_camera(view, box, [0.55, -0.75, 0.45], [0.0, 0.0, 1.0], distance=2.6)
        _camera_set = True
    if dp.extract_due(info):
        dp.save_extract("free_surface", surface, info, "vtp")
        dp.save_extract("particles", particles, info, "vtp")


options = dp.options()
