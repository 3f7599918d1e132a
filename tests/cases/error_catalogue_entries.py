"""The bad inputs of the catalogue (error_catalogue.py, docs/errors.md), one Entry each.

An entry copies a shipped case (`base`, a folder of cases/; "pour" by default), breaks one
thing (`replace` text in case.toml, write or remove `files`, `--set` overrides, or its own
command line in `args`, where {case} stands for the copy), runs `burden check` (or `cmd`), and
expects exit `code` and `fragment` in the message. `mask` hides what differs from machine to
machine (the memory size) in the recorded message.
"""
import math
import struct


class Entry:
    def __init__(self, kind, fragment, base="pour", replace=(), files=None, sets=(),
                 cmd="check", args=None, code=2, mask=()):
        self.group = None
        self.kind, self.fragment, self.base = kind, fragment, base
        self.replace, self.files, self.sets = list(replace), dict(files or {}), list(sets)
        self.cmd, self.args, self.code, self.mask = cmd, args, code, list(mask)

    def argv(self):
        if self.args is not None:
            return list(self.args)
        argv = [self.cmd, "{case}"]
        for s in self.sets:
            argv += ["--set", s]
        return argv


def group(name, *entries):
    for e in entries:
        e.group = name
    return list(entries)


# --- STL files ---------------------------------------------------------------------------------
def facet(a, b, c):
    lines = ["  facet normal 0 0 1", "    outer loop"]
    lines += [f"      vertex {x} {y} {z}" for x, y, z in (a, b, c)]
    return "\n".join(lines + ["    endloop", "  endfacet"]) + "\n"


TRIANGLE = ((0, 0, 0), (100, 0, 0), (0, 100, 0))
GOOD_FACET = facet(*TRIANGLE)


def ascii_stl(body):
    return "solid chute\n" + body + "endsolid chute\n"


def binary_stl(triangles, header=b"binary chute"):
    out = header.ljust(80, b" ") + struct.pack("<I", len(triangles))
    for t in triangles:
        out += struct.pack("<3f", 0, 0, 1)
        for v in t:
            out += struct.pack("<3f", *v)
        out += b"\0\0"
    return out


def stl(kind, content, fragment):
    return Entry(kind, fragment, files={"chute.stl": content})


# --- the sizes CSV of [pour.sizes] file = "sizes.csv" ------------------------------------------------
SIZES_TABLE = ("[pour.sizes]                       # Table 1, 10.5-20 mm classes (fractions renormalised)\n"
               "diameters_mm = [10.5, 12.5, 15.0, 17.5, 20.0]\n"
               "mass_fractions = [0.2, 0.2, 0.2, 0.2, 0.2]\n")


def sizes_csv(kind, content, fragment):
    files = {"sizes.csv": content} if content is not None else {}
    return Entry(kind, fragment, replace=[(SIZES_TABLE, '[pour.sizes]\nfile = "sizes.csv"\n')],
                 files=files)


MEMORY = [(r"this machine lets the run use [0-9.]+ [kMGT]?B \([0-9.e+]+ particles\)",
           "this machine lets the run use <memory> (<n> particles)")]

CATALOGUE = (
    group("Malformed TOML",
          Entry("an unterminated string", "TOML syntax error",
                replace=[('name = "sinter"', 'name = "sinter')]),
          Entry("a key without a value", "TOML syntax error",
                replace=[("end_time_s = 1.5", "end_time_s =")]),
          Entry("the same key twice", "TOML syntax error",
                replace=[("end_time_s = 1.5", "end_time_s = 1.5\nend_time_s = 2.0")]),
          Entry("the same table twice", "TOML syntax error",
                replace=[("[pour]\n", "[contact]\nnormal = \"hertz\"\n\n[pour]\n")]),
          Entry("an unclosed table header", "TOML syntax error",
                replace=[("[contact]", "[contact")]),
          Entry("an unclosed array", "TOML syntax error",
                replace=[("gravity_m_per_s2 = [0.0, 0.0, -9.81]", "gravity_m_per_s2 = [0.0, 0.0, -9.81")]),
          Entry("a bare word as a value (quotes forgotten)", "TOML syntax error",
                replace=[('normal = "linear"', "normal = linear")]),
          Entry("a decimal comma", "TOML syntax error",
                replace=[("end_time_s = 1.5", "end_time_s = 1,5")]),
          Entry("invalid UTF-8 in a string", "TOML syntax error",
                files={"case.toml": b"[simulation]\nend_time_s = 1.5\nname = \"\xff\xfe\"\n"}),
          Entry("binary garbage instead of TOML", "TOML syntax error",
                files={"case.toml": b"\x00\x01\x02BURDENCK\xff\x00"}),
          Entry("an empty case file", "simulation",
                files={"case.toml": ""}),
          Entry("no case.toml in the folder", "not found",
                files={"case.toml": None}),
          Entry("a case path that does not exist", "not found",
                args=["check", "no-such-case"]),
          ),
    group("Unknown keys and sections",
          Entry("a misspelt section", "unknown top-level section 'simulaton'",
                replace=[("[simulation]", "[simulaton]")]),
          Entry("a misspelt key in [simulation]", "an unknown key (a typo?)",
                replace=[("end_time_s = 1.5", "end_time_s = 1.5\nend_tme_s = 2.0")]),
          Entry("a misspelt key in [[materials]]", "materials[0].densty_kg_per_m3",
                replace=[("density_kg_per_m3 = 3300.0", "densty_kg_per_m3 = 3300.0")]),
          Entry("a misspelt key in [contact]", "contact.normal_stifness_N_per_m",
                replace=[("normal_stiffness_N_per_m", "normal_stifness_N_per_m")]),
          Entry("a misspelt key in [[walls]]", "walls[0].scal",
                replace=[("scale = 1.0e-3", "scal = 1.0e-3")]),
          Entry("a misspelt key in [pour]", "pour.cont",
                replace=[("count = 2500", "cont = 2500")]),
          Entry("a misspelt key in [pour.region]", "pour.region.radius",
                replace=[("radius_m = 0.08", "radius = 0.08")]),
          Entry("a misspelt key in [furnace.chute]", "furnace.chute.lenght_m", base="demo",
                replace=[("length_m = 1.40", "lenght_m = 1.40")]),
          Entry("a misspelt key in [[rods]]", "rods[0].azimuth", base="demo",
                replace=[("azimuth_deg = 0.0                  # at the camera azimuth",
                          "azimuth = 0.0")]),
          Entry("an unknown key given with --set", "an unknown key (a typo?)",
                sets=["simulation.endtime_s=1"]),
          ),
    group("Missing or mistyped values",
          Entry("no [simulation] table", "a table [simulation]",
                replace=[("[simulation]", "[pour.unused]")]),
          Entry("no end_time_s", "end_time_s': expected a number, found nothing",
                replace=[("end_time_s = 1.5", "")]),
          Entry("no materials (an empty array)", "at least one [[materials]]",
                sets=["materials=[]"]),
          Entry("[materials] as a table instead of [[materials]]", "an array of tables [[materials]]",
                replace=[("[[materials]]\nname = \"sinter\"", "[materials]\nname = \"sinter\""),
                         ("[[materials]]\nname = \"steel\"", "[pour.steel]\nname = \"steel\"")]),
          Entry("two materials of the same name", "a material name not used before",
                replace=[('name = "steel"', 'name = "sinter"')]),
          Entry("youngs_modulus_reduced missing", "youngs_modulus_reduced",
                replace=[("youngs_modulus_reduced = false\npoisson_ratio = 0.25",
                          "poisson_ratio = 0.25")]),
          Entry("a reduced modulus without the physical one", "physical_youngs_modulus_Pa",
                sets=["materials[0].youngs_modulus_reduced=true"]),
          Entry("a physical modulus beside an unreduced one", "no such key while youngs_modulus_reduced = false",
                sets=["materials[0].physical_youngs_modulus_Pa=3.5e9"]),
          Entry("a number given as a string", "expected a number, found a string",
                sets=['simulation.end_time_s="1.5"']),
          Entry("a fractional thread count", "expected an integer, found a number",
                sets=["simulation.threads=1.5"]),
          Entry("a boolean given as a string", "expected true or false",
                sets=['materials[1].is_wall="yes"']),
          Entry("a vector of two components", "an array of 3 numbers",
                sets=["simulation.gravity_m_per_s2=[0, -9.81]"]),
          Entry("a vector holding a string", "an array of 3 finite numbers",
                sets=['simulation.gravity_m_per_s2=[0, 0, "down"]']),
          Entry("a date where a number belongs", "expected a number, found a date/time",
                sets=["simulation.end_time_s=1979-05-27"]),
          ),
    group("Non-finite, negative and out-of-range numbers",
          Entry("end_time_s = nan", "expected a finite number, found nan",
                sets=["simulation.end_time_s=nan"]),
          Entry("end_time_s = inf", "expected a finite number, found inf",
                sets=["simulation.end_time_s=inf"]),
          Entry("a negative end time", "end_time_s", sets=["simulation.end_time_s=-1"]),
          Entry("a zero end time", "a time > 0 s", sets=["simulation.end_time_s=0"]),
          Entry("end_time_s = 1e300 (a typed exponent)", "a number in [0, 100000]",
                sets=["simulation.end_time_s=1e300"]),
          Entry("a negative time step", "time_step_s", sets=["simulation.time_step_s=-1e-5"]),
          Entry("a time step below 1e-9 s", "0 (automatic) or a step in [1e-09, 1] s",
                sets=["simulation.time_step_s=1e-12"]),
          Entry("gravity of 1e4 m/s^2", "components within +-1000 m/s^2",
                sets=["simulation.gravity_m_per_s2=[0, 0, -1e4]"]),
          Entry("a skin of 5 m", "skin_m", sets=["simulation.skin_m=5"]),
          Entry("a negative thread count", "an integer >= 0 (0: all cores)",
                sets=["simulation.threads=-1"]),
          Entry("a negative seed", "seed", sets=["simulation.seed=-3"]),
          Entry("a zero density", "a density > 0 kg/m^3",
                sets=["materials[0].density_kg_per_m3=0"]),
          Entry("a negative density", "density_kg_per_m3",
                sets=["materials[0].density_kg_per_m3=-3300"]),
          Entry("density 1e300", "density_kg_per_m3",
                sets=["materials[0].density_kg_per_m3=1e300"]),
          Entry("a zero Young's modulus", "a modulus > 0 Pa",
                sets=["materials[0].youngs_modulus_Pa=0"]),
          Entry("a Poisson ratio of 0.7", "poisson_ratio", sets=["materials[0].poisson_ratio=0.7"]),
          Entry("a restitution of 1.5", "restitution", sets=["materials[0].restitution=1.5"]),
          Entry("a restitution of 0", "a coefficient in (0, 1]",
                sets=["materials[0].restitution=0"]),
          Entry("a negative friction", "friction", sets=["materials[0].friction=-0.1"]),
          Entry("a zero linear stiffness", "a stiffness > 0 N/m",
                sets=["contact.normal_stiffness_N_per_m=0"]),
          Entry("stiffness 1e300", "normal_stiffness_N_per_m",
                sets=["contact.normal_stiffness_N_per_m=1e300"]),
          Entry("domain_min_m above domain_max_m", "every component > domain_min_m's",
                sets=["simulation.domain_min_m=[2, -0.5, -1.2]"]),
          Entry("domain_min_m without domain_max_m", "given together",
                replace=[("domain_max_m = [1.5, 0.5, 0.8]", "")]),
          Entry("a negative pour count", "an integer > 0", sets=["pour.count=-5"]),
          Entry("a zero region radius", "a radius > 0 m", sets=["pour.region.radius_m=0"]),
          ),
    group("Models and time step",
          Entry("an unknown normal model", "linear, hertz", sets=["contact.normal=hooke"]),
          Entry("an unknown tangential model", "linear_history, mindlin, none",
                sets=["contact.tangential=history"]),
          Entry("an unknown rolling model", "eq6, none", sets=["contact.rolling=epsd"]),
          Entry("a time step above 1/20 of the contact duration", "time_step_s",
                sets=["simulation.time_step_s=0.001"]),
          Entry("an end time shorter than one time step", "the run would take no step",
                sets=["simulation.end_time_s=1e-7"]),
          ),
    group("Walls and STL files",
          Entry("a missing mesh file", "an existing STL file", sets=['walls[0].file="nope.stl"']),
          Entry("an unknown wall type", "one of: plane, cylinder, cone, stl",
                sets=["walls[0].type=sphere"]),
          Entry("an unknown wall material", "one of the [[materials]]",
                sets=["walls[0].material=copper"]),
          Entry("an STL scale of 0", "a unit scale > 0", sets=["walls[0].scale=0"]),
          Entry("a negative STL scale", "scale", sets=["walls[0].scale=-1e-3"]),
          stl("an empty STL file", "", "the file is empty"),
          stl("text that is not STL", "hello\n", "shorter than the 84-byte header"),
          stl("a truncated binary STL", binary_stl([TRIANGLE, TRIANGLE])[:-30],
              "truncated or corrupt binary STL"),
          stl("a binary STL whose header says 'solid'", binary_stl([TRIANGLE], b"solid x")[:-5],
              "truncated or corrupt binary STL"),
          stl("a binary STL with a NaN vertex", binary_stl([((0, 0, 0), (math.nan, 0, 0), (0, 1, 0))]),
              "non-finite vertex coordinate"),
          stl("a binary STL with zero triangles", binary_stl([]), "zero triangles"),
          stl("an ASCII STL with zero triangles", "solid empty\nendsolid empty\n", "zero triangles"),
          stl("a vertex with a bad number", ascii_stl(GOOD_FACET.replace("vertex 100 0 0", "vertex 1OO 0 0")),
              "expected a number, found '1OO'"),
          stl("a vertex with two coordinates", ascii_stl(GOOD_FACET.replace("vertex 100 0 0", "vertex 100 0")),
              "expected three coordinates"),
          stl("a facet with two vertices", ascii_stl(GOOD_FACET.replace("      vertex 100 0 0\n", "")),
              "has 2 'vertex' lines, expected 3"),
          stl("a facet with four vertices",
              ascii_stl(GOOD_FACET.replace("vertex 100 0 0", "vertex 100 0 0\n      vertex 5 5 0")),
              "a fourth 'vertex'"),
          stl("a vertex outside a facet", ascii_stl("  vertex 0 0 0\n"), "'vertex' outside a facet"),
          stl("endsolid inside a facet", "solid x\n  facet normal 0 0 1\n    outer loop\nendsolid x\n",
              "'endsolid' inside the facet"),
          stl("a file ending inside a facet", "solid x\n" + GOOD_FACET.replace("    endloop\n  endfacet\n", ""),
              "the file ends inside the facet"),
          stl("'outer' without 'loop'", ascii_stl(GOOD_FACET.replace("outer loop", "outer lop")),
              "'outer lop' (expected 'outer loop')"),
          stl("an unknown keyword", ascii_stl(GOOD_FACET.replace("outer loop", "inner loop")),
              "expected 'vertex x y z', 'outer loop'"),
          stl("an infinite coordinate", ascii_stl(GOOD_FACET.replace("vertex 100 0 0", "vertex inf 0 0")),
              "expected a number, found 'inf'"),
          stl("only degenerate triangles", ascii_stl(facet((0, 0, 0), (0, 0, 0), (1, 0, 0))),
              "every triangle is degenerate"),
          Entry("a degenerate triangle among good ones (a warning)", "degenerate",
                files={"chute.stl": ascii_stl(GOOD_FACET + facet((0, 0, 0), (0, 0, 0), (1, 0, 0)))},
                code=0),
          Entry("a plane wall with a zero normal", "a non-zero direction",
                replace=[('[[walls]]\nname = "chute"',
                          '[[walls]]\nname = "floor"\ntype = "plane"\npoint_m = [0, 0, -1]\n'
                          'normal = [0, 0, 0]\nmaterial = "steel"\n\n[[walls]]\nname = "chute"')]),
          Entry("a cylinder wall of radius 0", "a radius > 0 m",
                replace=[('[[walls]]\nname = "chute"',
                          '[[walls]]\nname = "pipe"\ntype = "cylinder"\naxis_point_m = [0, 0, 0]\n'
                          'axis = [0, 0, 1]\nradius_m = 0.0\nmaterial = "steel"\n\n'
                          '[[walls]]\nname = "chute"')]),
          Entry("a cone wall of half-angle 95 degrees", "half_angle_deg",
                replace=[('[[walls]]\nname = "chute"',
                          '[[walls]]\nname = "hopper"\ntype = "cone"\napex_m = [0, 0, 0]\n'
                          'axis = [0, 0, 1]\nhalf_angle_deg = 95.0\ns_min_m = 0.1\ns_max_m = 1.0\n'
                          'material = "steel"\n\n[[walls]]\nname = "chute"')]),
          ),
    group("Size distributions",
          Entry("more diameters than mass fractions", "as many mass fractions as diameters",
                sets=["pour.sizes.diameters_mm=[10.5, 12.5, 15.0, 17.5, 20.0, 25.0]"]),
          Entry("mass fractions summing to 0.8", "summing to 1",
                sets=["pour.sizes.mass_fractions=[0.2, 0.2, 0.2, 0.1, 0.1]"]),
          Entry("a diameter given twice", "expected distinct diameters",
                sets=["pour.sizes.diameters_mm=[10.5, 12.5, 15.0, 15.0, 20.0]"]),
          Entry("a negative diameter", "diameter",
                sets=["pour.sizes.diameters_mm=[-10.5, 12.5, 15.0, 17.5, 20.0]"]),
          Entry("a negative mass fraction", "mass fraction",
                sets=["pour.sizes.mass_fractions=[-0.2, 0.6, 0.2, 0.2, 0.2]"]),
          Entry("diameters in metres (a unit mistake)", "did you mean metres",
                sets=["pour.sizes.diameters_mm=[0.0105, 0.0125, 0.015, 0.0175, 0.02]",
                      "pour.count=2500000000000"], mask=MEMORY),
          Entry("particles larger than the pour region", "particles that fit in the region",
                sets=["pour.region.radius_m=0.005"]),
          sizes_csv("a sizes CSV that does not exist", None, "expected an existing size-distribution CSV file"),
          Entry("a sizes CSV that is a device (/dev/zero)", "not a regular file",
                replace=[(SIZES_TABLE, '[pour.sizes]\nfile = "/dev/zero"\n')]),
          sizes_csv("a sizes CSV without the header", "10.5,0.5\n15,0.5\n",
                    "expected a header with columns diameter_mm,mass_fraction"),
          sizes_csv("a sizes CSV row with a missing column", "diameter_mm,mass_fraction\n10.5,0.5\n15\n",
                    "expected 2 columns, found 1"),
          sizes_csv("a sizes CSV with a bad number", "diameter_mm,mass_fraction\n10.5,0.5\n15,O.5\n",
                    "column mass_fraction: expected a number >= 0, found 'O.5'"),
          sizes_csv("a sizes CSV with a zero diameter", "diameter_mm,mass_fraction\n0,0.5\n15,0.5\n",
                    "column diameter_mm: expected a number > 0"),
          sizes_csv("a sizes CSV with a fractional count",
                    "diameter_mm,mass_fraction,count_in_report\n10.5,0.5,3.5\n15,0.5,4\n",
                    "column count_in_report: expected a whole number"),
          sizes_csv("an empty sizes CSV", "", "expected a header line and size classes, found nothing"),
          sizes_csv("a sizes CSV with a header only", "diameter_mm,mass_fraction\n",
                    "expected at least one size class"),
          ),
    group("Chute charging (cases/demo)",
          Entry("particles larger than the chute", "a chute radius above the largest particle radius",
                base="demo", sets=["furnace.chute.radius_m=0.009"]),
          Entry("particles larger than the feeder pipe", "a feeder pipe wider than the largest particle",
                base="demo", sets=["furnace.feeder.inner_diameter_m=0.015"]),
          Entry("a tilt beyond the chute's tilt range", "tilt_angle_deg",
                base="demo", sets=["charging.tilt_angle_deg=80"]),
          Entry("a rotation speed of 0 rpm", "a non-zero speed",
                base="demo", sets=["charging.rotation_speed_rpm=0"]),
          Entry("a rotation speed of 1e6 rpm", "rotation_speed_rpm",
                base="demo", sets=["charging.rotation_speed_rpm=1e6"]),
          Entry("zero rotations", "rotations", base="demo", sets=["charging.rotations=0"]),
          Entry("an empty charging matrix", "matrix", base="demo",
                replace=[("tilt_angle_deg = 51.1              # report Table 3; sweep 49.3, 47.4, "
                          "41.2 with --set\nrotations = 0.33                   # REDUCED: a third "
                          "of a rotation",
                          "matrix = []")]),
          Entry("a feed of 0 kg/s", "mass_flow_kg_per_s", base="demo",
                sets=["feed.mass_flow_kg_per_s=0"]),
          Entry("a feed in kg/h typed as kg/s (216720)", "mass_flow_kg_per_s", base="demo",
                sets=["feed.mass_flow_kg_per_s=216720"]),
          Entry("a wall material as the feed", "a particle material", base="demo",
                sets=["feed.material=liner"]),
          Entry("a particle material as the chute liner", "a wall material", base="demo",
                sets=["furnace.chute.liner_material=sinter"]),
          Entry("a throat narrower than the feeder pipe", "a pipe narrower than the throat", base="demo",
                sets=["furnace.throat.radius_m=0.1"]),
          Entry("an unknown chute cross-section", "cross_section", base="demo",
                sets=["furnace.chute.cross_section=triangular"]),
          Entry("head dimensions with an open chute head", "no head dimensions for head = \"open\"",
                base="demo", sets=['furnace.chute.head="open"', "furnace.chute.head_length_m=0.1"]),
          Entry("a chute head reaching into the feeder pipe", "outlet_height_above_pivot_m",
                base="demo", sets=["furnace.chute.head_side_wall_height_m=0.3"]),
          ),
    group("The --set option",
          Entry("--set without '='", "expected key=value", sets=["simulation.end_time_s"]),
          Entry("--set with an empty key", "expected key=value", sets=["=1"]),
          Entry("--set with an empty path part", "empty key", sets=["simulation..end_time_s=1"]),
          Entry("--set into an entry that does not exist", "has no entry [5] (2 entries)",
                sets=["materials[5].friction=0.1"]),
          Entry("--set with a non-numeric index", "expected a non-negative index",
                sets=["materials[x].friction=0.1"]),
          Entry("--set with an index too large for any array", "expected the index of an existing entry",
                sets=["materials[99999999999999999999].friction=0.1"]),
          Entry("--set below a number", "'end_time_s' is not a table",
                sets=["simulation.end_time_s.x=1"]),
          Entry("--set replacing a whole array entry", "cannot replace a whole array entry",
                sets=["materials[0]=1"]),
          Entry("--set of a word where a number belongs", "expected a number, found a string",
                sets=["simulation.end_time_s=abc"]),
          ),
    group("Command line and run folder",
          Entry("no sub-command", "A subcommand is required", args=[]),
          Entry("an unknown sub-command", "is not a command; the commands are", args=["frobnicate"]),
          Entry("an unknown option", "--nope", args=["run", "{case}", "--nope"]),
          Entry("no case given", "case is required", args=["check"]),
          Entry("--out naming a file", "exists and is not a folder",
                files={"out.txt": "x"}, args=["run", "{case}", "--out", "case/out.txt"]),
          Entry("--out naming a non-empty folder", "the folder is not empty",
                files={"old/keep.txt": "x"}, args=["run", "{case}", "--out", "case/old"]),
          Entry("--out naming a folder that holds the case", "must not contain the case folder",
                args=["run", "{case}", "--out", "."]),
          ),
)
CATALOGUE = [e for g in CATALOGUE for e in g]
