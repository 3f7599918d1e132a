"""The shipped gas meshes cover the particles' flight from the chute outlet to the stock line,
out to the throat wall (meshes/onethird-top/check_coverage.py against the DEM case each is
coupled to); the check fails on a mesh that stops short of it. Needs no OpenFOAM."""
import os
import re
import sys
import tempfile
import unittest
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "meshes" / "onethird-top"))
import check_coverage  # noqa: E402

DEMO_GAS = ROOT / "cases" / "demo-gas"
TOP_MESH = ROOT / "meshes" / "onethird-top" / "blockMeshDict"
RIG_CASE = ROOT / "cases" / "onethird-scale" / "case.toml"
RIG_TILTS_DEG = (51.1, 49.3, 47.4, 41.2)  # Table 3 of the report and the 41.2 deg run


def dem_case(gas_case):
    """The DEM case file a coupled case names (couplingProperties demCase, relative to it)."""
    text = (gas_case / "constant" / "couplingProperties").read_text()
    return (gas_case / re.search(r'\bdemCase\s+"([^"]+)"', text).group(1)).resolve()


class ShippedMeshes(unittest.TestCase):
    def assert_covered(self, mesh, case, tilts=()):
        covered, lines = check_coverage.coverage(str(mesh), str(case), tilts)
        self.assertTrue(covered, "\n".join(lines))

    def test_demo_gas_mesh_covers_the_demo(self):
        self.assert_covered(DEMO_GAS / "system" / "blockMeshDict", dem_case(DEMO_GAS))

    def test_throat_mesh_covers_the_rig_at_every_tilt(self):
        self.assert_covered(TOP_MESH, RIG_CASE, RIG_TILTS_DEG)


class MeshesThatStopShort(unittest.TestCase):
    """The shipped demo mesh with one thing changed: the check must fail and say why."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.text = (DEMO_GAS / "system" / "blockMeshDict").read_text()

    def tearDown(self):
        self.tmp.cleanup()

    def check(self, *replacements):
        """coverage() of the demo mesh with each (old, new) text replaced."""
        text = self.text
        for old, new in replacements:
            self.assertIn(old, text)
            text = text.replace(old, new)
        path = os.path.join(self.tmp.name, "blockMeshDict")
        with open(path, "w") as f:
            f.write(text)
        return check_coverage.coverage(path, str(dem_case(DEMO_GAS)))

    def test_wall_arcs_at_the_throat_radius_leave_the_facets_inside(self):
        # The mesh before issue 11: arcs at R = 1.60, 32 facets around, 7.7 mm inside.
        covered, lines = self.check(("R       1.608;", "R       1.60;"),
                                    ("1.1370277041", "1.1313708499"), ("-1.608;", "-1.60;"))
        self.assertFalse(covered)
        self.assertIn("NOT COVERED: the wall's facets lie 7.70 mm inside the throat wall",
                      "\n".join(lines))

    def test_a_top_below_the_outlet(self):
        covered, lines = self.check(("zT      1.8;", "zT      1.05;"))
        self.assertFalse(covered)
        self.assertIn("NOT COVERED: tilt 51.1 deg: the outlet's rims (z = 1.109 m) are above "
                      "the mesh top", "\n".join(lines))

    def test_a_bottom_above_the_stock_line(self):
        covered, lines = self.check(("zB      -0.5;", "zB      0.05;"))
        self.assertFalse(covered)
        self.assertIn("NOT COVERED: the mesh ends at z = 0.05 m, above the stock line",
                      "\n".join(lines))

    def test_bad_input_names_the_file(self):
        path = os.path.join(self.tmp.name, "blockMeshDict")
        with open(path, "w") as f:
            f.write(self.text.replace("zT      1.8;", ""))
        with self.assertRaisesRegex(check_coverage.BadInput,
                                    re.escape(f"{path}: $zT is not defined")):
            check_coverage.coverage(path, str(dem_case(DEMO_GAS)))
        case = os.path.join(self.tmp.name, "case.toml")
        with open(case, "w") as f:
            f.write("[furnace]\nstock_line_height_m = 0.0\n")
        with self.assertRaisesRegex(check_coverage.BadInput,
                                    re.escape(f"{case}: expected the key 'furnace.chute.")):
            check_coverage.coverage(str(DEMO_GAS / "system" / "blockMeshDict"), case)


if __name__ == "__main__":
    unittest.main()
