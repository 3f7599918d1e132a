#!/usr/bin/env python3
"""`burden render` of the chute-charging demo through the real binary, on a virtual display:
the side and top stills must show particle colours where the chute projects and the colour
bar; the camera still the bar; the state file and (gas off) an animation must exist, and
`burden report` must embed a still it rendered. The coupled twin (cases/demo-gas through
blockMesh and burdenFoam) also the gas bar.

  render_demo.py dem BURDEN_EXE SOURCE_DIR WORK_DIR
  render_demo.py coupled BURDEN_EXE SOURCE_DIR WORK_DIR BURDENFOAM_EXE

Exit 0 passed, 1 failed, 77 skipped (ParaView or Xvfb missing, or for the coupled run
OpenFOAM's blockMesh / foamDictionary: the message says what to install)."""
import json
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts"))
import picture  # noqa: E402
from render import animation  # noqa: E402
from render.furnace import Furnace  # noqa: E402
from render.run_folder import RunFolder  # noqa: E402

SKIP = 77
DEMO_END_S = 0.8   # the stream has reached the outlet (~0.6 s); ~10 s of DEM on one thread
ANIMATION_SIZE = "480x300"
GAS_BAR_MIN_FRACTION = 0.5  # the Blues map's light end is nearly white


def main(mode, burden, source, work, burden_foam=None):
    needs = [] if shutil.which("pvbatch") else ["pvbatch (paraview, python3-paraview)"]
    if not os.environ.get("DISPLAY") and not shutil.which("Xvfb"):
        needs.append("Xvfb (xvfb)")
    if needs:
        print(f"SKIPPED: burden render needs {', '.join(needs)}: apt-get install -y "
              f"--no-install-recommends paraview python3-paraview xvfb xauth ffmpeg")
        return SKIP
    shutil.rmtree(work, ignore_errors=True)
    if mode == "coupled":
        foam = [t for t in ("blockMesh", "foamDictionary") if not shutil.which(t)]
        if foam or not (burden_foam and os.access(burden_foam, os.X_OK)):
            print(f"SKIPPED: the coupled demo needs burdenFoam and OpenFOAM's "
                  f"{', '.join(foam) or 'utilities'} (scripts/setup)")
            return SKIP
        run = coupled_demo(source, work, os.path.abspath(burden_foam))
    else:
        run = os.path.join(work, "run")
        subprocess.run([burden, "run", os.path.join(source, "cases", "demo"), "--out", run,
                        "--set", "simulation.threads=1", "--set",
                        f"simulation.end_time_s={DEMO_END_S}"], check=True,
                       stderr=subprocess.DEVNULL)
    out = os.path.join(work, "render")
    subprocess.run([burden, "render", run, "--out", out], check=True)
    failures = check_stills(out)
    if mode == "dem":
        movie = os.path.join(work, "movie")
        subprocess.run([burden, "render", run, "--all", "--size", ANIMATION_SIZE, "--out",
                        movie], check=True)
        failures += check_animation(movie, len(RunFolder(run).snapshots))
        failures += check_report(burden, run, os.path.join(work, "report"))
    for f in failures:
        print("FAIL:", f)
    print("render_demo: " + ("failed" if failures else f"passed ({out})"))
    return 1 if failures else 0


def coupled_demo(source, work, burden_foam):
    """cases/demo-gas beside a copy of cases/demo (its demCase), cut to DEMO_END_S, the DEM
    on one thread, through blockMesh and burdenFoam (~15 s); returns the gas case folder."""
    for name in ("demo", "demo-gas"):
        shutil.copytree(os.path.join(source, "cases", name), os.path.join(work, name))
    gas = os.path.join(work, "demo-gas")
    env = dict(os.environ, OMP_NUM_THREADS="1", OMP_WAIT_POLICY="PASSIVE")
    env.setdefault("WM_PROJECT_DIR", "/usr/share/openfoam")
    for path, entry, value in (
            ("system/controlDict", "endTime", repr(DEMO_END_S)),
            ("constant/couplingProperties", "demOverrides",
             f'("simulation.threads=1" "simulation.end_time_s={DEMO_END_S!r}")')):
        subprocess.run(["foamDictionary", "-entry", entry, "-set", value, path], cwd=gas,
                       env=env, check=True, stdout=subprocess.DEVNULL)
    for command in (["blockMesh"], [burden_foam]):
        with open(os.path.join(gas, f"log.{os.path.basename(command[0])}"), "w") as log:
            subprocess.run(command, cwd=gas, env=env, check=True, stdout=log,
                           stderr=subprocess.STDOUT)
    return gas


def check_stills(out):
    with open(os.path.join(out, "render.json")) as f:
        plan = json.load(f)
    run = RunFolder(plan["run"])
    furnace = Furnace(run.case, run.case_file)
    failures = []
    for still in plan["stills"]:
        image = picture.read_png(still["file"])
        name = os.path.basename(still["file"])
        failures += [f"{name}: {m}" for m in picture.colour_bar_failures(image,
                                                                         plan["colour_bar"])]
        if plan["coupled"]:
            failures += [f"{name}: gas {m}" for m in picture.colour_bar_failures(
                image, plan["gas_colour_bar"], GAS_BAR_MIN_FRACTION)]
        cam = still["camera"]
        if cam["parallel"]:  # the chute's width in pixels: half its depth each side
            radius_px = 0.25 * float(furnace.chute["radius_m"]) * plan["size"][1] / \
                cam["parallel_scale"]
            failures += [f"{name}: {m}" for m in picture.chute_failures(
                image, cam, plan["size"], furnace.chute_axis(still["time_s"]), radius_px)]
    state = plan["state_file"]
    with open(state) as f:
        if "<ServerManagerState" not in f.read(4096):
            failures.append(f"{state}: not a ParaView state file")
    return failures


def check_report(burden, run, out):
    """burden report renders the run's still itself (the run has no RUN/render/) and links it."""
    subprocess.run([burden, "report", run, "--out", out], check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(out, "report.md")) as f:
        links = [ln.strip().split("](")[1].rstrip(")") for ln in f
                 if "side view (side.png)" in ln]
    if len(links) != 1 or not os.path.isfile(os.path.join(out, links[0])):
        return [f"{out}/report.md: no link to a rendered still ({links})"]
    image = picture.read_png(os.path.join(out, links[0]))
    with open(os.path.join(out, os.path.dirname(links[0]), "render.json")) as f:
        bar = json.load(f)["colour_bar"]
    return [f"report still: {m}" for m in picture.colour_bar_failures(image, bar)]


def check_animation(out, snapshots):
    found = [f for f in ("side.mp4", "side_animation.png") if os.path.isfile(os.path.join(out, f))]
    if not found:
        return [f"{out}: no side.mp4 or side_animation.png"]
    path = os.path.join(out, found[0])
    if path.endswith(".png"):
        frames = animation.frame_count(path)
    else:
        probe = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams",
                                "v:0", "-show_entries", "stream=nb_read_frames", "-of", "csv=p=0",
                                path], capture_output=True, text=True)
        frames = int(probe.stdout.strip() or 0)
    return [] if frames == snapshots else [f"{path}: {frames} frames for {snapshots} snapshots"]


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
