"""One ParaView still per run for report.md (docs/render.md): the side view `burden render`
left in RUN/render/, else one rendered now into the report folder when ParaView is installed.
BURDEN_REPORT_RENDER=0 leaves the rendering out (the stills already there are still used)."""
import os
import shutil
import subprocess
import sys

RENDER_SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..",
                             "burden_render.py")
STILL = "side.png"
RENDER_TIMEOUT_S = 900  # the full rig's 300 000 particles take ~1 min on a loaded machine


def still(run, label, out):
    """(file name relative to out, or None; a note or None)."""
    folder = f"render_{_safe(label)}"
    target = os.path.join(out, folder, STILL)
    existing = os.path.join(run.folder, "render", STILL)
    if os.path.isfile(existing):
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copyfile(existing, target)
        return f"{folder}/{STILL}", None
    drawable = os.path.isfile(os.path.join(run.folder, "VTK", "particles.pvd")) or \
        os.path.isfile(os.path.join(run.folder, "system", "controlDict"))
    if not drawable:
        return None, "no still: the run has no VTK snapshots (VTK/particles.pvd)"
    if os.environ.get("BURDEN_REPORT_RENDER") == "0":
        return None, f"no still: BURDEN_REPORT_RENDER=0 (burden render {run.folder} draws one)"
    try:
        done = subprocess.run([sys.executable, RENDER_SCRIPT, run.folder, "--view", "side",
                               "--out", os.path.join(out, folder)], capture_output=True,
                              text=True, timeout=RENDER_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return None, f"no still: burden render took over {RENDER_TIMEOUT_S} s"
    if done.returncode != 0 or not os.path.isfile(target):
        reason = " ".join(done.stderr.strip().splitlines()[-2:]) or f"exit {done.returncode}"
        return None, f"no still ({reason})"
    return f"{folder}/{STILL}", None


def _safe(name):
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in name)
