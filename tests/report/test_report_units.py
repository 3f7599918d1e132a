"""Unit tests of the report's readers and statistics against hand-computed answers."""
import json
import os
import sys
import tempfile
import unittest

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts"))

import synthetic  # noqa: E402
from report import landing, percentiles, vtp  # noqa: E402
from report.csvio import read_table  # noqa: E402
from report.errors import BadInput  # noqa: E402
from report.run_data import Run  # noqa: E402


class Percentiles(unittest.TestCase):
    def test_weighted_as_the_instrument(self):
        # Masses 1:1:1:8 at 0.1..0.4: c = 0.5/11, 1.5/11, 2.5/11, 7/11 (dem/instruments).
        v, m = [0.4, 0.1, 0.3, 0.2], [8.0, 1.0, 1.0, 1.0]
        self.assertAlmostEqual(percentiles.weighted_percentile(v, m, 0.5),
                               0.3 + 0.1 * (5.5 - 2.5) / (7.0 - 2.5), places=12)
        self.assertEqual(percentiles.weighted_percentile(v, m, 0.01), 0.1)
        self.assertEqual(percentiles.weighted_percentile(v, m, 0.99), 0.4)

    def test_equal_masses_median(self):
        self.assertAlmostEqual(percentiles.weighted_percentile([3, 1, 2, 4], [1] * 4, 0.5), 2.5)

    def test_binned(self):
        # 1, 2, 1 kg in [0, 1), [1, 2), [2, 3): the median is 1.5, 25 % at 1.0.
        low, high, m = [0.0, 1.0, 2.0], [1.0, 2.0, 3.0], [1.0, 2.0, 1.0]
        self.assertAlmostEqual(percentiles.binned_percentile(low, high, m, 0.5), 1.5)
        self.assertAlmostEqual(percentiles.binned_percentile(low, high, m, 0.25), 1.0)
        # Empty bins before, between and after the mass change nothing.
        low, high = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0], [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
        m = [0.0, 1.0, 0.0, 2.0, 1.0, 0.0]
        self.assertAlmostEqual(percentiles.binned_percentile(low, high, m, 0.5), 3.5)
        self.assertAlmostEqual(percentiles.binned_percentile(low, high, m, 0.125), 1.5)
        self.assertAlmostEqual(percentiles.binned_percentile(low, high, m, 0.875), 4.5)


class Readers(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def test_vtp_round_trip(self):
        path = os.path.join(self.dir, "particles_1.vtp")
        pts = synthetic.snapshot_points()
        synthetic.write_vtp(path, pts)
        self.assertEqual(vtp.number_of_points(path), len(pts))
        points, diameters = vtp.read_particles(path)
        np.testing.assert_array_equal(points, pts)
        np.testing.assert_array_equal(diameters, np.full(len(pts), 0.01))

    def test_vtp_ascii(self):
        path = os.path.join(self.dir, "particles_2.vtp")
        with open(path, "w") as f:
            f.write('<?xml version="1.0"?>\n<VTKFile type="PolyData" version="0.1" '
                    'byte_order="LittleEndian"><PolyData><Piece NumberOfPoints="2" '
                    'NumberOfVerts="0"><PointData><DataArray type="Float32" Name="diameter" '
                    'format="ascii">0.5 0.25</DataArray></PointData><Points><DataArray '
                    'type="Float32" NumberOfComponents="3" format="ascii">1 2 3 4 5 6'
                    '</DataArray></Points></Piece></PolyData></VTKFile>\n')
        points, diameters = vtp.read_particles(path)
        np.testing.assert_array_equal(points, [[1, 2, 3], [4, 5, 6]])
        np.testing.assert_array_equal(diameters, [0.5, 0.25])

    def test_truncated_vtp_names_the_file(self):
        path = os.path.join(self.dir, "particles_3.vtp")
        synthetic.write_vtp(path, synthetic.snapshot_points())
        with open(path, "rb") as f:
            data = f.read()
        with open(path, "wb") as f:
            f.write(data[:-500])
        with self.assertRaisesRegex(BadInput, "particles_3.vtp.*truncated"):
            vtp.read_particles(path)

    def test_csv_errors_name_file_and_line(self):
        path = os.path.join(self.dir, "frames.csv")
        with open(path, "w") as f:
            f.write("time_s,width_m\n0.1,0.2\n0.2,abc\n")
        with self.assertRaisesRegex(BadInput, r"frames.csv: line 3: expected a number, found 'abc'"):
            read_table(path)
        with open(path, "w") as f:
            f.write("time_s,width_m\n0.1\n")
        with self.assertRaisesRegex(BadInput, r"frames.csv: line 2: expected 2 values, found 1"):
            read_table(path)
        with open(path, "w") as f:
            f.write("time_s,width_m\n0.1,nan\n")
        t = read_table(path, ("time_s",))
        self.assertTrue(np.isnan(t["width_m"][0]))
        with self.assertRaisesRegex(BadInput, "expected columns mass_kg"):
            read_table(path, ("mass_kg",))

    def test_run_parameters_from_summary_not_folder(self):
        folder = synthetic.make_run(os.path.join(self.dir, "nagoya3_47.4"), case="onethird-scale",
                                    tilt=49.3, with_vtp=False)
        run = Run(folder)
        self.assertEqual(run.case_name, "onethird-scale")
        self.assertEqual(run.tilt_angle_deg, 49.3)
        self.assertEqual(run.parameters["rotation_speed_rpm"], 13.4)
        self.assertEqual(run.parameters["mass_flow_kg_per_s"], 60.2)
        self.assertEqual(sorted(run.piv), ["outletPIV"])
        self.assertEqual(sorted(run.width), ["flowWidth"])
        self.assertEqual(run.rod_bands["rod0"]["band_m"], [0.30, 0.45, 0.60])

    def test_dead_run_is_not_listed_as_running(self):
        import fcntl
        folder = synthetic.make_run(os.path.join(self.dir, "dead"), with_instruments=False)
        path = os.path.join(folder, "summary.json")
        with open(path) as f:
            s = json.load(f)
        s["status"] = "running"
        with open(path, "w") as f:
            json.dump(s, f)
        self.assertEqual(Run(folder).summary["status"], "stopped (no process)")
        fd = os.open(folder, os.O_RDONLY)  # a live `burden run` holds this lock
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
            self.assertEqual(Run(folder).summary["status"], "running")
        finally:
            os.close(fd)

    def test_charging_matrix_of_several_tilts_has_no_single_tilt(self):
        folder = synthetic.make_run(os.path.join(self.dir, "m"), with_instruments=False)
        path = os.path.join(folder, "summary.json")
        with open(path) as f:
            s = json.load(f)
        s["charging"]["tilt_angle_deg"] = [51.1, 47.4]
        with open(path, "w") as f:
            json.dump(s, f)
        run = Run(folder)
        self.assertIsNone(run.tilt_angle_deg)
        self.assertTrue(any("lists 2 values" in n for n in run.notes))

    def test_landing_class_statistics(self):
        dx = synthetic.LANDING_BIN_M
        for with_records in (False, True):
            folder = synthetic.make_run(os.path.join(self.dir, f"r{with_records}"),
                                        with_vtp=False, with_records=with_records)
            stats = landing.class_statistics(landing.distribution(Run(folder)))
            self.assertEqual(sorted(stats), [0.005, 0.01, 0.02])
            for k, d in enumerate(sorted(stats)):
                # 1, 2, 1 kg in bins 5+3k .. 7+3k: mean and median at the middle of bin 6+3k.
                middle = dx * (6 + 3 * k + 0.5)
                self.assertAlmostEqual(stats[d]["mass_kg"], 4.0)
                self.assertAlmostEqual(stats[d]["mean_radius_m"], middle, places=12)
                self.assertAlmostEqual(stats[d]["band_m"][1], middle, places=12)
                if with_records:
                    # Exact: 2.275 % lies below the first record's c = 1/8 (the out-of-domain
                    # record is not a landing), so it is that record's radius.
                    self.assertAlmostEqual(stats[d]["band_m"][0], middle - dx, places=12)
                else:
                    # Binned: 2.275 % of 4 kg is 0.091 kg into the first bin (1 kg over dx).
                    self.assertAlmostEqual(stats[d]["band_m"][0],
                                           middle - 1.5 * dx + 0.091 * dx, places=12)


if __name__ == "__main__":
    unittest.main()
