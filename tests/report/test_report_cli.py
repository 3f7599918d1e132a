"""`burden_report.py report` and `compare` on synthetic runs: plots written, tables and
validation.json hold the right numbers, compare's shifts equal the synthetic ones, bad input
exits with 2 naming the file."""
import json
import os
import re
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import synthetic  # noqa: E402

# Table 3 of the report (as in scripts/report/reference_data.json).
MEASURED = {"51.1": 3.11, "49.3": 3.13, "47.4": 3.21}
BURDEN = {"51.1": 3.20, "49.3": 3.08, "47.4": 3.30}


def run_script(*args):
    return subprocess.run([sys.executable, synthetic.SCRIPT, *args], capture_output=True,
                          text=True, timeout=120)


def read_outputs(folder, stem):
    """(STEM.json parsed, STEM.md's text) of a report's output folder."""
    with open(os.path.join(folder, stem + ".json")) as f:
        data = json.load(f)
    with open(os.path.join(folder, stem + ".md")) as f:
        return data, f.read()


def table_row(markdown, first_cell):
    for line in markdown.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells and cells[0] == first_cell:
            return cells
    raise AssertionError(f"no table row '{first_cell}'")


class Report(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        d = cls.tmp.name
        # Folder names deliberately say nothing (or the wrong thing) about the case and tilt.
        cls.runs = [synthetic.make_run(os.path.join(d, "run_a"), tilt=51.1,
                                       surface_v=BURDEN["51.1"], width_m=0.195),
                    synthetic.make_run(os.path.join(d, "nagoya3"), tilt=49.3,
                                       surface_v=BURDEN["49.3"], with_vtp=False),
                    synthetic.make_run(os.path.join(d, "tilt_51.1"), tilt=47.4,
                                       surface_v=BURDEN["47.4"],
                                       rod_band_m=(0.33, 0.46, 0.57)),
                    synthetic.make_run(os.path.join(d, "rig"), case="nagoya3", tilt=51.1,
                                       surface_v=4.5, mean_v=4.8, with_instruments=False)]
        cls.out = os.path.join(d, "out")
        cls.vjson, cls.vmd = os.path.join(d, "v", "validation.json"), os.path.join(d, "v.md")
        cls.result = run_script("report", *cls.runs, "--out", cls.out, "--validation",
                                cls.vjson, "--validation-md", cls.vmd)
        with open(os.path.join(cls.out, "report.md")) as f:
            cls.report = f.read()

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_exit_ok(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)

    def test_plots_exist_and_are_linked(self):
        for name in ("discharge_velocity.png", "rod_onethird-scale_rod0.png",
                     "rod_nagoya3_rod0.png", "trajectory_band.png", "landing_distribution.png",
                     "mass_flow.png"):
            path = os.path.join(self.out, name)
            self.assertTrue(os.path.isfile(path), name)
            with open(path, "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n", name)
            self.assertGreater(os.path.getsize(path), 1000, name)
            self.assertIn(f"]({name})", self.report)

    def test_headline_errors_against_table_3(self):
        sections = re.split(r"^## ", self.report, flags=re.M)
        for tilt, v in BURDEN.items():
            section = next(s for s in sections if s.startswith(f"onethird-scale {tilt}°"))
            row = table_row(section, "discharge velocity, surface (camera side) [m/s]")
            error = 100.0 * (v - MEASURED[tilt]) / MEASURED[tilt]
            self.assertEqual(row[1:4], [f"{v:.3f}", f"{MEASURED[tilt]:.3f}", f"{error:+.2f}"])
        rig_51 = next(s for s in sections if s.startswith("onethird-scale 51.1°"))
        self.assertEqual(table_row(rig_51, "flow width at the outlet [mm]")[1:5],
                         ["195.0", "191.0", f"{100 * (0.195 - 0.191) / 0.191:+.2f}", "187.0"])
        rig_47 = next(s for s in sections if s.startswith("onethird-scale 47.4°"))
        row = table_row(rig_47, "rod 'rod0' band 2.275 / 50 / 97.725 % [mm]")
        self.assertEqual(row[1:4], ["330.0 / 460.0 / 570.0", "300 / – / 600",
                                    f"{10.0:+.2f} / – / {-5.0:+.2f}"])

    def test_missing_pieces_are_noted(self):
        self.assertRegex(self.report, r"nagoya3 51.1°: no instrument output")
        self.assertRegex(self.report, r"no particle snapshot in VTK/")

    def test_validation_json(self):
        with open(self.vjson) as f:
            v = json.load(f)
        self.assertEqual(v["discharge_velocity_m_per_s"], BURDEN)
        for tilt, value in BURDEN.items():
            self.assertAlmostEqual(v["discharge_velocity_error_percent"][tilt],
                                   100.0 * (value - MEASURED[tilt]) / MEASURED[tilt], places=9)
        self.assertEqual(v["flow_width_m"], {"51.1": 0.195})
        self.assertAlmostEqual(v["flow_width_error_percent"]["51.1"], 100 * 0.004 / 0.191)
        self.assertEqual(v["nagoya_velocity_m_per_s"], 4.8)
        self.assertEqual(v["nagoya_surface_velocity_m_per_s"], 4.5)
        self.assertAlmostEqual(v["nagoya_velocity_error_percent"], 100 * 0.05 / 4.75)
        self.assertEqual(v["rod_band_47_4_m"], [0.33, 0.46, 0.57])
        self.assertAlmostEqual(v["rod_band_47_4_error_percent"]["p2_275"], 10.0)
        self.assertAlmostEqual(v["rod_band_47_4_error_percent"]["p97_725"], -5.0)
        self.assertEqual(v["runs"]["nagoya3 51.1"], os.path.normpath(self.runs[3]))
        self.assertEqual(v["runs"]["onethird-scale 49.3"], os.path.normpath(self.runs[1]))
        self.assertEqual(v["missing"], [])

    def test_validation_markdown_side_by_side(self):
        with open(self.vmd) as f:
            md = f.read()
        self.assertEqual(table_row(md, "measured (PIV, surface)")[1:], ["3.11", "3.13", "3.21"])
        self.assertEqual(table_row(md, "report's DEM")[1:], ["3.02", "3.15", "3.26"])
        self.assertEqual(table_row(md, "burden (surface, camera side)")[1:],
                         [f"{BURDEN[t]:.2f} ({100 * (BURDEN[t] - MEASURED[t]) / MEASURED[t]:+.1f} %)"
                          for t in ("51.1", "49.3", "47.4")])


class ValidationModels(unittest.TestCase):
    """Runs of two contact models: the linear eq. (4) is the primary set, Hertz the variant;
    the case set is "full" only when every run feeds all of Table 1 for a whole rotation."""
    FULL_CASE = ("[contact]\nnormal = \"hertz\"\n[charging]\nrotations = 1.0\n"
                 "[feed.sizes]\ndiameters_mm = [5.0, 7.5, 9.5, 10.5, 12.5, 15.0, 17.5, 20.0]\n")
    LINEAR = {"51.1": 3.05, "47.4": 3.25}
    HERTZ = {"51.1": 3.08, "49.3": 3.16}

    def validate(self, case_toml, name):
        d = os.path.join(self.tmp.name, name)
        runs = [synthetic.make_run(os.path.join(d, f"lin-{t}"), tilt=float(t), surface_v=v,
                                   overrides=["contact.normal=linear",
                                              "contact.normal_stiffness_N_per_m=1.1e4"],
                                   case_toml=case_toml, fraction_of_feed=0.97,
                                   with_vtp=False)
                for t, v in self.LINEAR.items()]
        runs += [synthetic.make_run(os.path.join(d, f"hertz-{t}"), tilt=float(t), surface_v=v,
                                    case_toml=case_toml, with_vtp=False)
                 for t, v in self.HERTZ.items()]
        return self.report(d, runs)

    def report(self, d, runs):
        """(validation.json parsed, validation.md's text) of `burden report` over runs."""
        vjson, vmd = os.path.join(d, "v.json"), os.path.join(d, "v.md")
        result = run_script("report", *runs, "--out", os.path.join(d, "report"),
                            "--validation", vjson, "--validation-md", vmd)
        self.assertEqual(result.returncode, 0, result.stderr)
        with open(vjson) as f, open(vmd) as g:
            return json.load(f), g.read()

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_linear_is_primary_hertz_the_variant(self):
        v, md = self.validate(self.FULL_CASE, "full")
        self.assertEqual(v["contact_model"], "linear")
        self.assertEqual(v["case_set"], "full")
        self.assertEqual(v["discharge_velocity_m_per_s"],
                         {"51.1": 3.05, "49.3": None, "47.4": 3.25})
        self.assertIn("onethird-scale 49.3", v["missing"])
        hertz = v["variants"]["hertz"]
        self.assertEqual(hertz["discharge_velocity_m_per_s"],
                         {"51.1": 3.08, "49.3": 3.16, "47.4": None})
        self.assertAlmostEqual(hertz["discharge_velocity_error_percent"]["49.3"],
                               100 * (3.16 - 3.13) / 3.13)
        self.assertEqual(v["outlet_fraction_of_feed"], {"51.1": 0.97, "47.4": 0.97})
        self.assertEqual(hertz["outlet_fraction_of_feed"], {"51.1": None, "49.3": None})
        self.assertEqual(table_row(md, "burden, linear, eq. (4) (primary)")[1:],
                         ["3.05 (-1.9 %)", "– (no run)", "3.25 (+1.2 %)"])
        self.assertEqual(table_row(md, "burden, Hertz-Mindlin (variant)")[1:],
                         ["3.08 (-1.0 %)", "3.16 (+1.0 %)", "– (no run)"])

    def test_bands_from_one_at_a_time_runs_and_the_band_rods(self):
        d = os.path.join(self.tmp.name, "bands")
        linear = ["contact.normal=linear", "contact.normal_stiffness_N_per_m=1.1e4"]

        def run(name, tilt, v, moved=(), **kw):
            return synthetic.make_run(os.path.join(d, name), tilt=tilt, surface_v=v,
                                      overrides=linear + list(moved), case_toml=self.FULL_CASE,
                                      with_vtp=False, **kw)
        runs = [run("lin-51.1", 51.1, 3.05),
                run("lin-47.4", 47.4, 3.25, extra_rods=[("rod0_band_lo", (0.25, 0.40, 0.55)),
                                                        ("rod0_band_hi", (0.35, 0.52, 0.58))]),
                run("long", 51.1, 3.20, ["furnace.chute.length_m=1.5"]),
                run("short", 51.1, 3.00, ["furnace.chute.length_m=1.2"]),
                run("fast-feed", 51.1, 3.08, ["feed.drop_height_m=0.42",
                                              "charging.rotations=0.62533"])]
        v, _ = self.report(d, runs)
        # The validation's own plot (Table 3, predictions, the band as a bar) is written.
        self.assertTrue(os.path.isfile(os.path.join(d, "report", "validation_velocity.png")))
        # The band runs are not predictions: the 51.1 point is the one run without a move.
        self.assertEqual(v["discharge_velocity_m_per_s"]["51.1"], 3.05)
        self.assertEqual(v["case_set"], "full")  # though the band runs stop early
        self.assertEqual(v["bands"]["discharge_velocity_m_per_s"], {"51.1": [3.00, 3.20]})
        self.assertEqual(v["bands_by_assumption"]["discharge_velocity_m_per_s"]["51.1"],
                         {"chute length": [3.00, 3.20],
                          "entry speed (feeder drop)": [3.05, 3.08]})
        self.assertEqual(v["dominant_assumption"]["discharge_velocity_m_per_s"]["51.1"],
                         "chute length")
        self.assertTrue(v["measured_inside_band"]["discharge_velocity_m_per_s"]["51.1"])
        # Every synthetic run has a 0.2 m flow width: a band of zero width misses 0.191 m.
        self.assertEqual(v["bands"]["flow_width_m"], {"51.1": [0.2, 0.2]})
        self.assertFalse(v["measured_inside_band"]["flow_width_m"]["51.1"])
        self.assertEqual(v["bands"]["rod_band_47_4_m"],
                         [[0.25, 0.35], [0.40, 0.52], [0.55, 0.60]])
        self.assertEqual(v["dominant_assumption"]["rod_band_47_4_m"], ["rod height"] * 3)
        self.assertEqual(v["measured_inside_band"]["rod_band_47_4_m"], [True, None, True])
        self.assertEqual(sorted(v["band_runs"].values()),
                         ["chute length", "chute length", "entry speed (feeder drop)"])

    def test_nagoya_band_runs_give_the_nagoya_velocity_its_band(self):
        # Nagoya's band runs (scripts/run-validation-full, band-nagoya-*) stop at 4.0 s; each
        # moves one assumption of the Nagoya case and widens only the Nagoya velocity's band.
        d = os.path.join(self.tmp.name, "nagoya-bands")
        linear = ["contact.normal=linear", "contact.normal_stiffness_N_per_m=1.1e4"]

        def run(name, mean_v, moved=()):
            return synthetic.make_run(os.path.join(d, name), case="nagoya3", tilt=51.1,
                                      surface_v=mean_v + 0.15, mean_v=mean_v,
                                      overrides=linear + list(moved), case_toml=self.FULL_CASE,
                                      with_instruments=False)
        runs = [synthetic.make_run(os.path.join(d, "lin-51.1"), tilt=51.1, surface_v=3.05,
                                   overrides=linear, case_toml=self.FULL_CASE, with_vtp=False),
                run("nagoya-lin-51.1", 5.00),
                run("short", 4.66, ["furnace.chute.length_m=3.5", "simulation.end_time_s=4.0"]),
                run("long", 5.10, ["furnace.chute.length_m=4.5", "simulation.end_time_s=4.0"]),
                run("slow-feed", 4.98, ["feed.drop_height_m=0.55", "simulation.end_time_s=4.0"])]
        v, _ = self.report(d, runs)
        self.assertEqual(v["nagoya_velocity_m_per_s"], 5.00)  # the run without a move
        self.assertEqual(v["bands"]["nagoya_velocity_m_per_s"], [4.66, 5.10])
        self.assertEqual(v["bands_by_assumption"]["nagoya_velocity_m_per_s"],
                         {"chute length": [4.66, 5.10],
                          "entry speed (feeder drop)": [4.98, 5.00]})
        self.assertEqual(v["dominant_assumption"]["nagoya_velocity_m_per_s"], "chute length")
        self.assertTrue(v["measured_inside_band"]["nagoya_velocity_m_per_s"])  # 4.75 m/s
        # The rig's numbers have no band run here, so no band.
        self.assertNotIn("discharge_velocity_m_per_s", v["bands"])

    def test_the_long_axis_width_is_shown_beside_the_compared_one(self):
        d = os.path.join(self.tmp.name, "long-axis")
        run = synthetic.make_run(os.path.join(d, "lin-51.1"), tilt=51.1, surface_v=3.1,
                                 width_m=0.144, overrides=["contact.normal=linear"],
                                 case_toml=self.FULL_CASE, with_vtp=False)
        older = synthetic.make_run(os.path.join(d, "hertz-51.1"), tilt=51.1, surface_v=3.1,
                                   width_m=0.145, case_toml=self.FULL_CASE, with_vtp=False)
        path = os.path.join(run, "summary.json")
        with open(path) as f:
            summary = json.load(f)
        summary["outlet"]["flow_width_long_axis_m"] = 0.188
        with open(path, "w") as f:
            json.dump(summary, f)
        v, md = self.report(d, [run, older])
        self.assertEqual(v["flow_width_m"]["51.1"], 0.144)          # the compared reading
        self.assertEqual(v["flow_width_long_axis_m"]["51.1"], 0.188)
        self.assertAlmostEqual(v["flow_width_long_axis_error_percent"]["51.1"],
                               100 * (0.188 - 0.191) / 0.191)
        self.assertNotIn("flow_width_long_axis_m", v["bands"])       # not judged, no band
        # The synthetic run's frames.csv has no long-axis column: not measured, said so.
        self.assertIsNone(v["variants"]["hertz"]["flow_width_long_axis_m"]["51.1"])
        self.assertEqual(table_row(md, "51.1")[-2:],
                         ["188.0 (-1.6 %)", "– (run made before the long axis)"])

    def test_a_band_no_assumption_widens_is_named_so(self):
        # Band rods that cross exactly where the rod does: the rod-height span is zero.
        d = os.path.join(self.tmp.name, "flat")
        run = synthetic.make_run(os.path.join(d, "lin-47.4"), tilt=47.4, surface_v=3.25,
                                 overrides=["contact.normal=linear"], case_toml=self.FULL_CASE,
                                 with_vtp=False,
                                 extra_rods=[("rod0_band_lo", (0.30, 0.45, 0.60)),
                                             ("rod0_band_hi", (0.30, 0.45, 0.60))])
        _, md = self.report(d, [run])
        for percentile, mm in (("2.275 %", 300), ("50 %", 450), ("97.725 %", 600)):
            row = table_row(md, f"rod 0°, 47.4° {percentile} [mm]")
            self.assertEqual(row[2], f"[{mm}, {mm}]")
            self.assertEqual(row[-1], "– (no assumption moves it)")

    def test_reduced_sizes_or_a_part_rotation_are_not_the_full_set(self):
        for name, text in (("sizes", self.FULL_CASE.replace("5.0, 7.5, 9.5, ", "")),
                           ("rotation", self.FULL_CASE.replace("rotations = 1.0",
                                                               "rotations = 0.33"))):
            v, _ = self.validate(text, name)
            self.assertEqual(v["case_set"], "reduced", name)


class Compare(unittest.TestCase):
    BAND_A = (0.30, 0.45, 0.60)
    ROD_SHIFT = (0.012, -0.020, 0.031)
    LINE_SHIFT = (0.005, 0.010, -0.015)
    LANDING_SHIFT_BINS = 2

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        d = cls.tmp.name
        a = synthetic.make_run(os.path.join(d, "gas_off"), surface_v=3.1)
        b = synthetic.make_run(os.path.join(d, "gas_on"), surface_v=3.0,
                               rod_band_m=[x + s for x, s in zip(cls.BAND_A, cls.ROD_SHIFT)],
                               band_shift_m=cls.LINE_SHIFT,
                               landing_shift_bins=cls.LANDING_SHIFT_BINS)
        cls.out = os.path.join(d, "cmp")
        cls.result = run_script("compare", a, b, "--out", cls.out)
        cls.diff, cls.md = read_outputs(cls.out, "compare")

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_exit_and_plots(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        for name in ("discharge_velocity.png", "rod_rod0.png", "trajectory_band.png",
                     "landing_distribution.png", "mass_flow.png"):
            self.assertGreater(os.path.getsize(os.path.join(self.out, name)), 1000, name)

    def test_rod_percentile_shifts(self):
        (rod,) = self.diff["rods"]
        shifts = [rod["shift_m"][p] for p in ("p2_275", "p50", "p97_725")]
        for got, want in zip(shifts, self.ROD_SHIFT):
            self.assertAlmostEqual(got, want, places=12)
        rows = [line for line in self.md.splitlines() if line.startswith("| rod0 |")]
        self.assertEqual([r.split("|")[-2].strip() for r in rows],
                         [f"{1e3 * s:+.1f}" for s in self.ROD_SHIFT])

    def test_trajectory_line_shifts(self):
        self.assertEqual(len(self.diff["trajectory"]), len(synthetic.PLANE_DEPTHS_M))
        for plane in self.diff["trajectory"]:
            for line, want in zip(("lower", "main", "upper"), self.LINE_SHIFT):
                self.assertAlmostEqual(plane[line]["shift_m"], want, places=12)

    def test_landing_shift_per_size_class(self):
        classes = self.diff["landing_classes"]
        self.assertEqual([c["diameter_m"] for c in classes], [0.005, 0.01, 0.02])
        want = self.LANDING_SHIFT_BINS * synthetic.LANDING_BIN_M
        for c in classes:
            self.assertAlmostEqual(c["mean_radius_m"]["shift_m"], want, places=12)
            for p in ("p2_275", "p50", "p97_725"):
                self.assertAlmostEqual(c["band_m"]["shift_m"][p], want, places=12)
            self.assertAlmostEqual(c["mass_fraction"]["a"], 1.0 / 3.0, places=12)

    def test_headline_difference(self):
        (v,) = [h for h in self.diff["headline"] if h["quantity"] == "surface_velocity_m_per_s"]
        self.assertAlmostEqual(v["b_minus_a"], -0.1, places=12)


class BadInput(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.run = synthetic.make_run(os.path.join(self.tmp.name, "r"), with_vtp=False)

    def tearDown(self):
        self.tmp.cleanup()

    def expect_exit_2(self, fragment, *args):
        r = run_script(*args) if args else run_script("report", self.run, "--out",
                                                      os.path.join(self.tmp.name, "o"))
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        self.assertIn(fragment, r.stderr)

    def test_malformed_summary(self):
        path = os.path.join(self.run, "summary.json")
        with open(path, "w") as f:
            f.write('{"outlet": {"surface_velocity_m_per_s": 3.1,}')
        self.expect_exit_2(path)

    def test_malformed_csv_and_rods(self):
        frames = synthetic.instrument(self.run, "outletPIV", "0.25", "frames.csv")
        with open(frames, "a") as f:
            f.write("0.3,0,1,1,fast,1,1,1,1\n")
        self.expect_exit_2(f"{frames}: line 6: expected a number, found 'fast'")
        os.remove(frames)
        path = os.path.join(self.run, "summary.json")
        with open(path) as f:
            s = json.load(f)
        s["rods"][0]["band_m"] = [0.3, 0.4]
        with open(path, "w") as f:
            json.dump(s, f)
        self.expect_exit_2(f"{path}: key 'rods[0].band_m'")

    def test_missing_summary_in_compare(self):
        other = os.path.join(self.tmp.name, "empty")
        os.makedirs(other)
        self.expect_exit_2(os.path.join(other, "summary.json"), "compare", self.run, other,
                           "--out", os.path.join(self.tmp.name, "c"))


if __name__ == "__main__":
    unittest.main()
