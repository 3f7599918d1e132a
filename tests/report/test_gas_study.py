"""The gas study's statistics (scripts/report/gas_study.py, scripts/run-gas-study): Welch's
interval against a hand computation; on synthetic runs with known seeds, the extract's numbers
per size class, and a shift claimed exactly where it exceeds the seed scatter."""
import json
import math
import os
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts"))
import synthetic  # noqa: E402
from report import gas_study  # noqa: E402
from report.errors import BadInput  # noqa: E402
from test_report_cli import read_outputs, run_script, table_row  # noqa: E402


def coupled(folder, velocity, rho=1.2, nu=1.5e-5):
    """The three gas dictionaries of a burdenFoam case in a synthetic run folder."""
    for rel, text in (("constant/gasParameters", f"inletVelocity {velocity};\n"),
                      ("constant/couplingProperties", f"coupling on;\nrhoGas {rho};\n"),
                      ("constant/transportProperties", f"transportModel Newtonian;\nnu {nu};\n")):
        os.makedirs(os.path.dirname(os.path.join(folder, rel)), exist_ok=True)
        with open(os.path.join(folder, rel), "w") as f:
            f.write(text)


class Welch(unittest.TestCase):
    def test_hand_computation(self):
        # means 2 and 5, each variance 1 over 3 values: se = sqrt(2/3), df = 4, t = 2.776
        shift, half, significant = gas_study.welch([1, 2, 3], [4, 5, 6])
        self.assertAlmostEqual(shift, 3.0, places=12)
        self.assertAlmostEqual(half, 2.776 * math.sqrt(2.0 / 3.0), places=12)
        self.assertTrue(significant)
        shift, half, significant = gas_study.welch([1, 2, 3], [2, 3, 4])
        self.assertAlmostEqual(shift, 1.0, places=12)
        self.assertFalse(significant)

    def test_one_seed_claims_nothing(self):
        self.assertEqual(gas_study.welch([1, 2, 3], [9]), (7.0, None, False))

    def test_degrees_of_freedom_rounded_down(self):
        self.assertEqual(gas_study.t975(4.9), 2.776)
        self.assertEqual(gas_study.t975(22), 2.086)
        self.assertEqual(gas_study.t975(100), 1.96)


class Study(unittest.TestCase):
    """off: three seeds, surface velocity 3.20 ± 0.01; blower3: 0.1 m/s slower (beyond the
    scatter) and every class landing one 0.1 m bin further out in every seed; blower1: the
    same mean velocity as off; topgas: one seed."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.kept = os.path.join(cls.tmp.name, "kept")
        runs = [("off", k, v, 0) for k, v in ((1, 3.20), (2, 3.21), (3, 3.19))]
        runs += [("blower3", k, v, 1) for k, v in ((1, 3.10), (2, 3.11), (3, 3.09))]
        runs += [("blower1", k, v, 0) for k, v in ((1, 3.20), (2, 3.22), (3, 3.18))]
        runs += [("topgas", 1, 3.15, 0)]
        for setting, seed, v, shift_bins in runs:
            name = f"{setting}-s{seed}"
            folder = synthetic.make_run(os.path.join(cls.tmp.name, "runs", name), surface_v=v,
                                        landing_shift_bins=shift_bins, with_vtp=False)
            if setting != "off":
                coupled(folder, float(setting.replace("blower", "").replace("topgas", "2")))
            os.makedirs(os.path.join(cls.kept, name))
            result = run_script("gas-study-extract", folder, "--name", name, "--out",
                                os.path.join(cls.kept, name, "study.json"))
            assert result.returncode == 0, result.stderr
        cls.out = os.path.join(cls.tmp.name, "doc")
        cls.result = run_script("gas-study", cls.kept, "--out", cls.out)
        cls.summary, cls.md = read_outputs(cls.out, "full-distribution")

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_extract_per_class(self):
        with open(os.path.join(self.kept, "blower3-s1", "study.json")) as f:
            e = json.load(f)
        self.assertEqual((e["setting"], e["seed"]), ("blower3", 1))
        self.assertEqual(e["gas"], {"inletVelocity": 3.0, "rhoGas": 1.2, "nu": 1.5e-5})
        self.assertEqual(sorted(e["classes"], key=float), ["5", "10", "20"])
        # class k lands 1, 2, 1 kg in bins 5+3k+1 .. 7+3k+1: its median at the middle bin's
        # centre (records at the bin centres)
        for k, d in enumerate(("5", "10", "20")):
            self.assertAlmostEqual(e["classes"][d]["landing"]["band_m"][1],
                                   synthetic.LANDING_BIN_M * (5 + 3 * k + 1 + 1.5), places=9)
        # the rod's five 10 mm impacts of equal mass: median 0.45 m from the wall
        self.assertAlmostEqual(e["classes"]["10"]["rods"]["rod0"]["band_m"][1], 0.45, places=9)
        self.assertEqual(e["classes"]["10"]["planes"]["0.2"]["count"], 1)
        self.assertAlmostEqual(e["classes"]["10"]["planes"]["0.2"]["band_m"][1], 1.2, places=9)
        with open(os.path.join(self.kept, "off-s1", "study.json")) as f:
            self.assertIsNone(json.load(f)["gas"])

    def test_shifts_claimed_only_beyond_the_scatter(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        v = self.summary["quantities"]["outlet/surface_velocity_m_per_s"]
        self.assertAlmostEqual(v["blower3"]["shift"], -0.1, places=9)
        self.assertTrue(v["blower3"]["significant"])
        self.assertAlmostEqual(v["blower1"]["shift"], 0.0, places=9)
        self.assertFalse(v["blower1"]["significant"])
        self.assertIsNone(v["topgas"]["half_width_95"])
        self.assertFalse(v["topgas"]["significant"])
        land = self.summary["quantities"]["5/landing/p50"]
        self.assertAlmostEqual(land["blower3"]["shift"], synthetic.LANDING_BIN_M, places=9)
        self.assertTrue(land["blower3"]["significant"])
        self.assertFalse(land["blower1"]["significant"])

    def test_markdown_and_plot(self):
        row = table_row(self.md, "surface_velocity_m_per_s (off: 3.200)")
        # columns: blower1, blower3, topgas (off first, blower speeds ascending, then others)
        self.assertEqual(row[1].split()[0], "+0.000")
        self.assertIn("-0.100 ± 0.023", row[2])
        self.assertIn("**yes**", row[2])
        self.assertIn("(1 seed)", row[3])
        self.assertIn("**yes**", table_row(self.md.split("median [mm]")[1], "5")[2])
        self.assertTrue(os.path.getsize(os.path.join(self.out, "shifts.png")) > 1000)

    def test_bad_input(self):
        with self.assertRaises(BadInput):
            gas_study.summarise([e for e in gas_study.load_kept(self.kept)
                                 if e["setting"] != "off"])
        result = run_script("gas-study-extract", os.path.join(self.tmp.name, "runs", "off-s1"),
                            "--name", "noseed", "--out", os.path.join(self.tmp.name, "x.json"))
        self.assertEqual(result.returncode, 2)
        self.assertIn("SETTING-sSEED", result.stderr)


if __name__ == "__main__":
    unittest.main()
