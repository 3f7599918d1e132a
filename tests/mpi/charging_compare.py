"""The ledger and the instruments of two summary.json of one charging case, one run on one
process and one on ranks (tests/mpi/charging_ranks.py for `burden run`,
tests/coupling/run_coupled.py demo_ranks for burdenFoam). Appends what differs to `failures`."""


def compare_charging(a, b, who_a, who_b, failures, position_m=1e-6, relative=1e-9):
    """position_m: the bound on bands [m]; relative: on the outlet's velocity and fraction."""
    for s, who in ((a, who_a), (b, who_b)):
        m = s["mass_kg"]
        if abs(m["inserted"] - m["in_system"] - m["deleted"] - m["out_of_domain"]) > 1e-9 * m["inserted"]:
            failures.append(f"{who}: mass ledger does not balance: {m}")
        if s["status"] != "completed":
            failures.append(f"{who}: status {s['status']}")

    def same(what, x, y, tolerance=0.0, relative=False):
        bound = tolerance * abs(x) if relative else tolerance
        if not abs(x - y) <= bound:
            failures.append(f"{what}: {x!r} ({who_a}) vs {y!r} ({who_b}), bound {bound:.3g}")

    for key in ("inserted", "deleted", "in_system", "out_of_domain"):
        same(f"particles.{key}", a["particles"][key], b["particles"][key])
    same("charging.instrument_samples", a["charging"]["instrument_samples"],
         b["charging"]["instrument_samples"])
    # The particles the instruments read over all samples: every rank's. Not to the particle:
    # on ranks an insertion rebuilds the lists, and the stock-line sink, which acts at
    # rebuilds, then takes a landed particle a few steps earlier (113 640 against 113 645).
    same("charging.instrument_particle_samples", a["charging"]["instrument_particle_samples"],
         b["charging"]["instrument_particle_samples"], 1e-3, relative=True)
    if not a["particles"]["deleted"] > 20 or not all(r["impacts"] > 0 for r in a["rods"]):
        failures.append(f"the stream must land and hit every rod: {a['particles']}, {a['rods']}")
    for ra, rb in zip(a["rods"], b["rods"]):
        same(f"rod {ra['name']} impacts", ra["impacts"], rb["impacts"])
        for k, (x, y) in enumerate(zip(ra["band_m"], rb["band_m"])):
            same(f"rod {ra['name']} band_m[{k}]", x, y, position_m)
    out_a, out_b = a["outlet"], b["outlet"]
    same("outlet PIV frames", out_a["piv_frames"], out_b["piv_frames"])
    for key in ("surface_velocity_m_per_s", "fraction_of_feed"):
        same(f"outlet.{key}", out_a[key], out_b[key], relative, relative=True)
    for ca, cb in zip(a["landing"]["classes"], b["landing"]["classes"]):
        same(f"landing {ca['diameter_m']} m mass", ca["mass_kg"], cb["mass_kg"], 1e-12, relative=True)
        for k, (x, y) in enumerate(zip(ca["radius_band_m"], cb["radius_band_m"])):
            same(f"landing {ca['diameter_m']} m radius_band_m[{k}]", x, y, position_m)


def describe(a, b):
    """One line: what the two runs measured."""
    return (f"surface velocity {a['outlet']['surface_velocity_m_per_s']!r} vs "
            f"{b['outlet']['surface_velocity_m_per_s']!r} m/s, landed {a['particles']['deleted']} "
            f"vs {b['particles']['deleted']}, rod impacts {[r['impacts'] for r in a['rods']]} vs "
            f"{[r['impacts'] for r in b['rods']]}")
