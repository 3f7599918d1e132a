"""The ParaView scene of `burden render` (docs/render.md). Runs under pvbatch (Debian's
python3-paraview), not plain python3: `pvbatch scene.py PLAN.json`, the plan written by
scripts/burden_render.py. Saves the stills, the animation frames and the state file."""
import json
import sys

from paraview import simple as pv

WALL_STYLE = {  # colour and opacity: the walls are glass, so the charge inside shows
    "chute": ([0.55, 0.55, 0.6], 0.45), "feeder": ([0.55, 0.55, 0.6], 0.35),
    "throat": ([0.7, 0.7, 0.75], 0.12)}
OTHER_WALL = ([0.6, 0.6, 0.6], 0.3)
ROD_COLOUR = [0.2, 0.2, 0.2]
PIV_COLOUR, PIV_OPACITY = [0.85, 0.1, 0.75], 0.55
CAMERA_COLOUR = [0.0, 0.0, 0.0]
CAMERA_MARKER_M = 0.04
TEXT_COLOUR = [0.0, 0.0, 0.0]
GAS_OPACITY = 0.7  # the particles behind the axial slice still show through
PARTICLE_PRESET, GAS_PRESETS = "Turbo", ("Blues", "Cool to Warm")


def main(plan_path):
    with open(plan_path) as f:
        plan = json.load(f)
    view = pv.CreateView("RenderView")
    view.ViewSize = plan["size"]
    view.OrientationAxesVisibility = 0
    view.Background = [1.0, 1.0, 1.0]
    if hasattr(view, "UseColorPaletteForBackground"):
        view.UseColorPaletteForBackground = 0
    view.EnableRenderOnInteraction = 0
    view.DepthPeeling = 1  # the glass walls composite in depth order, not drawing order
    view.UseFXAA = 1
    scene = Scene(plan, view)
    pv.Render(view)  # paraview.simple resets the camera at a view's first render: done here
    for still in plan["stills"]:
        scene.show(still["view"], still["time_s"], still["camera"])
        pv.SaveScreenshot(still["file"], view, ImageResolution=plan["size"])
    animation = plan.get("animation")
    if animation:
        for k, t in enumerate(animation["times"]):
            scene.show(animation["view"], t, animation["camera"])
            pv.SaveScreenshot(animation["frame_pattern"] % k, view,
                              ImageResolution=plan["size"])
    first = plan["stills"][0] if plan["stills"] else None
    if first:  # the state opens on the first still's view and time
        scene.show(first["view"], first["time_s"], first["camera"])
    pv.SaveState(plan["state_file"])


class Scene:
    """Every source and its display, built once; show() sets the view's time and camera and
    what each view leaves out (the throat in the camera view: the camera sits on it)."""

    def __init__(self, plan, view):
        self.plan, self.view = plan, view
        self.walls = {}          # name -> display
        self.chute_turn = None   # the chute STL's Transform (a coupled run's walls)
        self.slices = {}         # "axial" / "horizontal" -> display
        self.camera_parts = []   # the PIV camera's marker and axis
        self.ranges = []         # (array, fixed colour range) of each colour bar
        self._particles()
        self._walls()
        self._instruments()
        self._throat_rim()
        if plan["coupled"]:
            self._gas()
        # The time from the view's own time, so it follows in the state file's animation too.
        self._label(pv.AnnotateTime(Format="t = {time:.3f} s"), "Upper Left Corner", 22)
        self.title_text = self._text(plan["title"], "Upper Center", 16)
        self._text(plan["legend"], "Lower Left Corner", 12)

    def _particles(self):
        p = self.plan
        if p["coupled"]:
            cloud = pv.OpenFOAMReader(FileName=p["foam_case"], SkipZeroTime=0)
            cloud.MeshRegions = ["lagrangian/burdenCloud"]
            cloud.CellArrays = []
            velocity, size, size_factor = "U", "d", 0.5
        else:
            cloud = pv.PVDReader(FileName=p["particles_pvd"])
            velocity, size, size_factor = "velocity", "radius", 1.0
        pv.RenameSource("particles", cloud)
        d = pv.Show(cloud, self.view)
        # Point Gaussian 'Sphere': a shaded sphere per particle of radius size_factor x array.
        d.SetRepresentationType("Point Gaussian")
        d.ShaderPreset = "Sphere"
        d.GaussianRadius = size_factor
        d.ScaleByArray = 1
        d.SetScaleArray = ["POINTS", size]
        d.UseScaleFunction = 0
        pv.ColorBy(d, ("POINTS", velocity, "Magnitude"))
        self._colour_bar(d, velocity, PARTICLE_PRESET, p["speed_range"],
                         "particle speed [m/s]", p["colour_bar"])

    def _colour_bar(self, display, array, presets, value_range, title, placement):
        lut = pv.GetColorTransferFunction(array)
        for preset in (presets,) if isinstance(presets, str) else presets:
            if lut.ApplyPreset(preset, True):
                break
        lut.AutomaticRescaleRangeMode = "Never"  # fixed: pictures of a run compare
        self.ranges.append((array, value_range))
        self._fix_ranges()
        display.SetScalarBarVisibility(self.view, True)
        bar = pv.GetScalarBar(lut, self.view)
        bar.Title, bar.ComponentTitle = title, ""
        bar.TitleColor = bar.LabelColor = TEXT_COLOUR
        bar.TitleFontSize, bar.LabelFontSize = 14, 12
        bar.WindowLocation = "Any Location"
        bar.Orientation = "Vertical"
        bar.Position = placement["position"]
        bar.ScalarBarLength = placement["length"]
        bar.ScalarBarThickness = placement["thickness_px"]
        bar.RangeLabelFormat = "%.1f"
        bar.AddRangeLabels = 1
        return lut

    def _fix_ranges(self):
        # Again before each picture: a display's first data can still reset its map's range.
        for array, value_range in self.ranges:
            pv.GetColorTransferFunction(array).RescaleTransferFunction(*value_range)
            pv.GetOpacityTransferFunction(array).RescaleTransferFunction(*value_range)

    def _walls(self):
        p = self.plan
        if p.get("walls_pvd"):
            walls = pv.PVDReader(FileName=p["walls_pvd"])
            pv.RenameSource("walls", walls)
            for index, name in sorted(p["wall_names"].items(), key=lambda kv: int(kv[0])):
                part = pv.Threshold(Input=walls, Scalars=["CELLS", "wall"],
                                    LowerThreshold=int(index), UpperThreshold=int(index))
                pv.RenameSource(name, part)
                self.walls[name] = self._surface(part, *WALL_STYLE.get(name, OTHER_WALL))
        for name, path in (p.get("walls_stl") or {}).items():
            source = pv.STLReader(FileNames=[path])
            if name == "chute":  # written at its t = 0 pose: turned about the axis to t
                source = pv.Transform(Input=source)
                source.Transform = "Transform"
                self.chute_turn = source
            pv.RenameSource(name, source)
            self.walls[name] = self._surface(source, *WALL_STYLE.get(name, OTHER_WALL))

    def _throat_rim(self):
        """The throat's top edge as a thin ring: the top view sees the throat wall edge-on."""
        rim = self.plan.get("throat_rim")
        if rim:
            inner = rim["radius_m"]
            ring = pv.Disk(InnerRadius=inner, OuterRadius=inner + rim["width_m"],
                           CircumferentialResolution=144)
            ring = pv.Transform(Input=ring)
            ring.Transform = "Transform"
            ring.Transform.Translate = [0.0, 0.0, rim["z_m"]]
            pv.RenameSource("throat rim", ring)
            self._surface(ring, *WALL_STYLE["chute"])

    def _surface(self, source, colour, opacity):
        d = pv.Show(source, self.view)
        d.ColorArrayName = ["POINTS", ""]  # solid colour, not the first array
        d.AmbientColor = d.DiffuseColor = colour
        d.Opacity = opacity
        d.Specular = 0.2
        return d

    def _instruments(self):
        p = self.plan
        for rod in p["rods"]:
            line = pv.Line(Point1=rod["wall_end"], Point2=rod["tip"], Resolution=1)
            tube = pv.Tube(Input=line, Radius=0.5 * rod["diameter_m"], NumberofSides=16,
                           Capping=1)
            pv.RenameSource(rod["name"], tube)
            self._surface(tube, ROD_COLOUR, 1.0)
        if p.get("piv_section"):
            a, b, _, d = p["piv_section"]
            plane = pv.Plane(Origin=a, Point1=b, Point2=d)
            pv.RenameSource("PIV section A-A", plane)
            section = self._surface(plane, PIV_COLOUR, PIV_OPACITY)
            # Its outline too: the side view sees the section edge-on.
            section.SetRepresentationType("Surface With Edges")
            section.EdgeColor = PIV_COLOUR
            section.LineWidth = 3.0
        cam = p.get("piv_camera")
        if cam:
            marker = pv.Sphere(Center=cam["position"], Radius=CAMERA_MARKER_M)
            pv.RenameSource("PIV camera", marker)
            self.camera_parts.append(self._surface(marker, CAMERA_COLOUR, 1.0))
            axis = pv.Line(Point1=cam["position"], Point2=cam["target"])
            pv.RenameSource("PIV camera axis", axis)
            self.camera_parts.append(self._surface(axis, CAMERA_COLOUR, 1.0))
            self.camera_parts[-1].LineWidth = 2.0

    def _gas(self):
        p = self.plan
        gas = pv.OpenFOAMReader(FileName=p["foam_case"], SkipZeroTime=0)
        gas.MeshRegions = ["internalMesh"]
        gas.CellArrays = ["U"]
        pv.RenameSource("gas", gas)
        lut = None  # the two slices share one map and bar
        for name, plane in p["gas_slices"].items():
            cut = pv.Slice(Input=gas)
            cut.SliceType = "Plane"
            cut.SliceType.Origin = plane["origin"]
            cut.SliceType.Normal = plane["normal"]
            # |U| under a name of its own: the burdenCloud's velocity is U too, and ParaView
            # keeps one colour map per array name.
            speed = pv.Calculator(Input=cut, ResultArrayName="gas_speed", Function="mag(U)")
            pv.RenameSource(f"gas slice ({name})", speed)
            d = pv.Show(speed, self.view)
            pv.ColorBy(d, ("POINTS", "gas_speed"))
            d.Opacity = GAS_OPACITY
            if lut is None:
                lut = self._colour_bar(d, "gas_speed", GAS_PRESETS, p["gas_speed_range"],
                                       "gas speed [m/s]", p["gas_colour_bar"])
            self.slices[name] = d

    def _text(self, text, where, size):
        return self._label(pv.Text(Text=text), where, size)

    def _label(self, source, where, size):
        d = pv.Show(source, self.view)
        d.WindowLocation = where
        d.FontSize = size
        d.Color = TEXT_COLOUR
        d.Justification = "Left" if "Left" in where else "Center"
        return source

    def show(self, view_name, t, cam):
        self.view.ViewTime = t
        pv.GetAnimationScene().AnimationTime = t
        self.title_text.Text = f"{self.plan['title']}: {view_name} view"
        # The camera view is taken from the camera on the throat wall: neither in its way.
        for d in [self.walls.get("throat")] + self.camera_parts:
            if d is not None:
                d.Visibility = int(view_name != "camera")
        if self.chute_turn is not None:
            self.chute_turn.Transform.Rotate = [0.0, 0.0, self.plan["chute_turn_deg_per_s"] * t]
        # Side: the axial slice. The top view and the camera (which stands in the axial plane,
        # so sees it edge-on) get the horizontal one, under the falling stream.
        for name, d in self.slices.items():
            d.Visibility = int((name == "axial") == (view_name == "side"))
        self.view.CameraPosition = cam["position"]
        self.view.CameraFocalPoint = cam["focal_point"]
        self.view.CameraViewUp = cam["view_up"]
        self.view.CameraParallelProjection = int(cam["parallel"])
        self.view.CameraParallelScale = cam["parallel_scale"]
        self.view.CameraViewAngle = cam["view_angle_deg"]
        pv.Render(self.view)
        self._fix_ranges()
        pv.Render(self.view)


if __name__ == "__main__":
    main(sys.argv[1])
