#!/usr/bin/env python3
"""Markdown table of validation runs, one row per run folder (its summary.json): role, case,
tilt, the --set overrides, the outlet numbers, the 0-degree rod band (or the first rod's), the
run's wall time and its thread count.

    run_table.py ROLE=RUN [ROLE=RUN ...]      e.g. "calibration=/tmp/val/cal-a3"

The wall time is the stepping time the run reports (particle_steps / particle_steps_per_s);
start-up and file writing add a few seconds. Standard library only.
"""
import json
import sys


def first_tilt(summary):
    tilt = summary.get("charging", {}).get("tilt_angle_deg")
    if isinstance(tilt, list):
        return tilt[0] if len(set(tilt)) == 1 else float("nan")
    return tilt


def fmt(value, digits):
    return "–" if value is None else f"{value:.{digits}f}"


def rod_band_mm(summary, insertion_angle_deg):
    """The band of the rod at that insertion angle; else the first rod's, with its angle
    (Nagoya's rod is at 35 degrees)."""
    def band(rod):
        return "–".join(f"{1000.0 * v:.0f}" for v in rod["band_m"])

    rods = summary.get("rods", [])
    for rod in rods:
        if abs(rod.get("insertion_angle_deg", 999.0) - insertion_angle_deg) < 1e-9:
            return band(rod)
    if rods and rods[0].get("band_m") and None not in rods[0]["band_m"]:
        return f"{band(rods[0])} ({rods[0].get('insertion_angle_deg', float('nan')):g}° rod)"
    return "–"


def row(role, folder):
    with open(f"{folder}/summary.json", encoding="utf-8") as f:
        s = json.load(f)
    outlet = s.get("outlet", {})
    overrides = [o for o in s.get("overrides", []) if not o.startswith("simulation.threads")]
    wall_s = s["particle_steps"] / s["particle_steps_per_s"]
    if s.get("status") != "completed":
        role = f"{role} ({s.get('status', 'status unknown')})"
    def mm(key):
        value = outlet.get(key)
        return fmt(None if value is None else 1000.0 * value, 0)
    name = folder.rstrip("/").rsplit("/", 1)[-1]
    return (f"| {role} `{name}` | {s.get('case_name', '?')} | {fmt(first_tilt(s), 1)} | "
            f"{'<br>'.join(overrides) or '(case file)'} | "
            f"{fmt(outlet.get('surface_velocity_m_per_s'), 3)} | "
            f"{fmt(outlet.get('mean_velocity_m_per_s'), 3)} | "
            f"{mm('flow_width_m')} | {mm('flow_width_long_axis_m')} | "
            f"{rod_band_mm(s, 0.0)} | {s['particles']['inserted']} | {s['steps']} | "
            f"{wall_s:.0f} | {s.get('openmp', {}).get('threads', '–')} |")


def main(argv):
    if not argv:
        print(__doc__, file=sys.stderr)
        return 2
    print("| role, run | case | tilt [deg] | overrides | surface v [m/s] | mean v [m/s] | "
          "flow width [mm] | long axis [mm] | 0° rod band [mm] | particles fed | steps | "
          "wall [s] | threads |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for item in argv:
        role, _, folder = item.partition("=")
        print(row(role, folder))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
