"""What scene.py draws, decided in plain python (testable without ParaView): which snapshot
each still shows, the cameras, the instruments' geometry, the colour scales, the files."""
import math
import os

from report.errors import BadInput

from . import views
from .furnace import Furnace, piv_camera

SIZE = (1440, 900)            # 16:10: the side view's 3.2 m throat with room for the bars
SPEED_MAX_M_PER_S = 6.0       # free fall from the rig's outlet to the stock line: ~5.5 m/s
GAS_SPEED_MAX_M_PER_S = 4.0   # twice the demo's blower velocity
TIME_TOLERANCE_S = 1e-6       # --time at a snapshot's time to write precision
TOP_SLICE_ABOVE_STOCK_LINE_M = 0.25  # top and camera views' gas slice: under the stream
THROAT_RIM_M = 0.02           # width of the ring drawn on the throat's top edge
CHARGING_WALLS = {"0": "chute", "1": "feeder", "2": "throat"}  # ChargingRun::add_walls order
PARTICLE_BAR = {"position": [0.90, 0.2], "length": 0.6, "thickness_px": 16}
GAS_BAR = {"position": [0.03, 0.2], "length": 0.6, "thickness_px": 16}


def choose_times(run, furnace, time_s=None, every=False):
    """The snapshot times to draw: all (--all), the one nearest --time, or by default the one
    nearest the chute's passage at the camera (the PIV frames), else the last."""
    times = [s.time_s for s in run.snapshots]
    if every:
        return times
    source = "VTK/particles.pvd" if not run.coupled else "the time folders"
    if time_s is not None:
        if not (times[0] - TIME_TOLERANCE_S <= time_s <= times[-1] + TIME_TOLERANCE_S):
            raise BadInput(f"--time {time_s:g}: outside the snapshots of {run.folder} "
                           f"({source}: {times[0]:.4g} to {times[-1]:.4g} s); give a time in "
                           f"that range or --all")
        target = time_s
    else:
        passage = furnace.camera_passage_s()
        target = passage if passage is not None and times[0] <= passage <= times[-1] \
            else times[-1]
    return [min(times, key=lambda t: abs(t - target))]


def build(run, out, view_names, time_s=None, every=False, size=SIZE,
          speed_max=SPEED_MAX_M_PER_S, gas_speed_max=GAS_SPEED_MAX_M_PER_S, walls_stl=None):
    """The plan scene.py reads (JSON): everything but the ParaView calls."""
    furnace = Furnace(run.case, run.case_file)
    piv = piv_camera(run.summary, furnace)
    cameras = {v: views.camera(v, furnace, piv, size) for v in view_names}
    missing = [v for v, c in cameras.items() if c is None]
    if missing:
        raise BadInput(f"{run.folder}/summary.json: no outlet.piv_camera_position_m / "
                       f"piv_camera_view_direction, so no camera view; use --view side or top")
    times = choose_times(run, furnace, time_s, every)
    e_phi = [-math.sin(furnace.camera_azimuth_rad), math.cos(furnace.camera_azimuth_rad), 0.0]
    plan = {
        "run": run.folder, "coupled": run.coupled, "size": list(size),
        "title": f"{run.name}", "speed_range": [0.0, speed_max],
        "gas_speed_range": [0.0, gas_speed_max], "colour_bar": PARTICLE_BAR,
        "gas_colour_bar": GAS_BAR, "rods": furnace.rods(), "piv_section": furnace.piv_section(),
        "piv_camera": piv, "state_file": os.path.join(out, "scene.pvsm"),
        "legend": legend(furnace, piv, run.coupled),
        "throat_rim": {"radius_m": furnace.throat_radius_m, "width_m": THROAT_RIM_M,
                       "z_m": float(furnace.throat.get("z_max_m", 0.0))},
        "chute_turn_deg_per_s": 6.0 * float(furnace.charging.get("rotation_speed_rpm", 0.0)),
    }
    if run.coupled:
        plan["foam_case"] = os.path.join(run.folder, "system", "controlDict")
        plan["walls_stl"] = walls_stl or {}
        low_z = furnace.stock_line_z + TOP_SLICE_ABOVE_STOCK_LINE_M
        plan["gas_slices"] = {"axial": {"origin": [0.0, 0.0, 0.0], "normal": e_phi},
                              "horizontal": {"origin": [0.0, 0.0, low_z],
                                             "normal": [0.0, 0.0, 1.0]}}
    else:
        vtk = os.path.join(run.folder, "VTK")
        plan["particles_pvd"] = os.path.join(vtk, "particles.pvd")
        if os.path.isfile(os.path.join(vtk, "walls.pvd")):
            plan["walls_pvd"] = os.path.join(vtk, "walls.pvd")
            plan["wall_names"] = CHARGING_WALLS
    if every:
        view = view_names[0]
        plan["stills"] = []
        plan["animation"] = {"view": view, "times": times, "camera": cameras[view],
                             "frame_pattern": os.path.join(out, f"frames_{view}",
                                                           "frame_%04d.png")}
    else:
        plan["stills"] = [{"view": v, "time_s": times[0], "camera": cameras[v],
                           "file": os.path.join(out, f"{v}.png")} for v in view_names]
    return plan


def legend(furnace, piv, coupled):
    parts = []
    rods = [r["name"] for r in furnace.rods()]
    if rods:
        parts.append("metering rods " + ", ".join(rods) + " (dark grey)")
    parts.append("PIV section A-A at the camera azimuth (magenta)")
    if piv:
        parts.append("PIV camera and its axis (black)")
    if coupled:
        parts.append("gas: side view, slice through the furnace axis; top and camera views, "
                     f"{TOP_SLICE_ABOVE_STOCK_LINE_M} m above the stock line")
    return "\n".join(parts)
