# Shared pieces of demvof's built-in Catalyst pipelines (not a pipeline itself): the
# run's settings, the channel producers, a styled render view, the vessel, impeller
# and particles, the time label and VTK extracts. The adaptor passes its settings in
# the environment variable DEMVOF_CATALYST (JSON); outside a run, defaults apply.
import json
import math
import os

import paraview
from paraview.simple import *

# the pipelines place their own cameras: no automatic reset at the first render
paraview.simple._DisableFirstRenderCameraReset()

SETTINGS = {"image_width": 1024, "image_height": 576, "extract_interval": 0.0, "interval": 0.1, "live_url": "",
            "case": "demvof", "out_dir": "."}
SETTINGS.update(json.loads(os.environ.get("DEMVOF_CATALYST", "{}")))
SIZE = [int(SETTINGS["image_width"]), int(SETTINGS["image_height"])]
IMAGE_DIR = os.path.join(SETTINGS["out_dir"], "images")
EXTRACT_DIR = os.path.join(SETTINGS["out_dir"], "extracts")

# initial height bands of the particles (DEM insertion): bottom, middle, top
BAND_COLOURS = [0, 0.0, 0.0, 0.85,  # blue
                1, 0.95, 0.75, 0.0,  # yellow
                2, 0.85, 0.1, 0.1]   # red


def producer(name):
    """The channel `name` of the run (fluid, particles, vessel, impeller, history)."""
    return TrivialProducer(registrationName=name)


def render_view():
    v = CreateView("RenderView")
    v.ViewSize = SIZE
    v.Background = [1.0, 1.0, 1.0]
    try:
        v.UseColorPaletteForBackground = 0
    except AttributeError:
        pass
    v.OrientationAxesVisibility = 1
    # Mesa's software rasteriser: depth peeling doubles a frame with two translucent
    # surfaces (measured 0.26 -> 0.14 s at 1280 x 720); sorted blending looks the same here
    v.DepthPeeling = 0
    return v


def show_solid(view, source, colour, opacity=1.0):
    """`source` drawn in one colour, no colour map."""
    d = Show(source, view)
    d.ColorArrayName = ["POINTS", ""]
    d.DiffuseColor = d.AmbientColor = colour
    d.Opacity = opacity
    return d


def show_coloured(view, source, array, preset, title):
    """`source` coloured by a point array (name, or (name, "Magnitude")) with a titled
    colour bar; returns the display, the colour map and the bar."""
    d = Show(source, view)
    name = array if isinstance(array, str) else array[0]
    ColorBy(d, ("POINTS",) + ((array,) if isinstance(array, str) else tuple(array)))
    lut = GetColorTransferFunction(name)
    lut.ApplyPreset(preset, True)
    d.SetScalarBarVisibility(view, True)
    bar = GetScalarBar(lut, view)
    bar.Title = title
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = [0.1, 0.1, 0.1]
    return d, lut, bar


def show_vessel(view, vessel, impeller):
    show_solid(view, vessel, [0.7, 0.7, 0.75], opacity=0.2)
    show_solid(view, impeller, [0.35, 0.35, 0.4])


def show_outline(view, fluid):
    """The domain's edges, for scale."""
    show_solid(view, Outline(registrationName="domain_outline_%d" % id(view), Input=fluid), [0.3, 0.3, 0.3])


def show_particles(view, particles):
    """Particles as shaded spheres of their own diameter, coloured by initial band: Point
    Gaussian sprites with the sphere shader, one point per particle (a glyph mesh of 9600
    spheres costs seconds a frame in software rendering; these cost milliseconds)."""
    d = Show(particles, view)
    d.SetRepresentationType("Point Gaussian")
    d.ShaderPreset = "Sphere"
    d.ScaleByArray = 1
    d.SetScaleArray = ["POINTS", "diameter"]
    d.UseScaleFunction = 0
    d.GaussianRadius = 0.5  # radius = 0.5 x diameter
    ColorBy(d, ("POINTS", "band"))
    lut = GetColorTransferFunction("band")
    lut.InterpretValuesAsCategories = 1
    lut.Annotations = ["0", "bottom", "1", "middle", "2", "top"]
    lut.IndexedColors = [c for i in range(3) for c in BAND_COLOURS[4 * i + 1:4 * i + 4]]
    d.SetScalarBarVisibility(view, False)
    return d


def time_label(view):
    t = Text(registrationName="time_label")
    d = Show(t, view)
    d.WindowLocation = "Upper Left Corner"
    d.FontSize = 22
    d.Color = [0.1, 0.1, 0.1]
    return t


def set_time_label(label, info):
    label.Text = "%s   t = %.3f s   step %d" % (SETTINGS["case"], info.time, info.timestep)


def place_camera(view, b, direction, up, distance=2.6, parallel=False):
    """Look at the box b (xmin, xmax, ymin, ymax, zmin, zmax) from `direction` (towards the
    camera), `distance` times its largest side away."""
    c = [0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5])]
    span = max(b[1] - b[0], b[3] - b[2], b[5] - b[4])
    n = math.sqrt(sum(x * x for x in direction))
    view.CameraFocalPoint = c
    view.CameraPosition = [c[i] + distance * span * direction[i] / n for i in range(3)]
    view.CameraViewUp = up
    view.CameraViewAngle = 30.0
    view.CameraParallelProjection = 1 if parallel else 0
    return c, span


def field_value(source, name, default):
    """A diagnostic the adaptor attached to the fluid grid as field data."""
    from paraview import servermanager
    a = source.FieldData.GetArray(name)
    return a.GetRange()[0] if a is not None else default


def union_bounds(sources, fallback):
    """Bounds of everything the sources hold (empty ones skipped), else `fallback`'s."""
    lo, hi = [float("inf")] * 3, [-float("inf")] * 3
    for src in sources:
        src.UpdatePipeline()
        info = src.GetDataInformation()
        if info.GetNumberOfPoints() == 0:
            continue
        b = info.GetBounds()
        for d in range(3):
            lo[d], hi[d] = min(lo[d], b[2 * d]), max(hi[d], b[2 * d + 1])
    if lo[0] > hi[0]:
        return bounds(fallback)
    return [lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]]


def place_flat_camera(view, b, direction, up, width_axis, height_axis):
    """A parallel projection from `direction` that fits the box's extent along
    width_axis and height_axis (0 x, 1 y, 2 z) into the image, with a 10 % margin."""
    place_camera(view, b, direction, up, parallel=True)
    w = b[2 * width_axis + 1] - b[2 * width_axis]
    h = b[2 * height_axis + 1] - b[2 * height_axis]
    view.CameraParallelScale = 0.55 * max(h, w * SIZE[1] / float(SIZE[0]))


def cell_size(fluid):
    """The grid spacing of the fluid channel (cubic cells)."""
    b = bounds(fluid)
    return (b[1] - b[0]) / max(1, fluid.GetDataInformation().GetExtent()[1])


def bounds(source):
    source.UpdatePipeline()
    return source.GetDataInformation().GetBounds()


def extract_due(info):
    """True at the executions that fall on the extract interval."""
    every = float(SETTINGS["extract_interval"])
    if every <= 0.0:
        return False
    n = round(info.time / every)
    return abs(info.time - n * every) <= 0.5 * float(SETTINGS["interval"]) * (1 - 1e-9)


def save_extract(name, source, info, ext):
    os.makedirs(EXTRACT_DIR, exist_ok=True)
    SaveData(os.path.join(EXTRACT_DIR, "%s_%06d.%s" % (name, info.timestep, ext)), proxy=source)


def png_extractor(view, name):
    e = CreateExtractor("PNG", view, registrationName=name)
    e.Trigger = "TimeStep"
    e.Writer.FileName = name + "_{timestep:06d}.png"
    e.Writer.ImageResolution = SIZE
    e.Writer.Format.CompressionLevel = "1"  # fast deflate: the images are flat-shaded, they barely grow
    return e


def options():
    from paraview import catalyst
    o = catalyst.Options()
    o.GlobalTrigger = "TimeStep"
    o.ExtractsOutputDirectory = IMAGE_DIR
    return o
