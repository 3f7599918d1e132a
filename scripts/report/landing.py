"""Radial landing distribution of a run per size class, from the LandingDistribution's
radial.csv or, when only landing records exist, binned here."""
import numpy as np

from .percentiles import BAND_FRACTIONS, binned_percentile, mass_band
from .run_data import LANDED

RECORD_BINS = 40  # radial bins when binning landing records here
CLASS_DECIMALS_MM = 3  # records whose diameters agree to 1 um form one size class


def distribution(run):
    """dict(source, from_m, to_m, mass_kg, mean_diameter_m, harmonic_mean_diameter_m or None,
    classes: {diameter_m: mass per bin}, records: {diameter_m: (radii, masses)} or None),
    or None when the run has neither file."""
    if run.landing:
        name, entry = next(iter(run.landing.items()))
        t = entry["table"]
        return {
            "source": t.path, "from_m": t["from_m"], "to_m": t["to_m"], "mass_kg": t["mass_kg"],
            "mean_diameter_m": t["mean_diameter_m"],
            "harmonic_mean_diameter_m": t["harmonic_mean_diameter_m"]
            if "harmonic_mean_diameter_m" in t else None,
            "classes": {d: t[column] for d, column in entry["classes"]},
            "records": _records(run),
        }
    records = _records(run)
    if not records:
        return None
    radii = np.concatenate([r for r, _ in records.values()])
    masses = np.concatenate([m for _, m in records.values()])
    top = radii.max() if radii.size and radii.max() > 0 else 1.0
    edges = np.linspace(0.0, top * (1.0 + 1e-9), RECORD_BINS + 1)
    total, _ = np.histogram(radii, edges, weights=masses)
    classes = {d: np.histogram(r, edges, weights=m)[0] for d, (r, m) in records.items()}
    md = sum(d * classes[d] for d in classes)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean_d = np.where(total > 0, md / total, np.nan)
        harmonic = np.where(total > 0, total / sum(classes[d] / d for d in classes), np.nan)
    return {"source": next(iter(run.landing_records.values())).path,
            "from_m": edges[:-1], "to_m": edges[1:], "mass_kg": total,
            "mean_diameter_m": mean_d, "harmonic_mean_diameter_m": harmonic,
            "classes": classes, "records": records}


def class_statistics(dist):
    """{diameter_m: {mass_kg, mean_radius_m, band_m, count}}: exact from records where they exist,
    from the bins (mass spread uniformly in a bin) otherwise."""
    out = {}
    records = dist["records"] or {}
    mid = 0.5 * (dist["from_m"] + dist["to_m"])
    for d, masses in dist["classes"].items():
        rec = _matching(records, d)
        if rec is not None:
            radii, m = rec
            total = float(m.sum())
            mean = float(np.sum(radii * m) / total) if total > 0 else float("nan")
            band = mass_band(radii, m)
            count = int(radii.size)
        else:
            total = float(masses.sum())
            mean = float(np.sum(mid * masses) / total) if total > 0 else float("nan")
            band = [binned_percentile(dist["from_m"], dist["to_m"], masses, p)
                    for p in BAND_FRACTIONS]
            count = None  # radial.csv counts particles per bin, not per class
        out[d] = {"mass_kg": total, "mean_radius_m": mean, "band_m": band, "count": count}
    return out


def _records(run):
    """{diameter_m: (landing radii, masses)} of the landed particles in the stock-line
    sink's records.csv, or None."""
    if not run.landing_records:
        return None
    t = next(iter(run.landing_records.values()))
    landed = t["reason"] == LANDED
    diameters = 2.0 * t["radius_m"][landed]
    radii = np.hypot(t["x_m"][landed], t["y_m"][landed])
    masses = t["mass_kg"][landed]
    return group_by_class(diameters, radii, masses)


def group_by_class(diameters, *columns):
    """{class diameter_m: tuple of `columns` restricted to the class}: particles whose
    diameters agree to CLASS_DECIMALS_MM (in mm) form one class (the feed's classes are
    exact diameters; the rounding only absorbs the last digits a CSV writes)."""
    keys = np.round(np.asarray(diameters, dtype=float) * 1000.0, CLASS_DECIMALS_MM) / 1000.0
    return {float(d): tuple(np.asarray(c)[keys == d] for c in columns) for d in np.unique(keys)}


def _matching(records, d):
    for key, value in records.items():
        if abs(key - d) <= 0.5 * 10.0 ** (-CLASS_DECIMALS_MM) / 1000.0 + 1e-12:
            return value
    return None
