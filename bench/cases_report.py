#!/usr/bin/env python3
"""Summarises the folder bench/cases_vs_liggghts.sh wrote: CASE... after the folder.

Per case and code: throughput in particle-steps per second over the timed window [FILL, END],
per CPU-second (robust on a shared machine) and per wall-second, medians over the repeats, and
peak RSS. burden's window is read from its run's performance record (performance.csv, rows of
particle-steps, wall and CPU seconds, interpolated at FILL and END); LIGGGHTS' is the timed run
of its deck (thermo rows, Loop time, bench/cpustamp.sh stamps). Prints per case
`case NAME: burden X, liggghts Y, ratio R` (Mpart-steps per CPU-second, one thread / one
process) and last `throughput ratio burden/liggghts per core: R`, R the smallest over the cases.
"""
import csv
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
            "rss": max(rss), "n": statistics.median(atoms), "each_cpu": cpu, "each_wall": wall}


def performance_at(rows, t):
    """(particle_steps, wall_s, cpu_s) at simulated time t, linear between the rows of a run's
    performance.csv (one row every ~2 s of wall time)."""
    for a, b in zip(rows, rows[1:]):
        if a["time_s"] <= t <= b["time_s"]:
            f = (t - a["time_s"]) / (b["time_s"] - a["time_s"]) if b["time_s"] > a["time_s"] else 1.0
            return tuple(a[k] + f * (b[k] - a[k]) for k in ("particle_steps", "wall_s", "cpu_s"))
    raise SystemExit(f"t = {t} s is outside the performance record ({rows[0]['time_s']} ... "
                     f"{rows[-1]['time_s']} s)")


def burden(folder, threads, repeats, fill, end, variant=""):
    cpu, wall, rss, atoms = [], [], [], []
    for r in range(1, repeats + 1):
        run = folder / f"burden_{threads}t{variant}_{r}"
        with open(run / "postProcessing" / "burden" / "performance" / "0" / "performance.csv") as f:
            rows = [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]
        ps0, w0, c0 = performance_at(rows, fill)
        ps1, w1, c1 = performance_at(rows, min(end, rows[-1]["time_s"]))
        cpu.append(rate(ps1 - ps0, c1 - c0))
        wall.append(rate(ps1 - ps0, w1 - w0))
        rss.append(peak_rss_bytes(f"{run}.time"))
        atoms.append(json.loads((run / "summary.json").read_text())["particles"]["in_system"])
    return {"cpu": median(cpu), "wall": median(wall),
            "rss": max(rss), "n": statistics.median(atoms), "each_cpu": cpu, "each_wall": wall}


def main():
    work = Path(sys.argv[1])
    ratios = []
    print()
    for name in sys.argv[2:]:
        folder = work / name
        fill, end, repeats = (folder / "window.txt").read_text().split()
        repeats = int(repeats)
        lig = liggghts(folder, repeats)
        b = {t: burden(folder, t, repeats, float(fill), float(end)) for t in (1, 2)}
        # The one-thread run on the second vCPU (absent on a one-CPU machine): the 2-thread
        # efficiency is the 2-thread rate over the two one-thread rates together.
        on_cpu1 = (folder / f"burden_1t_cpu1_1").is_dir()
        b1 = burden(folder, 1, repeats, float(fill), float(end), "_cpu1") if on_cpu1 else b[1]
        if min(b[1]["wall"], b1["wall"], b[2]["wall"], lig["cpu"]) <= 0:
            sys.exit(f"{name}: no rate in the window {fill} ... {end} s: a run's performance "
                     f"record has a row every 2 s of wall time, so the window must last longer "
                     f"(a larger TIME_SCALE)")
        print(f"{name}: window {fill} ... {end} s, {repeats} repeat(s); particles at the end: "
              f"LIGGGHTS {lig['n']:.0f}, burden {b[1]['n']:.0f} (1 thread), {b[2]['n']:.0f} (2)")
        print(f"  {'':26s}{'Mpart-steps/CPU-s':>19s}{'per wall-s':>12s}{'peak RSS MB':>13s}")
        rows = [("LIGGGHTS 3.8, 1 process", lig), ("burden, 1 thread", b[1])]
        if on_cpu1:
            rows[0] = ("LIGGGHTS 3.8, 1 proc, cpu 0", lig)
            rows[1] = ("burden, 1 thread, cpu 0", b[1])
            rows.append(("burden, 1 thread, cpu 1", b1))
        rows.append(("burden, 2 threads", b[2]))
        for label, d in rows:
            print(f"  {label:26s}{d['cpu'] / 1e6:19.3f}{d['wall'] / 1e6:12.3f}{d['rss'] / 1e6:13.1f}")
        print(f"  burden 2-thread efficiency (wall clock, against the one-thread runs on both "
              f"vCPUs): {b[2]['wall'] / (b[1]['wall'] + b1['wall']):.2f}")
        # A repeat's three runs follow each other (bench/cases_vs_liggghts.sh): their ratios
        # show how much of the spread is the host's.
        each = [f"{c / l:.2f}" for c, l in zip(b[1]["each_cpu"], lig["each_cpu"])]
        eff = [f"{w2 / (w1 + w1b):.2f}"
               for w1, w1b, w2 in zip(b[1]["each_wall"], b1["each_wall"], b[2]["each_wall"])]
        print(f"  per repeat: ratio {', '.join(each)}; 2-thread efficiency {', '.join(eff)}")
        ratio = b[1]["cpu"] / lig["cpu"]
        ratios.append(ratio)
        print(f"case {name}: burden {b[1]['cpu'] / 1e6:.3f}, liggghts {lig['cpu'] / 1e6:.3f}, "
              f"ratio {ratio:.2f}")
    smallest = min(ratios) if all(r == r for r in ratios) else float("nan")  # nan: unknown
    print(f"throughput ratio burden/liggghts per core: {smallest:.2f}")


if __name__ == "__main__":
    main()
