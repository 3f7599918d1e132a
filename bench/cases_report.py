#!/usr/bin/env python3
"""Summarises the folder bench/cases_vs_liggghts.sh wrote: CASE... after the folder.

Per case and code: throughput in particle-steps per second over the timed window [FILL, END],
per CPU-second (robust on a shared machine) and per wall-second, medians over the repeats, and
peak RSS. burden's window is the difference of its run to END and its run to FILL (summary.json
particle_steps, wall_time_s; CPU = user + sys from /usr/bin/time -v); LIGGGHTS' is the timed run
of its deck (thermo rows, Loop time, bench/cpustamp.sh stamps). Prints per case
`case NAME: burden X, liggghts Y, ratio R` (Mpart-steps per CPU-second, one thread / one
process) and last `throughput ratio burden/liggghts per core: R`, R the smallest over the cases.
"""
import json
import re
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from chute_report import liggghts_windows, peak_rss_bytes  # noqa: E402  (same log format)


def rate(particle_steps, seconds):
    """particle-steps per second; nan when the window is below the clock's resolution (10 ms
    for the CPU times), as in a quick try with tiny TIME_SCALE."""
    return particle_steps / seconds if seconds > 0 else float("nan")


def median(values):
    known = [v for v in values if v == v]
    return statistics.median(known) if known else float("nan")


def cpu_seconds(time_file):
    text = Path(time_file).read_text()
    user = float(re.search(r"User time \(seconds\): (\S+)", text).group(1))
    system = float(re.search(r"System time \(seconds\): (\S+)", text).group(1))
    return user + system


def liggghts_window_cpu(folder):
    """CPU seconds between the deck's begin1 and end1 stamps."""
    stamps = {}
    for line in (folder / "cpustamps.txt").read_text().splitlines():
        label, _, cpu = line.split()
        stamps[label] = float(cpu)
    return stamps["end1"] - stamps["begin1"]


def liggghts(folder, repeats):
    cpu, wall, rss, atoms = [], [], [], []
    for r in range(1, repeats + 1):
        run = folder / f"liggghts_{r}"
        (ps, wall_s, n_end), = liggghts_windows(run)
        cpu.append(rate(ps, liggghts_window_cpu(run)))
        wall.append(rate(ps, wall_s))
        rss.append(peak_rss_bytes(run / "liggghts.time"))
        atoms.append(n_end)
    return {"cpu": median(cpu), "wall": median(wall),
            "rss": max(rss), "n": statistics.median(atoms)}


def burden(folder, threads, repeats):
    cpu, wall, rss, atoms = [], [], [], []
    for r in range(1, repeats + 1):
        base = folder / f"burden_{threads}t_{r}"
        fill = json.loads((Path(f"{base}_fill") / "summary.json").read_text())
        end = json.loads((Path(f"{base}_end") / "summary.json").read_text())
        ps = end["particle_steps"] - fill["particle_steps"]
        cpu.append(rate(ps, cpu_seconds(f"{base}_end.time") - cpu_seconds(f"{base}_fill.time")))
        wall.append(rate(ps, end["wall_time_s"] - fill["wall_time_s"]))
        rss.append(peak_rss_bytes(f"{base}_end.time"))
        atoms.append(end["particles"]["in_system"])
    return {"cpu": median(cpu), "wall": median(wall),
            "rss": max(rss), "n": statistics.median(atoms)}


def main():
    work = Path(sys.argv[1])
    ratios = []
    print()
    for name in sys.argv[2:]:
        folder = work / name
        fill, end, repeats = (folder / "window.txt").read_text().split()
        repeats = int(repeats)
        lig = liggghts(folder, repeats)
        b = {t: burden(folder, t, repeats) for t in (1, 2)}
        print(f"{name}: window {fill} ... {end} s, {repeats} repeat(s); particles at the end: "
              f"LIGGGHTS {lig['n']:.0f}, burden {b[1]['n']:.0f} (1 thread), {b[2]['n']:.0f} (2)")
        print(f"  {'':26s}{'Mpart-steps/CPU-s':>19s}{'per wall-s':>12s}{'peak RSS MB':>13s}")
        rows = [("LIGGGHTS 3.8, 1 process", lig)] + [(f"burden, {t} thread(s)", b[t]) for t in (1, 2)]
        for label, d in rows:
            print(f"  {label:26s}{d['cpu'] / 1e6:19.3f}{d['wall'] / 1e6:12.3f}{d['rss'] / 1e6:13.1f}")
        print(f"  burden 2-thread efficiency (wall clock): {b[2]['wall'] / (2 * b[1]['wall']):.2f}")
        ratio = b[1]["cpu"] / lig["cpu"]
        ratios.append(ratio)
        print(f"case {name}: burden {b[1]['cpu'] / 1e6:.3f}, liggghts {lig['cpu'] / 1e6:.3f}, "
              f"ratio {ratio:.2f}")
    smallest = min(ratios) if all(r == r for r in ratios) else float("nan")  # nan: unknown
    print(f"throughput ratio burden/liggghts per core: {smallest:.2f}")


if __name__ == "__main__":
    main()
