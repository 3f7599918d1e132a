#!/usr/bin/env python3
"""Physics regression of the inclined-trough flow through the real binary (issue 7, item 8).

    trough_regression.py measure BURDEN CASE WORK [--set k=v ...]  prints the two numbers
    trough_regression.py check   BURDEN CASE WORK                  runs and compares

Runs `burden run CASE` (bench/cases/trough, shortened to END_TIME_S) and measures
  - hold-up: the sinter mass in the trough at the end (summary.json mass_kg.in_system) [kg];
  - exit-slab velocity: the mean velocity along the trough of the particles whose centre is in
    the last SLAB_M of the trough at the end [m/s].
`check` runs three seeds and compares the means of both numbers with REFERENCE, the means of
four seeds measured with the code before the speed work (commit 463c129), within three standard
deviations of the difference of the means (REFERENCE_SCATTER, from the seed-to-seed scatter), so
a change of the step loop, insertion, deletion or neighbor lists that alters the physics beyond
the randomness of the feed fails it."""
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
from report import vtp  # noqa: E402

END_TIME_S = 0.6
LENGTH_M = 1.2
SLAB_M = 0.2

# Measured with the code of commit 463c129 (before the speed work), 1 thread, seeds 86028121
# (the case's), 1, 2, 3: hold-up 12.8359, 12.8133, 12.7843, 12.8042 kg, exit velocity 2.4951,
# 2.5276, 2.5015, 2.4875 m/s. REFERENCE holds their means.
REFERENCE = {"hold_up_kg": 12.8094, "exit_velocity_m_per_s": 2.5029}
REFERENCE_RUNS = 4
# The flow is chaotic: any change of the summation order (a re-sort, a thread count) gives
# another realization of the same statistics, so one run says little (one of eleven runs of
# equivalent codes, 2026-12-15/16, lay 2.3 standard deviations below their mean). `check`
# therefore runs CHECK_SEEDS and compares the mean with the reference mean. SEED_SIGMA: the
# standard deviation of one run, from those eleven runs (the four above and seven of the code
# after the speed work, which differs from it only in summation order): hold-up 12.772,
# 12.812, 12.806, 12.774, 12.718, 12.816, 12.771 kg, exit velocity 2.484, 2.530, 2.483, 2.462,
# 2.513, 2.501, 2.506 m/s. The tolerance is three standard deviations of the difference of the
# two means (a false alarm about once in 400 checks); a change that moves the physics by more
# than the feed's randomness fails it.
SEED_SIGMA = {"hold_up_kg": 0.032, "exit_velocity_m_per_s": 0.020}
CHECK_SEEDS = (1, 2, 3)
REFERENCE_SCATTER = {k: 3.0 * v * (1.0 / len(CHECK_SEEDS) + 1.0 / REFERENCE_RUNS) ** 0.5
                     for k, v in SEED_SIGMA.items()}


def run(burden, case, work, extra):
    # The reference code inserted in every step (it had no pour.insert_every_steps).
    cmd = [burden, "run", case, "--out", work, "--force",
           "--set", f"simulation.end_time_s={END_TIME_S}", "--set", "simulation.threads=1",
           "--set", "pour.insert_every_steps=1"]
    for s in extra:
        cmd += ["--set", s]
    env = dict(os.environ, OMP_WAIT_POLICY="PASSIVE")
    subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL)
    with open(os.path.join(work, "summary.json")) as f:
        summary = json.load(f)
    if summary["status"] != "completed":
        sys.exit(f"run ended with status {summary['status']}")
    folder = os.path.join(work, "VTK")
    last = max((f for f in os.listdir(folder) if f.startswith("particles_") and f.endswith(".vtp")),
               key=lambda f: int(f[len("particles_"):-len(".vtp")]))
    arrays = vtp.read_point_arrays(os.path.join(folder, last), ("velocity",))
    x, v = arrays["Points"], arrays["velocity"]
    in_slab = x[:, 0] > LENGTH_M - SLAB_M
    if in_slab.sum() < 100:
        sys.exit(f"only {in_slab.sum()} particles in the exit slab at t = {END_TIME_S} s")
    return {"hold_up_kg": summary["mass_kg"]["in_system"],
            "exit_velocity_m_per_s": float(v[in_slab, 0].mean()),
            "particles_in_slab": int(in_slab.sum()),
            "particles": summary["particles"]["in_system"]}


def main():
    if len(sys.argv) < 5 or sys.argv[1] not in ("measure", "check"):
        sys.exit(__doc__)
    mode, burden, case, work = sys.argv[1:5]
    extra = [a for a in sys.argv[5:] if a != "--set"]
    if mode == "measure":
        print(json.dumps(run(burden, case, work, extra)))
        return
    runs = []
    for seed in CHECK_SEEDS:
        runs.append(run(burden, case, os.path.join(work, f"seed{seed}"),
                        extra + [f"simulation.seed={seed}"]))
        print(json.dumps(runs[-1]))
    got = {k: sum(r[k] for r in runs) / len(runs) for k in REFERENCE}
    failed = False
    for key, ref in REFERENCE.items():
        tol = REFERENCE_SCATTER[key]
        ok = abs(got[key] - ref) <= tol
        failed |= not ok
        print(f"{key}: mean {got[key]:.4f} of seeds {CHECK_SEEDS} vs reference mean {ref:.4f} "
              f"+- {tol:.4f} "
              f"({'ok' if ok else 'FAILED'})")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
