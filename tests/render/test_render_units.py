"""burden render without ParaView: the run folder's errors, the instruments' geometry against
the C++ (numbers from a `burden run` of cases/demo), the cameras, the picture checks (they
fail on a blank picture), the APNG writer, the report's still and its landing plot."""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..", "..")
sys.path.insert(0, os.path.join(ROOT, "scripts"))
sys.path.insert(0, os.path.join(ROOT, "tests", "report"))
import picture  # noqa: E402
import synthetic  # noqa: E402
from render import animation, plan, views  # noqa: E402
from render.furnace import Furnace, add, cross, piv_camera  # noqa: E402
from render.run_folder import RunFolder, load_case  # noqa: E402
from report.errors import BadInput  # noqa: E402

RENDER = os.path.join(ROOT, "scripts", "burden_render.py")
DEMO_CASE = os.path.join(ROOT, "cases", "demo", "case.toml")
# What `burden run cases/demo` wrote in summary.json (outlet.piv_camera_*), from the C++.
DEMO_CAMERA = {"piv_camera_position_m": [1.6, 0.0, 1.753471226575219],
               "piv_camera_view_direction": [-0.6279630576493379, -0.0, -0.7782431485260211]}


def make_run(folder, times=(0.0, 0.5, 1.0), summary=None):
    """A `burden run` folder of cases/demo with empty snapshot files (they are not read)."""
    os.makedirs(os.path.join(folder, "VTK"))
    shutil.copyfile(DEMO_CASE, os.path.join(folder, "case.toml"))
    entries = ""
    for k, t in enumerate(times):
        for kind in ("particles", "walls"):
            open(os.path.join(folder, "VTK", f"{kind}_{k}.vtp"), "w").close()
        entries += f'<DataSet timestep="{t}" group="" part="0" file="particles_{k}.vtp"/>\n'
    with open(os.path.join(folder, "VTK", "particles.pvd"), "w") as f:
        f.write(f'<VTKFile type="Collection"><Collection>\n{entries}</Collection></VTKFile>\n')
    with open(os.path.join(folder, "summary.json"), "w") as f:
        json.dump(summary or {"case_name": "demo", "outlet": DEMO_CAMERA, "overrides": []}, f)
    return folder


def render(*args, env=None):
    return subprocess.run([sys.executable, RENDER, *args], capture_output=True, text=True,
                          env=env)


class RunFolderErrors(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp()

    def tearDown(self):
        shutil.rmtree(self.dir)

    def test_missing_folder_exits_2_naming_it(self):
        done = render(os.path.join(self.dir, "nothing"))
        self.assertEqual(done.returncode, 2)
        self.assertIn("nothing: no such run folder", done.stderr)

    def test_folder_without_summary_is_no_run(self):
        done = render(self.dir)
        self.assertEqual(done.returncode, 2)
        self.assertIn("summary.json: missing; not a run folder", done.stderr)

    def test_run_without_snapshots_names_the_collection(self):
        run = make_run(os.path.join(self.dir, "run"))
        os.remove(os.path.join(run, "VTK", "particles.pvd"))
        done = render(run)
        self.assertEqual(done.returncode, 2)
        self.assertIn(os.path.join("VTK", "particles.pvd") + ": no VTK snapshots", done.stderr)

    def test_time_outside_the_snapshots_names_their_range(self):
        done = render(make_run(os.path.join(self.dir, "run")), "--time", "2.5")
        self.assertEqual(done.returncode, 2)
        self.assertIn("--time 2.5: outside the snapshots", done.stderr)
        self.assertIn("0 to 1 s", done.stderr)

    def test_collection_listing_a_missing_file(self):
        run = make_run(os.path.join(self.dir, "run"))
        os.remove(os.path.join(run, "VTK", "particles_1.vtp"))
        with self.assertRaisesRegex(BadInput, "particles_1.vtp, which does not exist"):
            RunFolder(run)

    def test_without_paraview_the_message_names_the_apt_command(self):
        env = dict(os.environ, BURDEN_PVBATCH=os.path.join(self.dir, "no-pvbatch"))
        done = render(make_run(os.path.join(self.dir, "run")), "--out",
                      os.path.join(self.dir, "out"), env=env)
        self.assertEqual(done.returncode, 1)
        self.assertIn("needs ParaView's pvbatch", done.stderr)
        self.assertIn("apt-get install -y --no-install-recommends paraview python3-paraview "
                      "xvfb xauth ffmpeg", done.stderr)


class Geometry(unittest.TestCase):
    def setUp(self):
        self.case = load_case(DEMO_CASE, [])
        self.furnace = Furnace(self.case, DEMO_CASE)

    def test_outlet_centre_lies_on_the_cameras_axis_the_cpp_recorded(self):
        cam = piv_camera({"outlet": DEMO_CAMERA}, self.furnace)
        to_outlet = add(cam["outlet_centre"], cam["position"], -1.0)
        off_axis = cross(to_outlet, cam["direction"])
        self.assertLess(max(abs(x) for x in off_axis), 1e-9)
        self.assertGreater(sum(a * b for a, b in zip(to_outlet, cam["direction"])), 0.5)

    def test_rods_follow_the_insertion_angle_convention(self):
        rods = {r["name"]: r for r in self.furnace.rods()}
        np.testing.assert_allclose(rods["rod0deg"]["wall_end"], [1.6, 0.0, 0.7], atol=1e-12)
        np.testing.assert_allclose(rods["rod0deg"]["tip"], [0.4, 0.0, 0.7], atol=1e-12)
        # 30 deg below the horizontal, 1.2 m long: 1.2 cos 30 inwards, 1.2 sin 30 = 0.6 down.
        np.testing.assert_allclose(rods["rod30deg"]["tip"],
                                   [1.6 - 1.2 * np.cos(np.radians(30)), 0.0, 0.3], atol=1e-12)

    def test_chute_passes_the_camera_when_the_demo_says(self):
        # cases/demo: initial azimuth -92.5 deg, 13.4 rpm: at the camera (0 deg) at 1.15 s.
        self.assertAlmostEqual(self.furnace.camera_passage_s(), 92.5 / (13.4 * 6.0), places=12)

    def test_overrides_are_applied_as_burden_applies_them(self):
        case = load_case(DEMO_CASE, ["rods[1].z_m=0.8", "charging.tilt_angle_deg=47.4",
                                     "contact.normal=hertz"])
        self.assertEqual(case["rods"][1]["z_m"], 0.8)
        self.assertEqual(case["charging"]["tilt_angle_deg"], 47.4)
        self.assertEqual(case["contact"]["normal"], "hertz")
        tilted = Furnace(case, DEMO_CASE).outlet_frame(0.0)["outlet_centre"]
        self.assertNotAlmostEqual(tilted[0], self.furnace.outlet_frame(0.0)["outlet_centre"][0])

    def test_default_time_is_the_snapshot_nearest_the_camera_passage(self):
        with tempfile.TemporaryDirectory() as d:
            run = RunFolder(make_run(os.path.join(d, "run"), times=(0.0, 1.1, 1.2, 1.4)))
            self.assertEqual(plan.choose_times(run, self.furnace), [1.2])  # passage 1.15
            self.assertEqual(plan.choose_times(run, self.furnace, time_s=0.2), [0.0])
            self.assertEqual(plan.choose_times(run, self.furnace, every=True),
                             [0.0, 1.1, 1.2, 1.4])
            short = RunFolder(make_run(os.path.join(d, "short"), times=(0.0, 0.5)))
            self.assertEqual(plan.choose_times(short, self.furnace), [0.5])  # passage later

    def test_parallel_views_project_the_focal_point_to_the_centre(self):
        size = (1440, 900)
        side = views.camera("side", self.furnace, None, size)
        self.assertEqual(views.project(side, size, side["focal_point"]), (720.0, 450.0))
        top_edge = add(side["focal_point"], [0.0, 0.0, side["parallel_scale"]])
        self.assertAlmostEqual(views.project(side, size, top_edge)[1], 0.0)
        # Side view: the camera azimuth (+x here) is on the right.
        self.assertGreater(views.project(side, size, [1.0, 0.0, side["focal_point"][2]])[0], 720)


class PictureChecks(unittest.TestCase):
    """The checks of the real render must be able to fail: a blank picture, colour away from
    the chute, a bar of one colour."""
    SIZE = (400, 300)
    BAR = {"position": [0.9, 0.2], "length": 0.6, "thickness_px": 10}

    def setUp(self):
        self.cam = {"position": [0, -10, 0], "focal_point": [0, 0, 0], "view_up": [0, 0, 1],
                    "parallel": True, "parallel_scale": 1.0, "view_angle_deg": 30}
        self.axis = [[-0.5, 0.0, 0.5], [0.5, 0.0, -0.5]]  # a diagonal across the middle

    def picture(self, colour_band=True, bar=True, shift_px=0):
        image = np.full((self.SIZE[1], self.SIZE[0], 3), 255, np.uint8)
        rows, cols = np.mgrid[0:self.SIZE[1], 0:self.SIZE[0]]
        if colour_band:  # particle colours along the projected diagonal, 20 px wide
            a = np.array(views.project(self.cam, self.SIZE, self.axis[0]))
            b = np.array(views.project(self.cam, self.SIZE, self.axis[1]))
            d = (b - a) / np.linalg.norm(b - a)
            dist = np.abs((cols - a[0] - shift_px) * d[1] - (rows - a[1]) * d[0])
            image[dist < 10] = (30, 200, 60)
        if bar:
            top, bottom = int(0.2 * self.SIZE[1]), int(0.8 * self.SIZE[1])
            t = np.linspace(0, 1, bottom - top)[:, None]
            image[top:bottom, 360:370] = ((1 - t) * np.array([200, 20, 20]) +
                                          t * np.array([40, 60, 220]))[:, None, :]
        return image

    def failures(self, image):
        return picture.chute_failures(image, self.cam, self.SIZE, self.axis, 8) + \
            picture.colour_bar_failures(image, self.BAR)

    def test_a_picture_with_the_chute_and_the_bar_passes(self):
        self.assertEqual(self.failures(self.picture()), [])

    def test_a_blank_picture_fails_both(self):
        failures = self.failures(self.picture(colour_band=False, bar=False))
        self.assertEqual(len(failures), 2, failures)

    def test_colour_away_from_the_chute_fails(self):
        failures = self.failures(self.picture(shift_px=120))
        self.assertEqual(len(failures), 1, failures)
        self.assertIn("along the chute", failures[0])

    def test_gas_blue_along_the_chute_is_not_particle_colour(self):
        image = self.picture()
        image[np.all(image == (30, 200, 60), axis=-1)] = (70, 130, 190)  # the Blues map's 2 m/s
        failures = self.failures(image)
        self.assertEqual(len(failures), 1, failures)
        self.assertIn("along the chute", failures[0])

    def test_a_bar_of_one_colour_fails(self):
        image = self.picture()
        image[60:240, 360:370] = (30, 200, 60)
        failures = picture.colour_bar_failures(image, self.BAR)
        self.assertEqual(len(failures), 1)
        self.assertIn("ends differ", failures[0])


class AnimatedPng(unittest.TestCase):
    def test_frames_become_one_apng_that_pillow_plays(self):
        import matplotlib.image
        from PIL import Image
        with tempfile.TemporaryDirectory() as d:
            frames = []
            for k in range(3):
                frames.append(os.path.join(d, f"frame_{k:04d}.png"))
                matplotlib.image.imsave(frames[-1], np.full((8, 12, 3), 0.3 * k))
            path = os.path.join(d, "side_animation.png")
            animation.write_apng(frames, path, animation.FRAMES_PER_S)
            self.assertEqual(animation.frame_count(path), 3)
            with Image.open(path) as image:
                self.assertEqual(image.n_frames, 3)
                image.seek(2)
                self.assertEqual(image.size, (12, 8))


class ReportStill(unittest.TestCase):
    def test_report_embeds_the_still_burden_render_left(self):
        with tempfile.TemporaryDirectory() as d:
            run = synthetic.make_run(os.path.join(d, "run"))
            os.makedirs(os.path.join(run, "render"))
            import matplotlib.image
            matplotlib.image.imsave(os.path.join(run, "render", "side.png"), np.zeros((4, 4, 3)))
            out = os.path.join(d, "report")
            done = subprocess.run([sys.executable, synthetic.SCRIPT, "report", run, "--out", out],
                                  capture_output=True, text=True,
                                  env=dict(os.environ, BURDEN_REPORT_RENDER="0"))
            self.assertEqual(done.returncode, 0, done.stderr)
            with open(os.path.join(out, "report.md")) as f:
                text = f.read()
            link = [ln for ln in text.splitlines() if "side view" in ln]
            self.assertEqual(len(link), 1, text)
            target = link[0].split("](")[1].rstrip(")")
            self.assertTrue(os.path.isfile(os.path.join(out, target)), target)

    def test_landing_plot_greys_out_bins_of_few_particles(self):
        from report import landing, plots
        from report.run_data import Run
        with tempfile.TemporaryDirectory() as d:
            run = Run(synthetic.make_run(os.path.join(d, "run")))
            dist = landing.distribution(run)
            counts = np.array([row[4] for row in synthetic.radial_rows(0)])
            thin = plots._thin_bins(run, dist)
            np.testing.assert_array_equal(thin, (counts > 0) &
                                          (counts < plots.MIN_PARTICLES_PER_BIN))
            self.assertTrue(thin.any())


if __name__ == "__main__":
    unittest.main()
