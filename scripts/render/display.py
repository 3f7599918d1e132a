"""A virtual X display for pvbatch when there is none (Debian's ParaView renders through GLX, so
it needs an X server even offscreen). Xvfb is started directly with -displayfd, which reports
the display once it accepts clients, and with -noreset: pvbatch probes the display with a
connection of its own and closes it, and a server that resets after its last client then
refused pvbatch's window ("bad X server connection", 1 run in 4 here, with xvfb-run too)."""
import contextlib
import os
import shutil
import subprocess

SCREEN = "1920x1080x24"  # 24-bit: an 8-bit screen (Xvfb's default depth there) has no GL visual


@contextlib.contextmanager
def virtual_display():
    """Yields the environment to run pvbatch in: this one when DISPLAY is set, else one with
    DISPLAY on a fresh Xvfb, stopped afterwards. Raises FileNotFoundError without Xvfb."""
    env = dict(os.environ)
    if env.get("DISPLAY"):
        yield env
        return
    xvfb = shutil.which("Xvfb")
    if not xvfb:
        raise FileNotFoundError("Xvfb")
    read_end, write_end = os.pipe()
    server = subprocess.Popen([xvfb, "-displayfd", str(write_end), "-screen", "0", SCREEN,
                               "-nolisten", "tcp", "-noreset"], pass_fds=(write_end,),
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(write_end)
    try:
        with os.fdopen(read_end) as reported:
            number = reported.readline().strip()
        if not number:
            raise RuntimeError(f"Xvfb did not start (exit {server.wait()})")
        env["DISPLAY"] = f":{number}"
        yield env
    finally:
        server.terminate()
        server.wait()
