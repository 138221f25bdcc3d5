# bdemView.py: a BallastDEM case in ParaView, the way paraFoam opens an OpenFOAM case.
#   BDEM_CASE=DIR paraview --script=bdemView.py   the case in the GUI (bdemView -case DIR does this)
#   pvpython bdemView.py --case DIR [--stage NAME] [--colour cluster|displacement|force]
#   pvpython bdemView.py --case DIR --png OUT [--size 1600x1000]     the pictures, offscreen, then exit
# Every stage of the case is loaded as its own group of sources (spheres as spheres at their true radius,
# the sleeper and walls as surfaces, bonds and contacts as lines coloured by force, broken bonds as points
# coloured by mode, voids and the breakage zone as translucent surfaces); the chosen stage (default: the
# last one with a state) is shown and the others are a click on their eye away. The runCyclic snapshots
# come as one time series (snapshots.pvd) for the animation toolbar.
# With -png it writes what the GUI would show (view.png, with -stage and -colour) and the pictures of the
# study in the form of the reference study's figures: model.png (Fig. 3), voids.png (Fig. 6, seen from
# below), breaks.png (Fig. 10) and contactForces.png (the force network under the sleeper); and one line
# per stage that it opened ("STAGE name spheres N ...").
import builtins
import math
import os
import sys

from paraview.simple import (AppendAttributes, Calculator, Clip, ColorBy, CreateView, Glyph,
                             GetActiveViewOrCreate, GetColorTransferFunction, GetScalarBar, Hide,
                             PVDReader, Render, SaveScreenshot, Show, Text, Threshold, XMLPolyDataReader)
from paraview import servermanager

TOOLS = ["generateGradation", "packBed", "placeSleeper", "voidSleeper", "runCyclic", "pushLateral"]
COLOURS = ["cluster", "displacement", "force"]


def parse(argv):
    options = {"case": os.environ.get("BDEM_CASE", os.getcwd()),
               "stage": os.environ.get("BDEM_STAGE") or None,
               "colour": os.environ.get("BDEM_COLOUR", "cluster"), "png": None, "size": "1600x1000"}
    k = 0
    while k < len(argv):
        # pvpython takes -case for one of its own long options and passes it on as --case
        key = argv[k].lstrip("-")
        if key not in options or k + 1 >= len(argv):
            sys.exit("bdemView: unknown option or missing value: %s (options: -case DIR, -stage NAME, "
                     "-colour %s, -png OUT, -size WxH)" % (argv[k], "|".join(COLOURS)))
        options[key] = argv[k + 1]
        k += 2
    if options["colour"] not in COLOURS:
        sys.exit("bdemView: -colour %s: not one of %s" % (options["colour"], ", ".join(COLOURS)))
    try:
        options["size"] = [int(v) for v in options["size"].split("x")]
    except ValueError:
        sys.exit("bdemView: -size %s: expected WIDTHxHEIGHT" % options["size"])
    return options


def stageFolders(case):
    folders = [(t, os.path.join(case, "stages", t)) for t in TOOLS]
    found = [(t, f) for t, f in folders if os.path.isfile(os.path.join(f, "spheres.vtp"))]
    if not found:
        sys.exit("bdemView: %s has no stage with a state (stages/<tool>/spheres.vtp); run the tools first" % case)
    return found


def polyData(path, name):
    if not os.path.isfile(path):
        return None
    reader = XMLPolyDataReader(registrationName=name, FileName=[path])
    reader.UpdatePipeline()
    return reader


def points(source):
    return source.GetDataInformation().GetNumberOfPoints()


def cells(source):
    return source.GetDataInformation().GetNumberOfCells()


# A sphere glyph of radius 0.5 scaled by twice the radius array is the sphere itself.
def asSpheres(source, name, radius=None):
    glyph = Glyph(registrationName=name, Input=source, GlyphType="Sphere")
    glyph.GlyphMode = "All Points"
    glyph.GlyphType.ThetaResolution = 16
    glyph.GlyphType.PhiResolution = 12
    if radius is None:
        glyph.ScaleArray = ["POINTS", "radius"]
        glyph.ScaleFactor = 2.0
    else:
        glyph.ScaleArray = ["POINTS", "No scale array"]
        glyph.ScaleFactor = 2.0 * radius
    return glyph


# The displacement since the stage began: against the stage before it, where the spheres are the same
# ones (runCyclic, pushLateral); placeSleeper adds spheres and voidSleeper removes some, so there it is
# not defined and the spheres are coloured by cluster instead.
def withDisplacement(spheres, before, name):
    if before is None or points(before) != points(spheres):
        return None
    # built-in filters only: a Programmable Filter runs its script in pvpython's main namespace, over
    # this script's own names
    start = Calculator(registrationName=name + " start", Input=before)
    start.ResultArrayName = "startPosition"
    start.Function = "coords"
    both = AppendAttributes(registrationName=name + " both", Input=[spheres, start])
    moved = Calculator(registrationName=name, Input=both)
    moved.ResultArrayName = "displacement"
    moved.Function = "coords - startPosition"
    magnitude = Calculator(registrationName=name + " magnitude", Input=moved)
    magnitude.ResultArrayName = "displacementMagnitude"
    magnitude.Function = "mag(displacement)"
    magnitude.UpdatePipeline()
    return magnitude


def loadStage(tool, folder, before):
    stage = {"tool": tool, "folder": folder}
    stage["spheresRaw"] = polyData(os.path.join(folder, "spheres.vtp"), tool + "/spheres.vtp")
    stage["moved"] = withDisplacement(stage["spheresRaw"], before, tool + "/displacement")
    shown = stage["moved"] if stage["moved"] is not None else stage["spheresRaw"]
    stage["spheres"] = asSpheres(shown, tool + "/spheres")
    for part in ["bonds", "contacts", "walls", "sleeper", "voids", "zone", "breaks"]:
        stage[part] = polyData(os.path.join(folder, part + ".vtp"), "%s/%s.vtp" % (tool, part))
    if stage["contacts"] is not None:
        touching = Threshold(registrationName=tool + "/touching contacts", Input=stage["contacts"])
        touching.Scalars = ["CELLS", "touching"]
        touching.LowerThreshold = 0.5
        touching.UpperThreshold = 1.5
        stage["touching"] = touching
        # bond -1: a contact between two particles (or a particle and the sleeper), not inside a cluster
        between = Threshold(registrationName=tool + "/contacts between particles", Input=touching)
        between.Scalars = ["CELLS", "bond"]
        between.LowerThreshold = -1.5
        between.UpperThreshold = -0.5
        stage["between"] = between
    return stage


def loadCase(case):
    stages, before = [], None
    for tool, folder in stageFolders(case):
        stage = loadStage(tool, folder, before)
        stages.append(stage)
        before = stage["spheresRaw"]
        print("STAGE %s spheres %d bonds %d contacts %d walls %d" % (
            tool, points(stage["spheresRaw"]), *[cells(stage[p]) if stage[p] is not None else 0
                                                 for p in ("bonds", "contacts", "walls")]))
    breaks = polyData(os.path.join(case, "stages", "analyseBreakage", "breaks.vtp"), "analyseBreakage/breaks.vtp")
    series = os.path.join(case, "stages", "runCyclic", "snapshots.pvd")
    snapshots = None
    if os.path.isfile(series):
        snapshots = PVDReader(registrationName="runCyclic/snapshots.pvd", FileName=series)
        snapshots.UpdatePipeline()
        print("SERIES runCyclic/snapshots.pvd times %d" % len(snapshots.TimestepValues or []))
    return stages, breaks, snapshots


def meanRadius(stage):
    low, high = stage["spheresRaw"].PointData["radius"].GetRange()
    return 0.5 * (low + high)


def colourSpheres(display, stage, colour, view):
    if colour == "displacement" and stage["moved"] is not None:
        ColorBy(display, ("POINTS", "displacementMagnitude"))
    elif colour == "force":
        ColorBy(display, ("POINTS", "force", "Magnitude"))
    else:
        # group: the particle a sphere belongs to (-1: the sleeper's spheres)
        ColorBy(display, ("POINTS", "group"))
        GetColorTransferFunction("group").ApplyPreset("Rainbow Uniform", True)
    display.RescaleTransferFunctionToDataRange(True, False)
    if colour == "displacement" and stage["moved"] is not None:
        scalarBar(display, view, "displacementMagnitude", "displacement in the stage [m]")
    elif colour == "force":
        scalarBar(display, view, "force", "force on the sphere [N]")


def scalarBar(display, view, array, title):
    display.SetScalarBarVisibility(view, True)
    bar = GetScalarBar(GetColorTransferFunction(array), view)
    bar.Title = title
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = [0, 0, 0]
    bar.TitleFontSize = bar.LabelFontSize = 14


def showSurface(source, view, colour, opacity=1.0):
    if source is None:
        return None
    display = Show(source, view)
    display.ColorArrayName = ["POINTS", ""]
    display.AmbientColor = display.DiffuseColor = colour
    display.Opacity = opacity
    return display


# The walls are planes far larger than the bed: shown where the bed is
def wallsAroundBed(stage):
    if stage["walls"] is None:
        return None
    bounds = bedBounds(stage)
    margin = [0.05 * (bounds[2 * k + 1] - bounds[2 * k]) + 1e-9 for k in range(3)]
    inside = Clip(registrationName=stage["tool"] + "/walls around the bed", Input=stage["walls"])
    inside.ClipType = "Box"
    inside.ClipType.Position = [bounds[2 * k] - margin[k] for k in range(3)]
    inside.ClipType.Length = [bounds[2 * k + 1] - bounds[2 * k] + 2 * margin[k] for k in range(3)]
    inside.Exact = 1
    inside.Invert = 1
    return inside


def showStage(stage, view, colour):
    spheres = Show(stage["spheres"], view)
    colourSpheres(spheres, stage, colour, view)
    showSurface(stage["sleeper"], view, [0.75, 0.75, 0.72])
    showSurface(wallsAroundBed(stage), view, [0.6, 0.6, 0.6], 0.25)
    showSurface(stage["voids"], view, [0.9, 0.2, 0.1], 0.5)
    showSurface(stage["zone"], view, [0.2, 0.5, 0.9], 0.2)
    # ready to be shown by a click on their eye: coloured by their force
    for lines in ("bonds", "touching"):
        if stage.get(lines) is not None:
            ColorBy(Show(stage[lines], view), ("CELLS", "forceMagnitude"))
            Hide(stage[lines], view)


def lastLoadedStage(stages, wanted):
    if wanted is not None:
        for stage in stages:
            if stage["tool"] == wanted:
                return stage
        sys.exit("bdemView: -stage %s: the case has no such stage with a state (it has: %s)"
                 % (wanted, ", ".join(s["tool"] for s in stages)))
    return stages[-1]


def bedBounds(stage):
    return stage["spheresRaw"].GetDataInformation().GetBounds()


# Looking at the bed's box along DIRECTION (from the camera to the box) from where the box just fills the
# view: ParaView's own reset would frame the walls too, which are planes far larger than the bed.
def placeCamera(view, bounds, direction, up=(0, 0, 1)):
    centre = [0.5 * (bounds[2 * k] + bounds[2 * k + 1]) for k in range(3)]
    # builtins': this script shares pvpython's main namespace with what ParaView runs there (a Programmable
    # Filter's numpy imports once replaced max())
    diagonal = math.sqrt(builtins.sum((bounds[2 * k + 1] - bounds[2 * k]) ** 2 for k in range(3)))
    length = math.sqrt(builtins.sum(d * d for d in direction))
    distance = 0.45 * diagonal / math.tan(math.radians(0.5 * view.CameraViewAngle))
    view.CameraFocalPoint = centre
    view.CameraPosition = [centre[k] - distance * direction[k] / length for k in range(3)]
    view.CameraViewUp = list(up)
    view.CameraParallelProjection = 0


def newView(size):
    view = CreateView("RenderView")
    view.ViewSize = size
    view.OrientationAxesVisibility = 1
    view.Background = [1, 1, 1]
    try:
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass
    return view


def caption(view, text):
    label = Text(Text=text)
    display = Show(label, view)
    display.Color = [0, 0, 0]
    display.FontSize = 14
    display.WindowLocation = "Upper Left Corner"


def save(view, out, name, size):
    Render(view)
    path = os.path.join(out, name)
    SaveScreenshot(path, view, ImageResolution=size)
    print("PICTURE %s" % path)


def stageNamed(stages, *tools):
    for tool in tools:
        for stage in stages:
            if stage["tool"] == tool:
                return stage
    return None


# runCyclic's stage holds the sleeper as its spheres only: its surface is the last stage's that has one
def sleeperOf(stages, stage):
    if stage["sleeper"] is not None:
        return stage["sleeper"]
    earlier = [s for s in stages[:stages.index(stage)] if s["sleeper"] is not None]
    return earlier[-1]["sleeper"] if earlier else None


# Fig. 3: the model, the bed coloured by particle with the sleeper on it
def modelPicture(stages, out, size):
    stage = stageNamed(stages, "voidSleeper", "placeSleeper") or stages[-1]
    view = newView(size)
    showStage(stage, view, "cluster")
    placeCamera(view, bedBounds(stage), (-0.45, 1.0, -0.55))
    caption(view, "%s: %d spheres, coloured by particle" % (stage["tool"], points(stage["spheresRaw"])))
    save(view, out, "model.png", size)


# Fig. 6: the sleeper's base seen from below, the voids in red over the ballast that still supports it
def voidsPicture(stages, out, size):
    stage = stageNamed(stages, "voidSleeper")
    if stage is None or stage["sleeper"] is None:
        return
    view = newView(size)
    base = stage["sleeper"].GetDataInformation().GetBounds()[4]
    under = Clip(registrationName="voidSleeper/spheres under the sleeper", Input=stage["spheres"])
    under.ClipType = "Plane"
    under.ClipType.Origin = [0, 0, base - 4.0 * meanRadius(stage)]
    under.ClipType.Normal = [0, 0, 1]
    under.Invert = 0
    spheres = Show(under, view)
    colourSpheres(spheres, stage, "cluster", view)
    spheres.Opacity = 0.35
    showSurface(stage["sleeper"], view, [0.75, 0.75, 0.72])
    showSurface(stage["voids"], view, [0.9, 0.1, 0.1], 0.8)
    placeCamera(view, stage["sleeper"].GetDataInformation().GetBounds(), (0.0, 0.15, 1.0), (0, 1, 0))
    if stage["voids"] is not None:
        low, high = stage["voids"].CellData["region"].GetRange()
        voids = "%d void regions" % (int(high) - int(low) + 1)
    else:
        voids = "no voids: fully supported"
    caption(view, "voidSleeper: the sleeper from below, voids in red (%s)" % voids)
    save(view, out, "voids.png", size)


# Fig. 10: where the bonds broke, by mode (tension red, shear blue), in the faint bed
def breaksPicture(stages, breaks, out, size):
    stage = stageNamed(stages, "runCyclic", "pushLateral") or stages[-1]
    view = newView(size)
    bed = Show(stage["spheres"], view)
    bed.ColorArrayName = ["POINTS", ""]
    bed.DiffuseColor = bed.AmbientColor = [0.7, 0.7, 0.7]
    bed.Opacity = 0.12
    showSurface(sleeperOf(stages, stage), view, [0.75, 0.75, 0.72], 0.5)
    count = points(breaks) if breaks is not None else 0
    if count:
        marks = Show(asSpheres(breaks, "analyseBreakage/broken bonds", 0.6 * meanRadius(stage)), view)
        ColorBy(marks, ("POINTS", "mode"))
        modes = GetColorTransferFunction("mode")
        modes.InterpretValuesAsCategories = 1
        modes.Annotations = ["1", "tension", "2", "shear"]
        modes.IndexedColors = [0.85, 0.1, 0.1, 0.1, 0.3, 0.9]
        scalarBar(marks, view, "mode", "broken bond")
    placeCamera(view, bedBounds(stage), (0.0, 1.0, -0.25))
    caption(view, "broken bonds by mode: %d (analyseBreakage)" % count if breaks is not None
            else "no analyseBreakage stage: run analyseBreakage for the broken bonds")
    save(view, out, "breaks.png", size)


# The contact-force network under the sleeper: the contacts between particles carrying more than their mean,
# coloured by force, in a front view of the bed from one sleeper length either side of it
def contactPicture(stages, out, size):
    stage = stageNamed(stages, "runCyclic", "voidSleeper", "placeSleeper") or stages[-1]
    sleeper = sleeperOf(stages, stage)
    if stage.get("between") is None or sleeper is None:
        return
    mean = meanOf(stage["between"], "forceMagnitude")
    strong = Threshold(registrationName=stage["tool"] + "/contacts above the mean force", Input=stage["between"])
    strong.Scalars = ["CELLS", "forceMagnitude"]
    strong.LowerThreshold = mean
    strong.UpperThreshold = 1e300
    view = newView(size)
    lines = Show(strong, view)
    ColorBy(lines, ("CELLS", "forceMagnitude"))
    GetColorTransferFunction("forceMagnitude").ApplyPreset("Cool to Warm", True)
    lines.RescaleTransferFunctionToDataRange(True, False)
    lines.LineWidth = 3.0
    scalarBar(lines, view, "forceMagnitude", "contact force [N]")
    showSurface(sleeper, view, [0.75, 0.75, 0.72], 0.35)
    bed, base = bedBounds(stage), sleeper.GetDataInformation().GetBounds()
    length = base[1] - base[0]
    frame = [builtins.max(bed[0], base[0] - length), builtins.min(bed[1], base[1] + length), bed[2], bed[3],
             bed[4], base[5]]
    placeCamera(view, frame, (0.0, 1.0, -0.1))
    caption(view, "%s: contact forces between particles above their mean (%.3g N): %d of %d contacts"
            % (stage["tool"], mean, cells(strong), cells(stage["between"])))
    save(view, out, "contactForces.png", size)


def meanOf(source, array):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    data = servermanager.Fetch(source)
    found = data.GetCellData().GetArray(array) if data.GetNumberOfCells() else None
    return float(vtk_to_numpy(found).mean()) if found is not None else 0.0


# What the GUI shows: the chosen stage (default the last), coloured as asked
def showChosen(stages, options, view):
    stage = lastLoadedStage(stages, options["stage"])
    showStage(stage, view, options["colour"])
    placeCamera(view, bedBounds(stage), (-0.45, 1.0, -0.55))
    colour = options["colour"]
    if colour == "displacement" and stage["moved"] is None:
        colour = "particle (no displacement: the stage does not keep its input's spheres)"
    # what the view is really coloured by, so that a script (and the test) sees a fallback
    print("COLOUR %s %s" % (stage["tool"], colour.split(" ")[0]))
    caption(view, "%s: %d spheres, coloured by %s" % (stage["tool"], points(stage["spheresRaw"]), colour))
    Render(view)


def main():
    # in the GUI (paraview --script) the case comes from $BDEM_CASE (and $BDEM_STAGE, $BDEM_COLOUR), and
    # sys.argv holds ParaView's own command line, not ours
    gui = "BDEM_CASE" in os.environ
    options = parse([] if gui else sys.argv[1:])
    case = os.path.abspath(options["case"])
    # before the loading, which takes a while on a large case
    if options["stage"] is not None and options["stage"] not in [t for t, _ in stageFolders(case)]:
        sys.exit("bdemView: -stage %s: the case has no such stage with a state (it has: %s)"
                 % (options["stage"], ", ".join(t for t, _ in stageFolders(case))))
    stages, breaks, _ = loadCase(case)
    if not options["png"]:
        showChosen(stages, options, GetActiveViewOrCreate("RenderView"))
        return
    out = os.path.abspath(options["png"])
    os.makedirs(out, exist_ok=True)
    view = newView(options["size"])
    showChosen(stages, options, view)
    save(view, out, "view.png", options["size"])
    modelPicture(stages, out, options["size"])
    voidsPicture(stages, out, options["size"])
    breaksPicture(stages, breaks, out, options["size"])
    contactPicture(stages, out, options["size"])


main()
