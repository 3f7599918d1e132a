"""PNG plots of one or several runs (overlaid, one colour per run). Each function returns the
file names it wrote and notes on what it skipped."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402

from . import landing, reference  # noqa: E402

DPI = 110
MAX_SCATTER_POINTS = 20000  # subsample a snapshot beyond this many particles
SNAPSHOT_MARKER_SIZE = 1.0
COLOURS = plt.rcParams["axes.prop_cycle"].by_key()["color"]
LINE_STYLES = {"lower": ":", "main": "-", "upper": "--"}
# Landing bins with fewer particles are greyed out in the mean-diameter curves: the mean of a
# handful of particles jumps between the size classes (15 to 18.5 mm on the demo's outer bins),
# while with 30 its standard error is under a fifth of the size spread.
MIN_PARTICLES_PER_BIN = 30
THIN_BIN_COLOUR = "0.75"


def colour(k):
    return COLOURS[k % len(COLOURS)]


def _save(fig, out, name):
    fig.tight_layout()
    fig.savefig(os.path.join(out, name), dpi=DPI)
    plt.close(fig)
    return name


def velocity_vs_tilt(runs, labels, ref, out):
    """Surface discharge velocity against tilt beside Table 3 (and Nagoya's mean velocity)."""
    notes, points = [], []
    for k, run in enumerate(runs):
        v = run.outlet("surface_velocity_m_per_s")
        if run.tilt_angle_deg is None or v is None or v != v:
            notes.append(f"{labels[k]}: no tilt angle or discharge velocity; not in the "
                         f"velocity plot")
            continue
        points.append((k, run.tilt_angle_deg, v, run.outlet("mean_velocity_m_per_s")))
    if not points:
        return [], notes
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    rig = ref["cases"]["onethird-scale"]["discharge_velocity_m_per_s"]
    ax.plot(rig["tilt_angle_deg"], rig["measured"], "ks", label="measured (Table 3)")
    ax.plot(rig["tilt_angle_deg"], rig["report_dem"], "k^", mfc="none",
            label="report's DEM (Table 3)")
    for k, tilt, v, mean in points:
        ax.plot([tilt], [v], "o", color=colour(k), label=f"{labels[k]} (surface)")
        if mean is not None and mean == mean:
            ax.plot([tilt], [mean], "x", color=colour(k), label=f"{labels[k]} (slab mean)")
    ax.set_xlabel("chute tilt angle from the vertical [°]")
    ax.set_ylabel("discharge velocity at the outlet [m/s]")
    ax.invert_xaxis()  # the report's tables run from 51.1° down
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return [_save(fig, out, "discharge_velocity.png")], notes


def rods(runs, labels, ref, out):
    """Mass per unit length along each rod with its 2.275 / 50 / 97.725 % lines."""
    # Rods of different cases are different rods even when they share a name.
    by_case = len({run.case_name for run in runs}) > 1
    keys = sorted({(run.case_name or "" if by_case else "", n) for run in runs
                   for n in list(run.rods) + list(run.rod_bands)})
    if not keys:
        return [], ["no metering rods in any run; rod plots skipped"]
    files, notes = [], []
    for case, name in keys:
        fig, ax = plt.subplots(figsize=(6.4, 4.0))
        drawn = False
        title = f"{case} rod '{name}'" if case else f"rod '{name}'"
        for k, run in enumerate(runs):
            if by_case and (run.case_name or "") != case:
                continue
            hist = run.rods.get(name, {}).get("histogram")
            if hist is not None and len(hist):
                width = hist["to_wall_m"] - hist["from_wall_m"]
                with np.errstate(invalid="ignore", divide="ignore"):
                    density = np.where(width > 0, hist["mass_kg"] / width, np.nan)
                ax.stairs(density, np.append(hist["from_wall_m"], hist["to_wall_m"][-1]) * 1e3,
                          color=colour(k), label=labels[k])
                drawn = True
            band = run.rod_bands.get(name)
            if band:
                for value, style in zip(band["band_m"], LINE_STYLES.values()):
                    if value == value:
                        ax.axvline(value * 1e3, color=colour(k), ls=style, lw=1)
                        drawn = True
                measured = reference.rod_reference(ref, run.case_name, run.tilt_angle_deg,
                                                   band["insertion_angle_deg"])
                if measured:
                    ax.axvspan(measured[0] * 1e3, measured[1] * 1e3, color="0.85", zorder=0,
                               label="measured band (Fig. 13)")
        if not drawn:
            plt.close(fig)
            notes.append(f"{title}: no histogram or band; plot skipped")
            continue
        ax.set_title(f"{title} (lines: 2.275 % dotted, 50 % solid, 97.725 % dashed)",
                     fontsize=9)
        ax.set_xlabel("position along the rod from the wall end [mm]")
        ax.set_ylabel("impact mass per length [kg/m]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        files.append(_save(fig, out, f"rod_{_safe(case) + '_' if case else ''}{_safe(name)}.png"))
    return files, notes


def trajectory(runs, labels, out):
    """Lower / main / upper lines against height, over a particle snapshot when one exists."""
    if not any(run.trajectory for run in runs):
        return [], ["no trajectory band in any run; trajectory plot skipped"]
    notes = []
    fig, ax = plt.subplots(figsize=(6.4, 5.0))
    for k, run in enumerate(runs):
        snap = run.snapshot()
        if snap is None:
            notes.append(f"{labels[k]}: no particle snapshot in VTK/; band drawn alone")
        else:
            path, points, _ = snap
            if len(points) > MAX_SCATTER_POINTS:
                points = points[np.random.default_rng(0).choice(len(points), MAX_SCATTER_POINTS,
                                                                replace=False)]
            ax.scatter(np.hypot(points[:, 0], points[:, 1]), points[:, 2],
                       s=SNAPSHOT_MARKER_SIZE, color=colour(k), alpha=0.25, lw=0,
                       label=f"{labels[k]}: {os.path.basename(path)}")
        for name, lines in run.trajectory.items():
            for line, style in LINE_STYLES.items():
                ax.plot(lines[f"{line}_radius_m"], lines["z_m"], ls=style, marker=".",
                        color=colour(k), label=f"{labels[k]} {name}: {line}")
    ax.set_xlabel("distance from the furnace axis r [m]")
    ax.set_ylabel("height z [m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=6)
    return [_save(fig, out, "trajectory_band.png")], notes


def landing_distribution(runs, labels, out):
    """Mass fraction per size class and mean diameters against the landing radius."""
    dists = [(k, landing.distribution(run)) for k, run in enumerate(runs)]
    dists = [(k, d) for k, d in dists if d is not None]
    if not dists:
        return [], ["no landing distribution in any run; landing plot skipped"]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(6.4, 7.0), sharex=True)
    styles = ["-", "--", ":", "-."]
    for k, d in dists:
        edges = np.append(d["from_m"], d["to_m"][-1])
        for c, (diameter, masses) in enumerate(sorted(d["classes"].items())):
            total = masses.sum()
            if total > 0:
                top.stairs(masses / total, edges, color=plt.cm.viridis(c / max(1, len(
                    d["classes"]) - 1)), ls=styles[k % len(styles)],
                    label=f"{labels[k]}: d = {diameter * 1e3:g} mm")
        mid = 0.5 * (d["from_m"] + d["to_m"])
        thin = _thin_bins(runs[k], d)
        for key, marker, name in (("mean_diameter_m", "o-", "mass mean"),
                                  ("harmonic_mean_diameter_m", "s--", "harmonic (d32)")):
            if d[key] is None:
                continue
            diameter_mm = d[key] * 1e3
            bottom.plot(mid, np.where(thin, np.nan, diameter_mm), marker, ms=3, color=colour(k),
                        mfc=colour(k) if marker[0] == "o" else "none",
                        label=f"{labels[k]}: {name}")
            if thin.any():
                bottom.plot(mid[thin], diameter_mm[thin], marker[0], ms=3, mfc="none",
                            color=THIN_BIN_COLOUR)
        if thin.any():
            bottom.plot([], [], "o", ms=3, mfc="none", color=THIN_BIN_COLOUR,
                        label=f"{labels[k]}: bins of < {MIN_PARTICLES_PER_BIN} particles")
    top.set_ylabel("mass fraction of the size class per bin")
    top.legend(fontsize=6, ncol=2)
    top.grid(alpha=0.3)
    bottom.set_xlabel("landing radius from the axis [m]")
    bottom.set_ylabel("mean diameter [mm]")
    bottom.legend(fontsize=7)
    bottom.grid(alpha=0.3)
    return [_save(fig, out, "landing_distribution.png")], []


def _thin_bins(run, dist):
    """Bins with some but fewer than MIN_PARTICLES_PER_BIN landed particles (none marked when
    the run has no counts): radial.csv's count column, else the landing records binned."""
    edges = np.append(dist["from_m"], dist["to_m"][-1])
    counts = None
    if run.landing:
        table = next(iter(run.landing.values()))["table"]
        if "count" in table:
            counts = np.asarray(table["count"], dtype=float)
    if counts is None and dist["records"]:
        radii = np.concatenate([r for r, _ in dist["records"].values()])
        counts = np.histogram(radii, edges)[0].astype(float)
    if counts is None or len(counts) != len(dist["from_m"]):
        return np.zeros(len(dist["from_m"]), dtype=bool)
    return (counts > 0) & (counts < MIN_PARTICLES_PER_BIN)


def mass_flow(runs, labels, out):
    """Outlet mass flow over time, one line per run and instrument."""
    if not any(run.mass_flow for run in runs):
        return [], ["no outlet mass flow in any run; mass-flow plot skipped"]
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for k, run in enumerate(runs):
        for name, t in run.mass_flow.items():
            if len(t):
                ax.stairs(t["mass_flow_kg_per_s"], np.append(t["t_start_s"], t["t_end_s"][-1]),
                          color=colour(k), label=f"{labels[k]} {name}")
        feed = run.parameters["mass_flow_kg_per_s"]
        if feed is not None:
            ax.axhline(feed, color=colour(k), ls=":", label=f"{labels[k]}: feed setting")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("mass flow through section A–A [kg/s]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return [_save(fig, out, "mass_flow.png")], []


def all_plots(runs, labels, ref, out):
    files, notes = [], []
    for make in (lambda: velocity_vs_tilt(runs, labels, ref, out),
                 lambda: rods(runs, labels, ref, out),
                 lambda: trajectory(runs, labels, out),
                 lambda: landing_distribution(runs, labels, out),
                 lambda: mass_flow(runs, labels, out)):
        f, n = make()
        files += f
        notes += n
    return files, notes


def _safe(name):
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in name)


def validation_velocity(v, out, name="validation_velocity.png"):
    """The validation's discharge velocities against tilt (docs/validation.md): Table 3, the
    report's DEM, each contact model's prediction, and the primary model's assumption band as
    a bar (every one-at-a-time band run together, the point included). `v` is what
    validation.build returns."""
    tilts = list(v["discharge_velocity_m_per_s"])
    x = [float(t) for t in tilts]
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    ax.plot(x, [v["measured"]["discharge_velocity_m_per_s"][t] for t in tilts], "ks",
            ms=8, label="measured (Table 3)")
    ax.plot(x, [v["report_dem"]["discharge_velocity_m_per_s"][t] for t in tilts], "k^",
            mfc="none", label="report's DEM")
    models = [(v["contact_model"], v, True)] + [(m, r, False) for m, r in v["variants"].items()]
    bands = v.get("bands", {}).get("discharge_velocity_m_per_s", {})
    for k, (model, r, primary) in enumerate(models):
        pts = [(float(t), r["discharge_velocity_m_per_s"].get(t)) for t in tilts]
        pts = [(t, y) for t, y in pts if y is not None]
        if not pts:
            continue
        offset = 0.08 * k  # side by side, not on top of each other
        label = f"burden, {model}" + (" (primary; bar: assumption band)" if primary else "")
        ax.plot([t - offset for t, _ in pts], [y for _, y in pts], "o", color=colour(k),
                label=label)
        if primary:
            for t, y in pts:
                band = bands.get(f"{t:g}")
                if band:
                    ax.plot([t, t], band, "-", color=colour(k), lw=2, alpha=0.5)
    ax.set_xlabel("chute tilt angle from the vertical [°]")
    ax.set_ylabel("surface discharge velocity at the outlet [m/s]")
    ax.invert_xaxis()
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, out, name)
