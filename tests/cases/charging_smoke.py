#!/usr/bin/env python3
"""Smoke test: the chute-charging demo through the real `burden` binary, shortened to 0.8 s.

Checks: exit 0; summary.json has the mass ledger closed (inserted = in system + deleted + out
of domain, to 1e-9 relative), particles were fed and some reached the stock line, the
instrument keys exist, and the instruments' CSVs were written under postProcessing/burden/."""
import json
import os
import shutil
import subprocess
import sys


def main(burden, case, work):
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(os.path.dirname(work), exist_ok=True)
    cmd = [burden, "run", case, "--out", work, "--set", "simulation.end_time_s=0.8",
           "--set", "simulation.threads=1", "--set", "simulation.write_interval_s=0.4"]
    subprocess.run(cmd, check=True)
    with open(os.path.join(work, "summary.json")) as f:
        s = json.load(f)
    m = s["mass_kg"]
    balance = m["inserted"] - (m["in_system"] + m["deleted"] + m.get("out_of_domain", 0.0))
    assert abs(balance) <= 1e-9 * m["inserted"], f"mass ledger open by {balance} kg"
    assert m["inserted"] > 10.0, f"fed only {m['inserted']} kg"
    assert s["particles"]["deleted"] > 0, "no particle reached the stock line"
    for key in ("surface_velocity_m_per_s", "mean_velocity_m_per_s", "surface_image_speed_m_per_s",
                "mean_image_speed_m_per_s", "flow_width_m"):
        assert key in s["outlet"], f"outlet.{key} missing"
    assert len(s["rods"]) >= 1 and all(len(r["band_m"]) == 3 for r in s["rods"])
    # The peak resident set holds everything the library counts and more (code, meshes, the
    # allocator's slack), and is taken over the most particles at once (the end's count or more).
    mem = s["memory"]
    assert mem["peak_rss_bytes"] > 1e6, f"peak RSS {mem['peak_rss_bytes']} B"
    most = mem["peak_rss_bytes"] / mem["peak_rss_bytes_per_particle"]
    assert most >= s["particles"]["in_system"], f"peak over {most} < {s['particles']['in_system']}"
    assert mem["peak_rss_bytes"] > mem["bytes_per_particle"] * s["particles"]["in_system"], \
        "peak RSS below what the library holds"
    post = os.path.join(work, "postProcessing", "burden")
    found = [d for d in os.listdir(post)]
    assert found, "no instrument output"
    print(f"ok: {m['inserted']:.2f} kg fed, {s['particles']['deleted']} landed, "
          f"instruments {sorted(found)}")


if __name__ == "__main__":
    main(*sys.argv[1:4])
