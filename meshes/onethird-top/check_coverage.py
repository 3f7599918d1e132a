#!/usr/bin/python3
"""Does a throat gas mesh cover the particles' flight from the chute outlet to the stock line?

Reads the blockMeshDict (an O-grid extruded between two heights, the wall's edges arcs about
the furnace axis, as meshes/onethird-top's) and the DEM case file it is coupled to, and checks
  - bottom: the mesh reaches down to the stock line (where the sink removes the landed burden);
  - top: it reaches above the chute outlet's rims at every tilt given (the stream leaves the
    chute through its tip section and only falls from there);
  - wall: the wall's facets are nowhere inside the throat wall. blockMesh puts the points of an
    arc edge on the arc, but the faces between them are flat, so a wall of N facets around
    lies R (1 − cos(π/N)) inside the arc's radius R between two points. A particle whose
    centre is outside the mesh sees no gas (docs/coupling.md), and the burden slides down
    the throat wall with its centre d/2 from it: with the wall inside, those would drop out.
It also prints what is not inside (feeder pipe, chute head, the chute's top part).
Usage: check_coverage.py BLOCKMESHDICT CASE_TOML [TILT_DEG ...] (default: the case's tilts).
Exit 0 covered, 1 not covered, 2 bad input (the message names the file)."""
import math
import re
import sys
import tomllib

AXIS_TOLERANCE_M = 1e-6  # an arc's centre must lie on the furnace axis (x = y = 0)


class BadInput(Exception):
    pass


# ---- blockMeshDict ---------------------------------------------------------------------------

def read_block_mesh(path):
    """{vertices: [(x, y, z)], blocks: [(8 vertex ids, (n1, n2, n3), grading)], arcs: {(i, j):
    (x, y, z)}, walls: [faces of the patches of type wall]} with the $variables substituted."""
    try:
        with open(path) as f:
            text = f.read()
    except OSError as e:
        raise BadInput(f"{path}: cannot read: {e.strerror}") from e
    text = re.sub(r"//[^\n]*|/\*.*?\*/", " ", text, flags=re.S)
    variables = dict(re.findall(r"^\s*(\w+)\s+([-+0-9.eE]+)\s*;", text, flags=re.M))
    text = re.sub(r"\$(\w+)", lambda m: _variable(variables, m.group(1), path), text)

    def section(name):
        m = re.search(rf"\b{name}\s*\(", text)
        if not m:
            raise BadInput(f"{path}: expected a '{name}' list")
        depth, i = 1, m.end()
        while depth and i < len(text):
            depth += {"(": 1, ")": -1}.get(text[i], 0)
            i += 1
        return text[m.end():i - 1]

    number = r"[-+0-9.eE]+"
    vertices = [tuple(map(float, v)) for v in
                re.findall(rf"\(\s*({number})\s+({number})\s+({number})\s*\)", section("vertices"))]
    blocks = []
    for ids, counts, grading in re.findall(r"hex\s*\(([^()]*)\)\s*\(([^()]*)\)\s*simpleGrading"
                                           r"\s*\(([^()]*)\)", section("blocks")):
        blocks.append((tuple(map(int, ids.split())), tuple(map(int, counts.split())),
                       tuple(map(float, grading.split()))))
    arcs = {}
    for i, j, x, y, z in re.findall(rf"arc\s+(\d+)\s+(\d+)\s*\(\s*({number})\s+({number})\s+"
                                    rf"({number})\s*\)", section("edges")):
        arcs[(int(i), int(j))] = (float(x), float(y), float(z))
    walls = []
    for body in re.findall(r"\w+\s*\{([^{}]*)\}", section("boundary")):
        if re.search(r"\btype\s+wall\s*;", body):
            walls += [tuple(map(int, f.split())) for f in re.findall(r"\(([\d\s]+)\)", body)]
    if not vertices or not blocks or not walls:
        raise BadInput(f"{path}: expected vertices, hex blocks and a patch of type wall")
    return {"vertices": vertices, "blocks": blocks, "arcs": arcs, "walls": walls}


def _variable(variables, name, path):
    if name not in variables:
        raise BadInput(f"{path}: ${name} is not defined as a number in the dictionary")
    return variables[name]


# Vertex pairs of a hex block's edges along its first, second and third direction.
HEX_EDGES = (((0, 1), (3, 2), (4, 5), (7, 6)), ((0, 3), (1, 2), (4, 7), (5, 6)),
             ((0, 4), (1, 5), (2, 6), (3, 7)))


def wall_facets(mesh, path):
    """The wall as blockMesh builds it: per arc edge of a wall face, (arc radius, the facets'
    distance from the axis, facets on that arc). Straight wall edges are refused."""
    out = []
    for face in mesh["walls"]:
        for a, b in zip(face, face[1:] + face[:1]):
            mid = mesh["arcs"].get((a, b)) or mesh["arcs"].get((b, a))
            if mid is None:
                pa, pb = mesh["vertices"][a], mesh["vertices"][b]
                if math.isclose(pa[2], pb[2], abs_tol=AXIS_TOLERANCE_M):
                    raise BadInput(f"{path}: wall edge {a}-{b} is straight, not an arc about "
                                   f"the axis")
                continue  # a vertical edge of the extruded wall
            out.append(_arc_facets(mesh, a, b, mid, path))
    return out


def _arc_facets(mesh, a, b, mid, path):
    pa, pb = mesh["vertices"][a], mesh["vertices"][b]
    if not (math.isclose(pa[2], mid[2], abs_tol=AXIS_TOLERANCE_M) and
            math.isclose(pb[2], mid[2], abs_tol=AXIS_TOLERANCE_M)):
        raise BadInput(f"{path}: arc {a}-{b} is not horizontal")
    radii = [math.hypot(p[0], p[1]) for p in (pa, mid, pb)]
    if max(radii) - min(radii) > AXIS_TOLERANCE_M:
        raise BadInput(f"{path}: arc {a}-{b} is not centred on the furnace axis (radii "
                       f"{', '.join(f'{r:.6f}' for r in radii)} m)")
    angle = abs(math.atan2(pa[0] * pb[1] - pa[1] * pb[0], pa[0] * pb[0] + pa[1] * pb[1]))
    cells = _cells_along(mesh, a, b, path)
    # blockMesh spaces an ungraded edge's points evenly along the arc.
    return radii[1], radii[1] * math.cos(angle / (2 * cells)), cells


def _cells_along(mesh, a, b, path):
    for ids, counts, grading in mesh["blocks"]:
        for direction, edges in enumerate(HEX_EDGES):
            if any({ids[i], ids[j]} == {a, b} for i, j in edges):
                if grading[direction] != 1.0:
                    raise BadInput(f"{path}: wall arc {a}-{b} is graded; only even spacing is "
                                   f"handled")
                return counts[direction]
    raise BadInput(f"{path}: wall arc {a}-{b} is no edge of a block")


# ---- the DEM case -----------------------------------------------------------------------------

def read_case(path, tilts):
    try:
        with open(path, "rb") as f:
            case = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise BadInput(f"{path}: cannot read the case file: {e}") from e

    def key(dotted):
        node = case
        for part in dotted.split("."):
            if not isinstance(node, dict) or part not in node:
                raise BadInput(f"{path}: expected the key '{dotted}' (the coverage check does "
                               f"not assume defaults)")
            node = node[part]
        return node

    chute = {k: float(key(f"furnace.chute.{k}")) for k in
             ("length_m", "pivot_height_m", "pivot_radial_offset_m", "bottom_offset_m")}
    chute["depth_m"] = float(key("furnace.chute.radius_m")
                             if key("furnace.chute.cross_section") == "semicircular"
                             else key("furnace.chute.side_wall_height_m"))
    if not tilts:
        charging = key("charging")
        tilts = ([float(t) for t, _ in charging["matrix"]] if "matrix" in charging
                 else [float(key("charging.tilt_angle_deg"))])
    return {"chute": chute, "tilts_deg": tilts,
            "stock_line_m": float(key("furnace.stock_line_height_m")),
            "throat_radius_m": float(key("furnace.throat.radius_m")),
            "feeder": {k: float(key(f"furnace.feeder.{k}")) for k in
                       ("inner_diameter_m", "outlet_height_above_pivot_m", "length_m")}}


def chute_point(chute, tilt_deg, along_m, above_bottom_m):
    """(r, z) in the chute's vertical plane of the point along_m below the pivot's plane and
    above_bottom_m over the trough's bottom line (chute_kinematics.hpp: tilt about -y)."""
    t = math.radians(tilt_deg)
    x = -chute["bottom_offset_m"] + above_bottom_m
    return (chute["pivot_radial_offset_m"] + x * math.cos(t) + along_m * math.sin(t),
            chute["pivot_height_m"] + x * math.sin(t) - along_m * math.cos(t))


# ---- the check --------------------------------------------------------------------------------

def coverage(mesh_path, case_path, tilts=()):
    """(covered, lines of the report)."""
    mesh, case = read_block_mesh(mesh_path), read_case(case_path, list(tilts))
    z = [v[2] for v in mesh["vertices"]]
    z_bottom, z_top = min(z), max(z)
    facets = wall_facets(mesh, mesh_path)
    inner = min(f[1] for f in facets)
    chute, throat = case["chute"], case["throat_radius_m"]
    problems, lines = [], []
    lines.append(f"mesh: z = {z_bottom:g} .. {z_top:g} m, wall arcs of r = "
                 f"{max(f[0] for f in facets):.4f} m in {min(f[2] for f in facets)} facets "
                 f"each, facets >= {inner:.5f} m from the axis; throat wall r = {throat:g} m, "
                 f"stock line z = {case['stock_line_m']:g} m")
    if z_bottom > case["stock_line_m"]:
        problems.append(f"the mesh ends at z = {z_bottom:g} m, above the stock line")
    if inner < throat:
        problems.append(f"the wall's facets lie {1e3 * (throat - inner):.2f} mm inside the "
                        f"throat wall: a particle at the wall can be outside the mesh")
    for tilt in case["tilts_deg"]:
        tip_r, tip_z = chute_point(chute, tilt, chute["length_m"], 0.0)
        _, rim_z = chute_point(chute, tilt, chute["length_m"], chute["depth_m"])
        lines.append(f"tilt {tilt:g} deg: outlet (tip section) bottom at r = {tip_r:.3f} m, "
                     f"z = {tip_z:.3f} m, rims at z = {rim_z:.3f} m")
        if rim_z > z_top:
            problems.append(f"tilt {tilt:g} deg: the outlet's rims (z = {rim_z:.3f} m) are "
                            f"above the mesh top")
        lines += _outside(chute, case["feeder"], tilt, z_top)
    lines += [f"NOT COVERED: {p}" for p in problems] or [
        "covered: the whole flight from the chute outlet to the stock line, out to the "
        "throat wall"]
    return not problems, lines


def _outside(chute, feeder, tilt, z_top):
    """What of the feed's path lies above the mesh top at this tilt (report lines)."""
    t = math.radians(tilt)
    lines = []
    outlet_z = chute["pivot_height_m"] + feeder["outlet_height_above_pivot_m"]
    if outlet_z > z_top:
        lines.append(f"  above the mesh: the feeder pipe (z = {outlet_z:g} .. "
                     f"{outlet_z + feeder['length_m']:g} m) and the fall from its outlet")
    _, pivot_bottom_z = chute_point(chute, tilt, 0.0, 0.0)
    if math.cos(t) > 0 and pivot_bottom_z > z_top:
        s = (pivot_bottom_z - z_top) / math.cos(t)
        lines.append(f"  above the mesh: the chute head and the trough's bottom down to "
                     f"{s:.3f} m below the pivot's plane ({100 * s / chute['length_m']:.0f} % of "
                     f"the {chute['length_m']:g} m chute); the rest, to the outlet, is inside")
    # Where the feeder's stream meets the bottom line in the chute's plane: r = ±d/2.
    half = feeder["inner_diameter_m"] / 2
    landing = [(r - chute["pivot_radial_offset_m"] + chute["bottom_offset_m"] * math.cos(t)) /
               math.sin(t) for r in (-half, half)] if math.sin(t) > 0 else []
    if landing:
        z_land = [chute_point(chute, tilt, s, 0.0)[1] for s in landing]
        lines.append(f"  the stream from the feeder meets the bottom line at z = "
                     f"{min(z_land):.3f} .. {max(z_land):.3f} m (r = -{half:g} .. {half:g} m)")
    return lines


def main(argv):
    if len(argv) < 3:
        print(__doc__)
        return 2
    try:
        covered, lines = coverage(argv[1], argv[2], [float(t) for t in argv[3:]])
    except (BadInput, ValueError) as e:
        sys.stderr.write(f"check_coverage: error: {e}\n")
        return 2
    print("\n".join(lines))
    return 0 if covered else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
