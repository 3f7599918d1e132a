#!/usr/bin/env python3
"""burden render: ParaView pictures of a run (docs/render.md).

  burden_render.py RUN [--out DIR] [--time T | --all] [--view side|top|camera ...]

Reads the run here (plain python3), writes DIR/render.json (what to draw), then draws it with
ParaView's pvbatch (scripts/render/scene.py), on a virtual display (Xvfb) when there is none.
Exit status: 0 done, 2 bad input (the message names the file), 1 ParaView missing or failed."""
import argparse
import glob
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
INSTALL = ("apt-get install -y --no-install-recommends paraview python3-paraview xvfb xauth "
           "ffmpeg   (or, as root: scripts/setup --render)")


def _parser():
    p = argparse.ArgumentParser(prog="burden render",
                                description="ParaView pictures of a run: stills (PNG) from the "
                                            "side, the top and the PIV camera, or an animation.")
    p.add_argument("run", metavar="RUN", help="run folder of `burden run` (VTK/particles.pvd) "
                                              "or a burdenFoam case folder")
    p.add_argument("--out", help="output folder (default RUN/render)")
    when = p.add_mutually_exclusive_group()
    when.add_argument("--time", type=float, metavar="T",
                      help="simulated time [s]: the snapshot nearest it (default: the one "
                           "nearest the chute's passage at the PIV camera, else the last)")
    when.add_argument("--all", action="store_true",
                      help="every snapshot: an animation (MP4 with ffmpeg, else animated PNG)")
    p.add_argument("--view", action="append", choices=("side", "top", "camera"),
                   help="view (repeatable; default: all three, with --all: side)")
    p.add_argument("--size", default="1440x900", metavar="WxH", help="picture size in pixels")
    p.add_argument("--speed-max", type=float, default=6.0, metavar="V",
                   help="top of the particle-speed colour bar [m/s] (fixed for every picture)")
    p.add_argument("--gas-speed-max", type=float, default=4.0, metavar="V",
                   help="top of the gas-speed colour bar [m/s] (coupled runs)")
    return p


def _size(text):
    from report.errors import BadInput
    try:
        width, height = (int(v) for v in text.lower().split("x"))
    except ValueError:
        width = height = 0
    if not (64 <= width <= 8192 and 64 <= height <= 8192):
        raise BadInput(f"--size {text}: expected WIDTHxHEIGHT in pixels, e.g. 1440x900")
    return width, height


def _pvbatch():
    """pvbatch (and Xvfb when there is no display), or exit 1 naming what to install."""
    pvbatch = os.environ.get("BURDEN_PVBATCH") or shutil.which("pvbatch")
    missing = []
    if not pvbatch or not os.access(pvbatch, os.X_OK):
        missing.append("ParaView's pvbatch")
    if not os.environ.get("DISPLAY") and not shutil.which("Xvfb"):
        missing.append("Xvfb (there is no display)")
    if missing:
        sys.stderr.write(f"burden render: needs {' and '.join(missing)}; install with:\n  "
                         f"{INSTALL}\n")
        sys.exit(1)
    return pvbatch


def _burden_executable():
    """The burden binary that started us (for export-liggghts), else one on PATH or built."""
    for candidate in (os.environ.get("BURDEN_EXE"), shutil.which("burden"),
                      os.path.join(HERE, "..", "build", "bin", "burden")):
        if candidate and os.access(candidate, os.X_OK):
            return candidate
    return None


def _coupled_walls(run, out):
    """A burdenFoam case has no wall snapshots: the walls of its DEM case as STL from
    `burden export-liggghts` (chute at its t = 0 pose, turned to each time in the scene)."""
    burden = _burden_executable()
    if not burden:
        print("burden render: no burden binary found (BURDEN_EXE, PATH, build/bin): "
              "the coupled run is drawn without walls", file=sys.stderr)
        return {}
    folder = os.path.join(out, "walls")
    os.makedirs(folder, exist_ok=True)
    with tempfile.TemporaryDirectory() as deck:
        command = [burden, "export-liggghts", run.case_file, deck]
        for o in run.overrides:
            command += ["--set", o]
        done = subprocess.run(command, capture_output=True, text=True)
        if done.returncode != 0:
            print(f"burden render: export-liggghts of {run.case_file} failed; drawn without "
                  f"walls:\n{done.stderr}", file=sys.stderr)
            return {}
        walls = {}
        for stl in sorted(glob.glob(os.path.join(deck, "w*_*.stl"))):
            name = os.path.splitext(os.path.basename(stl))[0].split("_", 1)[1]
            walls[name] = os.path.join(folder, f"{name}.stl")
            shutil.copyfile(stl, walls[name])
    return walls


def _ensure_python():
    """tomllib (Python 3.11) reads the case file: re-run under Debian's python3 when the one on
    PATH (e.g. a pyenv shim) is older."""
    try:
        import tomllib  # noqa: F401
    except ImportError:
        debian = "/usr/bin/python3"
        if os.path.realpath(sys.executable) != os.path.realpath(debian) and \
                os.path.exists(debian):
            os.execv(debian, [debian] + sys.argv)
        sys.stderr.write("burden render: needs Python 3.11 or later (tomllib)\n")
        sys.exit(1)


def main(argv=None):
    args = _parser().parse_args(argv)
    _ensure_python()
    sys.path.insert(0, HERE)
    import json
    from render import animation, display, plan
    from render.run_folder import RunFolder
    from report.errors import BadInput

    try:
        size = _size(args.size)
        run = RunFolder(args.run)
        out = os.path.abspath(args.out or os.path.join(run.folder, "render"))
        views = args.view or (["side"] if args.all else ["side", "top", "camera"])
        scene = plan.build(run, out, list(dict.fromkeys(views)), args.time, args.all, size,
                           args.speed_max, args.gas_speed_max)
    except BadInput as e:
        sys.stderr.write(f"burden render: error: {e}\n")
        return 2
    pvbatch = _pvbatch()
    os.makedirs(out, exist_ok=True)
    if run.coupled:
        scene["walls_stl"] = _coupled_walls(run, out)
    if scene.get("animation"):
        frames_dir = os.path.dirname(scene["animation"]["frame_pattern"])
        shutil.rmtree(frames_dir, ignore_errors=True)
        os.makedirs(frames_dir)
    plan_path = os.path.join(out, "render.json")
    with open(plan_path, "w") as f:
        json.dump(scene, f, indent=1)
    with display.virtual_display() as env:
        done = subprocess.run([pvbatch, os.path.join(HERE, "render", "scene.py"), plan_path],
                              capture_output=True, text=True, env=env)
    if done.returncode != 0:
        sys.stderr.write(f"burden render: ParaView failed (exit {done.returncode}):\n"
                         f"{done.stdout[-4000:]}{done.stderr[-4000:]}\n")
        return 1
    written = [s["file"] for s in scene["stills"]]
    if scene.get("animation"):
        frames = sorted(glob.glob(os.path.join(frames_dir, "frame_*.png")))
        written.append(animation.encode(frames, os.path.join(out, scene["animation"]["view"])))
        shutil.rmtree(frames_dir)
    for path in written + [scene["state_file"]]:
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
