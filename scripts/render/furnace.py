"""Where the furnace top and its instruments are, from the case file (defaults as burden's case
reader, docs/case-file-charging.md): the throat and feeder, the chute's outlet and its pose at
a time, the metering rods (dem/instruments/metering_rod.hpp), the PIV section A-A and camera
(dem/charging/charging_instruments.cpp, dem/furnace/chute_kinematics.cpp). Plain python."""
import math

from report.errors import BadInput

WINDOW_MARGIN_DIAMETERS = 1.0      # section A-A around the chute: burden's defaults
WINDOW_TOP_MARGIN_DIAMETERS = 2.0


def add(a, b, s=1.0):
    return [x + s * y for x, y in zip(a, b)]


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def unit(a):
    n = math.sqrt(dot(a, a))
    return [x / n for x in a]


def rotate_z(p, angle_rad):
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return [c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]]


class Furnace:
    """The charging geometry of a case dict (render.run_folder.load_case)."""

    def __init__(self, case, case_file):
        self.case_file = case_file
        furnace = case.get("furnace")
        if not isinstance(furnace, dict) or "charging" not in case:
            raise BadInput(f"{case_file}: no [furnace] and [charging] sections: burden render "
                           f"draws chute-charging runs (cases/demo, cases/onethird-scale, ...)")
        self.throat = furnace.get("throat", {})
        self.chute = furnace.get("chute", {})
        self.feeder = furnace.get("feeder", {})
        self.stock_line_z = float(furnace.get("stock_line_height_m", 0.0))
        self.charging = case["charging"]
        self.outlet_keys = case.get("outlet", {})
        self.rod_tables = case.get("rods", [])
        sizes = case.get("feed", {}).get("sizes", {}).get("diameters_mm", [])
        self.d_max_m = max(sizes) / 1000.0 if sizes else 0.0

    @property
    def throat_radius_m(self):
        return float(self.throat.get("radius_m", 0.0))

    @property
    def pivot(self):
        return [float(self.chute.get("pivot_radial_offset_m", 0.0)), 0.0,
                float(self.chute.get("pivot_height_m", 0.0))]

    @property
    def top_z_m(self):
        """Top of the feeder pipe: the highest wall of the scene."""
        return self.pivot[2] + float(self.feeder.get("outlet_height_above_pivot_m", 0.0)) + \
            float(self.feeder.get("length_m", 0.0))

    @property
    def first_tilt_deg(self):
        if "matrix" in self.charging:
            return float(self.charging.get("initial_tilt_deg", self.charging["matrix"][0][0]))
        tilt = self.charging.get("tilt_angle_deg", 0.0)
        return float(tilt[0] if isinstance(tilt, list) else tilt)

    @property
    def camera_azimuth_rad(self):
        return math.radians(float(self.outlet_keys.get("camera_azimuth_deg", 0.0)))

    def chute_azimuth_rad(self, t_s):
        """ChuteKinematics::azimuth_rad: initial azimuth + omega t."""
        rpm = float(self.charging.get("rotation_speed_rpm", 0.0))
        return math.radians(float(self.charging.get("initial_azimuth_deg", 0.0))) + \
            rpm * 2.0 * math.pi / 60.0 * t_s

    def camera_passage_s(self):
        """First time the chute stands at the camera azimuth (None when it does not turn)."""
        rpm = float(self.charging.get("rotation_speed_rpm", 0.0))
        if rpm == 0.0:
            return None
        gap = self.camera_azimuth_rad - self.chute_azimuth_rad(0.0)
        gap = gap % (2.0 * math.pi) if rpm > 0 else (-gap) % (2.0 * math.pi)
        return gap / (abs(rpm) * 2.0 * math.pi / 60.0)

    def _at_tilt(self, body, tilt_deg, azimuth_rad):
        """FurnaceGeometry::body_point_at_tilt (about -y through the pivot), then the turn."""
        p = self.pivot
        a = math.radians(tilt_deg)
        dx, dz = body[0] - p[0], body[2] - p[2]
        # Rotation by a about -y: x' = x cos a - z sin a, z' = x sin a + z cos a.
        tilted = [p[0] + dx * math.cos(a) - dz * math.sin(a), body[1],
                  p[2] + dx * math.sin(a) + dz * math.cos(a)]
        return rotate_z(tilted, azimuth_rad)

    def outlet_frame(self, azimuth_rad, tilt_deg=None):
        """ChuteKinematics::frame: outlet centre, flow direction, chute normal, lateral."""
        tilt = self.first_tilt_deg if tilt_deg is None else tilt_deg
        o_body = add(self.pivot, [-float(self.chute.get("bottom_offset_m", 0.0)), 0.0,
                                  -float(self.chute.get("length_m", 0.0))])
        o = self._at_tilt(o_body, tilt, azimuth_rad)
        flow = unit(add(self._at_tilt(add(o_body, [0, 0, -1]), tilt, azimuth_rad), o, -1.0))
        normal = unit(add(self._at_tilt(add(o_body, [1, 0, 0]), tilt, azimuth_rad), o, -1.0))
        return {"outlet_centre": o, "flow": flow, "normal": normal,
                "lateral": cross(normal, flow)}

    def chute_axis(self, t_s):
        """The line along the middle of the trough's depth at time t (first tilt), where the
        stream runs: [pivot plane, outlet section], half a depth above the chute bottom."""
        frame = self.outlet_frame(self.chute_azimuth_rad(t_s))
        lift = 0.5 * float(self.chute.get("radius_m", self.chute.get("side_wall_height_m", 0.0)))
        outlet = add(frame["outlet_centre"], frame["normal"], lift)
        length = float(self.chute.get("length_m", 0.0))
        return [add(outlet, frame["flow"], -length), outlet]

    def piv_section(self):
        """Section A-A of the chute standing at the camera azimuth: its four corners (the
        instruments' default window: chute width + d_max across, -d_max .. depth + 2 d_max
        along the chute normal, or the case's own keys)."""
        f = self.outlet_frame(self.camera_azimuth_rad)
        semicircular = self.chute.get("cross_section", "semicircular") == "semicircular"
        half = float(self.chute.get("radius_m", 0.0)) if semicircular else \
            0.5 * float(self.chute.get("width_m", 0.0))
        depth = float(self.chute.get("radius_m" if semicircular else "side_wall_height_m", 0.0))
        k = self.outlet_keys
        lateral = float(k.get("lateral_half_width_m", half + WINDOW_MARGIN_DIAMETERS *
                              self.d_max_m))
        lo = float(k.get("normal_min_m", -WINDOW_MARGIN_DIAMETERS * self.d_max_m))
        hi = float(k.get("normal_max_m", depth + WINDOW_TOP_MARGIN_DIAMETERS * self.d_max_m))
        o, n, s = f["outlet_centre"], f["normal"], f["lateral"]
        return [add(add(o, s, a), n, b) for a, b in
                ((-lateral, lo), (lateral, lo), (lateral, hi), (-lateral, hi))]

    def rods(self):
        """[{name, wall_end, tip, diameter_m}] by the rod's convention (metering_rod.hpp):
        d = cos(theta) (-e_r) - sin(theta) e_z from the wall end at the throat radius."""
        rods = []
        for k, t in enumerate(self.rod_tables):
            phi = math.radians(float(t.get("azimuth_deg", 0.0)))
            theta = math.radians(float(t.get("insertion_angle_deg", 0.0)))
            r = float(t.get("wall_end_radius_m", self.throat_radius_m))
            e_r = [math.cos(phi), math.sin(phi), 0.0]
            wall_end = [r * e_r[0], r * e_r[1], float(t.get("z_m", 0.0))]
            d = add([-math.cos(theta) * x for x in e_r], [0, 0, -math.sin(theta)])
            rods.append({"name": t.get("name", f"rod{k}"), "wall_end": wall_end,
                         "tip": add(wall_end, d, float(t.get("length_m", 0.0))),
                         "diameter_m": float(t.get("diameter_m", 0.05))})
        return rods


def piv_camera(summary, furnace):
    """The PIV camera {position, direction, target}: as the run recorded it in summary.json
    (outlet.piv_camera_*), aimed at the outlet centre of the chute beside the camera."""
    outlet = summary.get("outlet") or {}
    position = outlet.get("piv_camera_position_m")
    direction = outlet.get("piv_camera_view_direction")
    target = furnace.outlet_frame(furnace.camera_azimuth_rad)["outlet_centre"]
    if not (isinstance(position, list) and isinstance(direction, list)):
        return None
    direction = unit(direction)
    # The point of the optical axis closest to the outlet centre: the camera's target.
    reach = dot(add(target, position, -1.0), direction)
    return {"position": position, "direction": direction,
            "target": add(position, direction, max(reach, 0.0)), "outlet_centre": target}
