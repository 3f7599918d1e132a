"""The three cameras of `burden render` and the projection of a point into a picture (the test
uses it to find the chute in the image). Side and top views are parallel projections, so a
length in the picture is a length in the furnace; the camera view is the PIV camera's own."""
import math

from .furnace import add, cross, dot, unit

VIEWS = ("side", "top", "camera")
MARGIN = 1.06            # room around the furnace top in the top view
SIDE_BELOW_M, SIDE_ABOVE_M = 0.15, 0.3  # side view: below the stock line, above the feeder
CAMERA_FIELD_M = 1.2     # height of the camera view's field at the outlet (chute width ~0.3 m)
SIDE_DISTANCE_M = 10.0   # parallel projection: the distance only has to clear the scene


def camera(view, furnace, piv, size):
    """{position, focal_point, view_up, parallel, parallel_scale, view_angle_deg} of a view.
    Side: horizontal, across the camera azimuth's vertical plane (the rods, the PIV camera and
    the chute passing them in profile, the camera side on the right). Top: from above, the
    camera azimuth to the right. Camera: from the PIV camera along its optical axis."""
    width, height = size
    aspect = width / height
    e_r = [math.cos(furnace.camera_azimuth_rad), math.sin(furnace.camera_azimuth_rad), 0.0]
    e_phi = [-e_r[1], e_r[0], 0.0]
    radius = furnace.throat_radius_m
    if view == "side":
        z_lo, z_hi = furnace.stock_line_z - SIDE_BELOW_M, furnace.top_z_m + SIDE_ABOVE_M
        focal = [0.0, 0.0, 0.5 * (z_lo + z_hi)]
        scale = max(0.5 * (z_hi - z_lo), MARGIN * radius / aspect)
        return {"position": add(focal, e_phi, -SIDE_DISTANCE_M), "focal_point": focal,
                "view_up": [0.0, 0.0, 1.0], "parallel": True, "parallel_scale": scale,
                "view_angle_deg": 30.0}
    if view == "top":
        focal = [0.0, 0.0, furnace.stock_line_z]
        return {"position": add(focal, [0, 0, 1], SIDE_DISTANCE_M), "focal_point": focal,
                "view_up": e_phi, "parallel": True,
                "parallel_scale": MARGIN * radius * max(1.0, 1.0 / aspect),
                "view_angle_deg": 30.0}
    if view == "camera":
        if piv is None:
            return None
        distance = math.sqrt(dot(add(piv["target"], piv["position"], -1.0),
                                 add(piv["target"], piv["position"], -1.0)))
        angle = 2.0 * math.degrees(math.atan(0.5 * CAMERA_FIELD_M / max(distance, 1e-6)))
        up = add([0.0, 0.0, 1.0], piv["direction"], -piv["direction"][2])
        return {"position": piv["position"], "focal_point": piv["target"],
                "view_up": unit(up), "parallel": False, "parallel_scale": 1.0,
                "view_angle_deg": angle}
    raise ValueError(view)


def project(cam, size, point):
    """Pixel (column, row from the top) of a world point in a picture taken with cam (VTK's
    conventions: the parallel scale is half the picture's height in world units; the view
    angle is the vertical field of view)."""
    width, height = size
    forward = unit(add(cam["focal_point"], cam["position"], -1.0))
    right = unit(cross(forward, cam["view_up"]))
    up = cross(right, forward)
    if cam["parallel"]:
        rel = add(point, cam["focal_point"], -1.0)
        half = cam["parallel_scale"]
        x, y = dot(rel, right) / half, dot(rel, up) / half
    else:
        rel = add(point, cam["position"], -1.0)
        depth = dot(rel, forward)
        if depth <= 0.0:
            return None
        half = math.tan(math.radians(0.5 * cam["view_angle_deg"]))
        x, y = dot(rel, right) / (depth * half), dot(rel, up) / (depth * half)
    return 0.5 * width + x * 0.5 * height, 0.5 * height - y * 0.5 * height
