#!/usr/bin/env python3
"""Particles and throughput over a run, from its performance record.

    plot_performance.py RUN_DIR OUT.png [TITLE]

RUN_DIR/postProcessing/burden/performance/0/performance.csv (written by `burden run`): the
particles in the system against simulated time, and the throughput (particle-steps per
wall-clock second) between consecutive rows, against simulated time."""
import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    run, out = Path(sys.argv[1]), sys.argv[2]
    title = sys.argv[3] if len(sys.argv) > 3 else run.name
    with open(run / "postProcessing" / "burden" / "performance" / "0" / "performance.csv") as f:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    t = [r["time_s"] for r in rows]
    n = [r["particles"] for r in rows]
    tm, rate = [], []
    for a, b in zip(rows, rows[1:]):
        if b["wall_s"] > a["wall_s"]:
            tm.append(0.5 * (a["time_s"] + b["time_s"]))
            rate.append((b["particle_steps"] - a["particle_steps"]) / (b["wall_s"] - a["wall_s"]) / 1e6)
    fig, ax = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    ax[0].plot(t, [x / 1e3 for x in n])
    ax[0].set_ylabel("particles in the system [thousands]")
    ax[0].set_title(f"{title}: {rows[-1]['wall_s'] / 60:.1f} min wall, "
                    f"{rows[-1]['steps']:.0f} steps")
    ax[1].plot(tm, rate)
    ax[1].set_ylabel("Mparticle-steps per wall-s")
    ax[1].set_xlabel("simulated time [s]")
    for a in ax:
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main()
