"""`burden compare` per size class (issue 11): on synthetic runs whose classes land and hit the
rod with known, different shifts, the one-row-per-class table and compare.json give exactly
those shifts, a class of only one run is named in the notes, and the per-class plot is
written and linked."""
import json
import os
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import synthetic  # noqa: E402
from test_report_cli import run_script, table_row  # noqa: E402

BIN = synthetic.LANDING_BIN_M
# First landing bin of each class (1, 2, 1 kg in three bins from there): B moves each class
# by another number of bins; 25 mm lands only in A, 15 mm only in B.
LANDING_A = {5: 4, 10: 8, 20: 12, 25: 16}
LANDING_B = {5: 5, 10: 10, 15: 12, 20: 15}
# Rod impacts per class (positions from the wall end, masses 1, 2, 1 kg): B shifted per class;
# 15 mm hits the rod only in B.
ROD_A = {5: 0.30, 10: 0.40, 20: 0.50}
ROD_B = {5: 0.31, 10: 0.38, 15: 0.45, 20: 0.53}
BOTH = (5, 10, 20)


def write_landing(run, first_bins, records=True):
    """radial.csv with a mass column per class (and records.csv with one particle per bin
    centre) for classes {d_mm: first bin}; replaces what synthetic.make_run wrote."""
    masses = {d: [0.0] * synthetic.LANDING_BINS for d in first_bins}
    for d, first in first_bins.items():
        masses[d][first:first + 3] = (1.0, 2.0, 1.0)
    rows = []
    for b in range(synthetic.LANDING_BINS):
        m = [masses[d][b] for d in first_bins]
        rows.append([BIN * b, BIN * (b + 1), sum(m), sum(m) / (4.0 * len(first_bins)),
                     int(4 * sum(m)), 0.01, 0.01] + m)
    synthetic.write_csv(synthetic.instrument(run, "landing", "0.6", "radial.csv"),
                        ["from_m", "to_m", "mass_kg", "mass_fraction", "count",
                         "mean_diameter_m", "harmonic_mean_diameter_m"]
                        + [f"mass_d{d:g}mm_kg" for d in first_bins], rows)
    path = synthetic.instrument(run, "stockLine", "0.6", "records.csv")
    if not records:
        os.remove(path)
        return
    particles = [(d, BIN * (b + 0.5), m) for d in first_bins
                 for b, m in enumerate(masses[d]) if m > 0]
    synthetic.write_csv(path, synthetic.RECORD_HEADER,
                        [[0.7, k, "landed", 0.8 * r, 0.6 * r, 0.0, d / 2000.0, m, 0.0, 0.0, -1.0,
                          0.1, 0] for k, (d, r, m) in enumerate(particles)])


def write_impacts(run, positions, diameters=True, bad_diameter=None):
    """rod0's impacts.csv: per class {d_mm: position} three impacts at position − 0.05, at
    position and at position + 0.05 of 1, 2, 1 kg (so the class's 2.275 / 50 / 97.725 % lie
    there exactly)."""
    header = ["time_s", "id", "position_from_wall_m", "mass_kg", "diameter_m", "vx_m_per_s",
              "vy_m_per_s", "vz_m_per_s"]
    rows = [[0.5, len(positions) * k + i, x + dx, m, d / 1000.0, 1.0, 0.0, -3.0]
            for k, (d, x) in enumerate(positions.items())
            for i, (dx, m) in enumerate(((-0.05, 1.0), (0.0, 2.0), (0.05, 1.0)))]
    if bad_diameter is not None:
        rows[1][4] = bad_diameter
    if not diameters:
        header.remove("diameter_m")
        rows = [r[:4] + r[5:] for r in rows]
    synthetic.write_csv(synthetic.instrument(run, "rod0", "0.5", "impacts.csv"), header, rows)


def make_pair(folder, records=True, diameters=True, bad_diameter=None):
    a = synthetic.make_run(os.path.join(folder, "gas_off"), with_vtp=False)
    b = synthetic.make_run(os.path.join(folder, "gas_on"), with_vtp=False)
    for run, first_bins, rod in ((a, LANDING_A, ROD_A), (b, LANDING_B, ROD_B)):
        write_landing(run, first_bins, records)
        write_impacts(run, rod, diameters, bad_diameter if run == b else None)
    return a, b


def compare(a, b, out):
    result = run_script("compare", a, b, "--out", out)
    if result.returncode != 0:
        return result, None, None
    with open(os.path.join(out, "compare.json")) as f:
        diff = json.load(f)
    with open(os.path.join(out, "compare.md")) as f:
        md = f.read()
    return result, diff, md


class PerClassTable(unittest.TestCase):
    RECORDS = True  # exact statistics from the stock-line records (else radial.csv's bins)

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        a, b = make_pair(cls.tmp.name, records=cls.RECORDS)
        cls.out = os.path.join(cls.tmp.name, "cmp")
        cls.result, cls.diff, cls.md = compare(a, b, cls.out)
        if cls.diff:
            cls.rows = {round(r["diameter_m"] * 1e3, 6): r for r in cls.diff["size_classes"]}

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def setUp(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)

    def test_a_row_per_class_of_either_run(self):
        self.assertEqual(sorted(self.rows), [5, 10, 15, 20, 25])
        self.assertEqual([c["diameter_m"] for c in self.diff["landing_classes"]],
                         [d / 1000.0 for d in BOTH])

    def test_landing_shift_per_class_equals_the_synthetic_one(self):
        for d in BOTH:
            want = BIN * (LANDING_B[d] - LANDING_A[d])
            land = self.rows[d]["landing"]
            self.assertAlmostEqual(land["mean_radius_m"]["shift_m"], want, places=12, msg=d)
            for p in ("p2_275", "p50", "p97_725"):
                self.assertAlmostEqual(land["band_m"]["shift_m"][p], want, places=12, msg=d)
            self.assertAlmostEqual(land["mass_fraction"]["a"], 0.25, places=12)
            row = table_row(self.md, f"{d:.1f}")
            self.assertEqual(row[4], " / ".join([f"{1e3 * want:+.1f}"] * 3), row)
            self.assertEqual(row[6], f"{1e3 * want:+.1f}", row)
            self.assertEqual(row[1], "25.0 / 25.0", row)

    def test_landing_band_of_a_and_b(self):
        for d in BOTH:
            row = table_row(self.md, f"{d:.1f}")
            for cell, first in ((row[2], LANDING_A[d]), (row[3], LANDING_B[d])):
                band = " / ".join(f"{BIN * (first + k + 0.5):.4f}" for k in range(3))
                if self.RECORDS:
                    self.assertEqual(cell, f"{band} (n = 3)")
                else:  # bins: mass spread over each bin, no per-class count
                    self.assertNotIn("n =", cell)

    def test_rod_band_per_class(self):
        for d in BOTH:
            rod = self.rows[d]["rods"]["rod0"]
            want = ROD_B[d] - ROD_A[d]
            for p in ("p2_275", "p50", "p97_725"):
                self.assertAlmostEqual(rod["band_m"]["shift_m"][p], want, places=12, msg=d)
            self.assertEqual(rod["band_m"]["a"][1], ROD_A[d])
            self.assertEqual(rod["impacts"], {"a": 3, "b": 3})
            row = table_row(self.md, f"{d:.1f}")
            self.assertEqual(row[7], " / ".join(f"{1e3 * (ROD_A[d] + dx):.1f}"
                                                for dx in (-0.05, 0.0, 0.05)) + " (n = 3)")
            self.assertEqual(row[9], " / ".join([f"{1e3 * want:+.1f}"] * 3), row)

    def test_a_class_of_one_run_is_named_and_left_blank(self):
        notes = self.md[self.md.index("## Notes"):]
        self.assertIn("size class 25 mm is only in run A", notes)
        self.assertIn("size class 15 mm is only in run B", notes)
        self.assertIn("rod 'rod0': size class 15 mm hit it only in run B", notes)
        row = table_row(self.md, "15.0")
        self.assertEqual(row[2], "– / – / –")
        self.assertEqual(row[4], "– / – / –")
        self.assertEqual(row[7], "– / – / –")
        self.assertIsNone(self.rows[15]["landing"]["mean_radius_m"]["shift_m"])
        self.assertEqual((self.rows[25]["in_a"], self.rows[25]["in_b"]), (True, False))

    def test_plot_written_and_linked(self):
        path = os.path.join(self.out, "size_classes.png")
        with open(path, "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
        self.assertGreater(os.path.getsize(path), 1000)
        self.assertIn("](size_classes.png)", self.md)


class PerClassTableFromBins(PerClassTable):
    RECORDS = False


class PerClassInput(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.tmp.cleanup()

    def test_impacts_without_diameters_are_noted(self):
        a, b = make_pair(self.tmp.name, diameters=False)
        result, diff, md = compare(a, b, os.path.join(self.tmp.name, "cmp"))
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertIn("has no diameter_m column; no band per size class", md)
        self.assertTrue(all(not r["rods"] for r in diff["size_classes"]))
        self.assertNotIn("rod 'rod0' A [mm]", md)

    def test_a_run_without_landing_still_compares_the_rod_per_class(self):
        a, b = make_pair(self.tmp.name)
        for name, file in (("landing", "radial.csv"), ("stockLine", "records.csv")):
            os.remove(synthetic.instrument(b, name, "0.6", file))
        result, diff, md = compare(a, b, os.path.join(self.tmp.name, "cmp"))
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertIn("landing distribution missing in B; not compared", md)
        rows = {round(r["diameter_m"] * 1e3, 6): r for r in diff["size_classes"]}
        self.assertEqual(sorted(rows), [5, 10, 15, 20])  # the rod's classes
        self.assertIsNone(rows[10]["landing"])
        self.assertAlmostEqual(rows[10]["rods"]["rod0"]["band_m"]["shift_m"]["p50"],
                               ROD_B[10] - ROD_A[10], places=12)
        self.assertEqual(table_row(md, "10.0")[1:7], ["–"] * 6)
        self.assertIn("](size_classes.png)", md)

    def test_a_diameter_that_is_not_positive_exits_2_naming_the_file(self):
        a, b = make_pair(self.tmp.name, bad_diameter=0.0)
        result, _, _ = compare(a, b, os.path.join(self.tmp.name, "cmp"))
        self.assertEqual(result.returncode, 2, result.stdout + result.stderr)
        path = synthetic.instrument(b, "rod0", "0.5", "impacts.csv")
        self.assertIn(f"{path}: column diameter_m: expected particle diameters > 0, found 0 in "
                      f"data row 2", result.stderr)


if __name__ == "__main__":
    unittest.main()
