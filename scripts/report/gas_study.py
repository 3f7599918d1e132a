"""The gas-influence study over seeds (issue 11, scripts/run-gas-study): each run reduced to
its compared numbers per size class (extract), then per gas setting the mean over its seeds,
the shift against the gas-off runs and whether the shift exceeds the seed-to-seed scatter
(summarise), as Markdown, JSON and plots (write).

A shift is claimed ("yes") only where Welch's t-test between the setting's seeds and the gas-off
seeds rejects "no shift" at the 5 % level (two-sided): |shift| > t_0.975(df) * se, with se the
standard error of the difference of the two means and df Welch-Satterthwaite's, rounded down
(conservative). With fewer than two seeds on either side nothing is claimed."""
import json
import math
import os
import re

import numpy as np

from . import landing
from .compare_classes import impact_classes
from .csvio import read_table
from .errors import BadInput
from .percentiles import mass_band
from .run_data import Run

REFERENCE = "off"
SEED_SUFFIX = re.compile(r"^(?P<setting>.+)-s(?P<seed>\d+)$")
BAND_KEYS = ("p2_275", "p50", "p97_725")
CROSSING_COLUMNS = ("plane", "radial_distance_m", "mass_kg", "diameter_m")
# Student's t, 97.5 % quantile, by degrees of freedom (standard tables); beyond 30: 1.96.
T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306,
        9: 2.262, 10: 2.228, 11: 2.201, 12: 2.179, 13: 2.160, 14: 2.145, 15: 2.131, 16: 2.120,
        17: 2.110, 18: 2.101, 19: 2.093, 20: 2.086, 25: 2.060, 30: 2.042}


# ---- one run -------------------------------------------------------------------------------
def extract(folder, name):
    """The study's numbers of one run folder (`burden run` or a burdenFoam case): outlet
    velocities, and per size class (diameter in mm as the key) the landing band and mean
    radius, each rod's impact band and each trajectory plane's radius band; "all" the same
    over every class."""
    match = SEED_SUFFIX.match(name)
    if not match:
        raise BadInput(f"{name}: expected a run name SETTING-sSEED (e.g. blower3-s2)")
    run = Run(folder)
    if run.summary.get("status") != "completed":
        raise BadInput(f"{run.summary_path}: status '{run.summary.get('status')}', expected "
                       f"'completed'")
    out = {"name": name, "setting": match["setting"], "seed": int(match["seed"]),
           "gas": _gas(folder), "wall_time_s": run.summary.get("wall_time_s"),
           "steps": run.summary.get("steps"),
           "outlet": {k: run.outlet(k) for k in ("surface_velocity_m_per_s",
                                                 "mean_velocity_m_per_s", "flow_width_m")},
           "classes": {}, "all": {"rods": {}, "planes": {}}}

    def entry(d):
        return out["classes"].setdefault(f"{1000.0 * d:g}", {"rods": {}, "planes": {}})

    dist = landing.distribution(run)
    if dist is None or not dist["records"]:
        raise BadInput(f"{folder}: no stock-line records (records.csv): the landing per size "
                       f"class needs them")
    for d, stats in landing.class_statistics(dist).items():
        entry(d)["landing"] = {"mass_kg": stats["mass_kg"], "mean_radius_m": stats["mean_radius_m"],
                               "band_m": stats["band_m"]}
    radii = np.concatenate([r for r, _ in dist["records"].values()])
    masses = np.concatenate([m for _, m in dist["records"].values()])
    out["all"]["landing"] = {"mass_kg": float(masses.sum()),
                             "mean_radius_m": float(np.sum(radii * masses) / masses.sum()),
                             "band_m": mass_band(radii, masses)}
    for rod, data in sorted(run.rods.items()):
        impacts = data.get("impacts")
        if impacts is None or "diameter_m" not in impacts:
            continue
        for d, stats in impact_classes(impacts).items():
            entry(d)["rods"][rod] = {"impacts": stats["impacts"], "band_m": stats["band_m"]}
        out["all"]["rods"][rod] = {"impacts": len(impacts),
                                   "band_m": mass_band(impacts["position_from_wall_m"],
                                                       impacts["mass_kg"])}
    for crossings, depths in _crossing_files(run):
        for plane, depth in enumerate(depths):
            at = crossings["plane"] == plane
            key = f"{depth:g}"
            r, m, dia = (crossings[c][at] for c in ("radial_distance_m", "mass_kg", "diameter_m"))
            out["all"]["planes"][key] = {"count": int(r.size), "band_m": mass_band(r, m)}
            for d, (rc, mc) in landing.group_by_class(dia, r, m).items():
                entry(d)["planes"][key] = {"count": int(rc.size), "band_m": mass_band(rc, mc)}
    return out


def _gas(folder):
    """{inletVelocity, rhoGas, nu} of a burdenFoam case folder, None for `burden run`'s."""
    files = {"inletVelocity": "constant/gasParameters", "rhoGas": "constant/couplingProperties",
             "nu": "constant/transportProperties"}
    if not os.path.exists(os.path.join(folder, files["rhoGas"])):
        return None
    gas = {}
    for key, rel in files.items():
        with open(os.path.join(folder, rel)) as f:
            found = re.search(r"^\s*%s\s+([-+0-9.eE]+)\s*;" % key, f.read(), re.M)
        if not found:
            raise BadInput(f"{os.path.join(folder, rel)}: expected an entry '{key} VALUE;'")
        gas[key] = float(found.group(1))
    return gas


def _crossing_files(run):
    """(crossings table, plane depths below the tip) of each trajectory-band instrument."""
    for name, lines in sorted(run.trajectory.items()):
        folder = os.path.dirname(lines.path)
        path = os.path.join(folder, "crossings.csv")
        if os.path.exists(path):
            yield read_table(path, CROSSING_COLUMNS), list(lines["depth_below_tip_m"])


# ---- over seeds ----------------------------------------------------------------------------
def quantities(extract_):
    """{quantity key: value} of one extract, flat: "outlet/surface_velocity_m_per_s",
    "CLASS/landing/p50", "CLASS/landing/mean", "CLASS/rod/NAME/p50", "CLASS/plane/DEPTH/p50"
    (CLASS a diameter in mm or "all")."""
    q = {f"outlet/{k}": v for k, v in extract_["outlet"].items() if v is not None}
    groups = dict(extract_["classes"])
    groups["all"] = extract_["all"]
    for cls, g in groups.items():
        if "landing" in g:
            q[f"{cls}/landing/mean"] = g["landing"]["mean_radius_m"]
            q.update({f"{cls}/landing/{k}": v for k, v in zip(BAND_KEYS, g["landing"]["band_m"])})
        for rod, r in g["rods"].items():
            q.update({f"{cls}/rod/{rod}/{k}": v for k, v in zip(BAND_KEYS, r["band_m"])})
        for depth, p in g["planes"].items():
            q.update({f"{cls}/plane/{depth}/{k}": v for k, v in zip(BAND_KEYS, p["band_m"])})
    return {k: float(v) for k, v in q.items() if v is not None and math.isfinite(v)}


def t975(df):
    if df < 1:
        return math.inf
    df = int(math.floor(df))
    if df > 30:
        return 1.96
    return T975.get(df) or T975[max(k for k in T975 if k <= df)]


def welch(a, b):
    """(shift = mean(b) - mean(a), half width of its 95 % interval, significant) for samples
    a (reference) and b; (shift, None, False) with fewer than two values on either side."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    shift = float(b.mean() - a.mean())
    if a.size < 2 or b.size < 2:
        return shift, None, False
    va, vb = a.var(ddof=1) / a.size, b.var(ddof=1) / b.size
    se = math.sqrt(va + vb)
    if se == 0.0:
        return shift, 0.0, shift != 0.0
    df = (va + vb) ** 2 / (va ** 2 / (a.size - 1) + vb ** 2 / (b.size - 1))
    half = t975(df) * se
    return shift, half, abs(shift) > half


def summarise(extracts):
    """{"settings": {name: {"seeds": [...], "gas": ..., "wall_time_s": mean}}, "quantities":
    {key: {setting: {"n", "mean", "sd", "shift", "half_width_95", "significant"}}}} against
    the REFERENCE setting's seeds."""
    by_setting = {}
    for e in extracts:
        by_setting.setdefault(e["setting"], []).append(e)
    if REFERENCE not in by_setting:
        raise BadInput(f"no '{REFERENCE}-sN' run among {sorted(e['name'] for e in extracts)}: "
                       f"the shifts are against the gas-off runs")
    values = {s: [quantities(e) for e in es] for s, es in by_setting.items()}
    keys = sorted({k for qs in values.values() for q in qs for k in q})
    out = {"reference": REFERENCE, "settings": {}, "quantities": {}}
    for s, es in sorted(by_setting.items()):
        walls = [e["wall_time_s"] for e in es if e.get("wall_time_s")]
        out["settings"][s] = {"seeds": sorted(e["seed"] for e in es), "gas": es[0]["gas"],
                              "wall_time_s": float(np.mean(walls)) if walls else None}
    for k in keys:
        ref = [q[k] for q in values[REFERENCE] if k in q]
        row = {}
        for s in sorted(values):
            v = [q[k] for q in values[s] if k in q]
            if not v:
                continue
            cell = {"n": len(v), "mean": float(np.mean(v)),
                    "sd": float(np.std(v, ddof=1)) if len(v) > 1 else None}
            if s != REFERENCE and ref:
                cell["shift"], cell["half_width_95"], cell["significant"] = welch(ref, v)
            row[s] = cell
        out["quantities"][k] = row
    return out


# ---- documents -----------------------------------------------------------------------------
def load_kept(folder):
    """Every NAME/study.json under `folder`."""
    found = []
    for name in sorted(os.listdir(folder)) if os.path.isdir(folder) else []:
        path = os.path.join(folder, name, "study.json")
        if os.path.exists(path):
            with open(path) as f:
                found.append(json.load(f))
    if not found:
        raise BadInput(f"{folder}: expected run extracts NAME/study.json (scripts/run-gas-study), "
                       f"found none")
    return found


def order_settings(names):
    """off first, then the blower speeds ascending, then the rest by name."""
    def key(s):
        m = re.match(r"^blower([0-9.]+)$", s)
        return (0, 0.0, s) if s == REFERENCE else (1, float(m[1]), s) if m else (2, 0.0, s)
    return sorted(names, key=key)


def _cell(c, scale, digits=1):
    if c is None or "shift" not in c:
        return "–"
    text = f"{scale * c['shift']:+.{digits}f}"
    if c["half_width_95"] is None:
        return text + " (1 seed)"
    return (text + f" ± {scale * c['half_width_95']:.{digits}f}"
            + (" **yes**" if c["significant"] else ""))


def _class_keys(summary):
    classes = {k.split("/")[0] for k in summary["quantities"] if not k.startswith("outlet/")}
    return sorted((c for c in classes if c != "all"), key=float) + ["all"]


def markdown(summary):
    settings = [s for s in order_settings(summary["settings"]) if s != REFERENCE]
    q = summary["quantities"]
    head = "| size class [mm] | " + " | ".join(settings) + " |"
    rule = "|---" * (len(settings) + 1) + "|"
    lines = ["## Settings and seeds", "",
             "| setting | gas (inletVelocity [m/s], rhoGas [kg/m³], nu [m²/s]) | seeds | "
             "mean wall time [s] |", "|---|---|---|---|"]
    for s in order_settings(summary["settings"]):
        info = summary["settings"][s]
        gas = "off" if info["gas"] is None else \
            f"{info['gas']['inletVelocity']:g}, {info['gas']['rhoGas']:g}, {info['gas']['nu']:g}"
        wall = f"{info['wall_time_s']:.0f}" if info["wall_time_s"] else "–"
        lines.append(f"| {s} | {gas} | {', '.join(map(str, info['seeds']))} | {wall} |")
    lines += ["", "Each cell: the shift of the setting's mean over its seeds against the gas-off "
              "mean, ± the half width of its 95 % interval (Welch); **yes** where the shift "
              "exceeds it.", ""]
    lines += ["## Outlet (virtual PIV at the camera gate)", "",
              "| quantity [m/s] | " + " | ".join(settings) + " |", rule]
    for k in ("surface_velocity_m_per_s", "mean_velocity_m_per_s"):
        row = q.get(f"outlet/{k}", {})
        lines.append(f"| {k} (off: {row[REFERENCE]['mean']:.3f}) | " if REFERENCE in row
                     else f"| {k} | ")
        lines[-1] += " | ".join(_cell(row.get(s), 1.0, 3) for s in settings) + " |"
    classes = _class_keys(summary)
    sections = [("Landing radius at the stock line, median [mm]", "landing/p50"),
                ("Landing radius at the stock line, mass mean [mm]", "landing/mean")]
    depths = sorted({k.split("/")[2] for k in q if "/plane/" in k}, key=float)
    sections += [(f"Trajectory band {d} m below the tip, median radius [mm]", f"plane/{d}/p50")
                 for d in depths]
    rods = sorted({k.split("/")[2] for k in q if "/rod/" in k})
    sections += [(f"Rod {r}, median impact position from the wall [mm]", f"rod/{r}/p50")
                 for r in rods]
    for title, tail in sections:
        lines += ["", f"## {title}", "", head, rule]
        for c in classes:
            row = q.get(f"{c}/{tail}", {})
            if not row:
                continue
            lines.append(f"| {c} | " + " | ".join(_cell(row.get(s), 1000.0) for s in settings)
                         + " |")
    return "\n".join(lines) + "\n"


def plot(summary, out):
    """shifts.png: per size class the landing median, the trajectory band's median in one
    plane and each rod's median against the gas setting, with their 95 % intervals."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    q = summary["quantities"]
    settings = [s for s in order_settings(summary["settings"]) if s != REFERENCE]
    depths = sorted({k.split("/")[2] for k in q if "/plane/" in k}, key=float)
    rods = sorted({k.split("/")[2] for k in q if "/rod/" in k})
    panels = [("landing median", "landing/p50")]
    # The band's plane 0.4 m below the tip where it exists: deeper, most of the stream has
    # reached the throat wall (the rig's r ~ 1.56 m from 0.6 m down) and the shifts flatten.
    plane = "0.4" if "0.4" in depths else (depths[0] if depths else None)
    panels += [(f"band median {plane} m below tip", f"plane/{plane}/p50")] if plane else []
    panels += [(f"{r} median", f"rod/{r}/p50") for r in rods]
    classes = _class_keys(summary)
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 4.2), squeeze=False)
    x = np.arange(len(settings))
    for ax, (title, tail) in zip(axes[0], panels):
        for i, c in enumerate(classes):
            row = q.get(f"{c}/{tail}", {})
            ys = [1000.0 * row[s]["shift"] if s in row and "shift" in row[s] else np.nan
                  for s in settings]
            es = [1000.0 * (row[s].get("half_width_95") or 0.0) if s in row else 0.0
                  for s in settings]
            offset = (i - 0.5 * (len(classes) - 1)) * 0.6 / max(len(classes), 1)
            ax.errorbar(x + offset, ys, yerr=es, fmt="o" if c != "all" else "ks", ms=3,
                        capsize=2, label=f"{c} mm" if c != "all" else "all")
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_xticks(x, settings, rotation=30)
        ax.set_title(title)
        ax.set_ylabel("shift against gas off [mm]")
    axes[0][0].legend(fontsize=7, ncol=2)
    fig.suptitle("Gas on against gas off, per size class (means over seeds, 95 % intervals)")
    fig.tight_layout()
    path = os.path.join(out, "shifts.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write(kept, out):
    """full-distribution.md, .json and shifts.png in `out` from the extracts under `kept`."""
    summary = summarise(load_kept(kept))
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "full-distribution.json"), "w") as f:
        json.dump(summary, f, indent=1, sort_keys=True)
    picture = plot(summary, out)
    md = os.path.join(out, "full-distribution.md")
    with open(md, "w") as f:
        f.write("# Gas influence on the full Table 1 distribution (generated by "
                "scripts/run-gas-study)\n\n")
        f.write(f"![shifts per size class]({os.path.basename(picture)})\n\n")
        f.write(markdown(summary))
    return md
