"""validation.json and its Table-3-style Markdown: the runs of cases/onethird-scale at tilts
51.1 / 49.3 / 47.4 and cases/nagoya3 at 51.1 beside the report's measurements and DEM. Runs are
identified by the case name and tilt in their summary.json, never by their folder names."""
import json
import os

from . import reference
from .errors import BadInput
from .tables import fmt, table

RIG, NAGOYA = "onethird-scale", "nagoya3"
PRIMARY_MODEL = "linear"  # the report's model, eq. (4) (issue 8, item 7); others are variants
MODEL_NAMES = {"linear": "linear, eq. (4)", "hertz": "Hertz-Mindlin", None: "case file's model"}
# Assumed dimensions with a plausible range (docs/cases.md, "Plausible ranges"): a band run
# overrides exactly one of these keys, at one end of its range, and nothing else.
ASSUMPTIONS = {
    "chute length": "furnace.chute.length_m",
    "chute radius": "furnace.chute.radius_m",
    "bottom offset": "furnace.chute.bottom_offset_m",
    "entry speed (feeder drop)": "feed.drop_height_m",
    "throat radius": "furnace.throat.radius_m",
}
# The rod height's ends need no run: rods are non-intrusive, and a case carries rods at both
# ends of the range beside the rod itself, named <rod>_band_lo / <rod>_band_hi.
ROD_HEIGHT = "rod height"
BAND_ROD = "_band_"


def _key(tilt):
    return f"{tilt:g}"


def find_run(runs, case, tilt):
    """The one run of `case` at `tilt`; BadInput when two runs claim the same point."""
    found = [r for r in runs if r.case_name == case and reference.same_tilt(r.tilt_angle_deg,
                                                                             tilt)]
    if len(found) > 1:
        raise BadInput(f"{found[0].summary_path} and {found[1].summary_path}: both are runs of "
                       f"case '{case}' at tilt {tilt:g}°; give one run per validation point")
    return found[0] if found else None


def contact_model(run):
    """The run's normal contact model ("linear", "hertz"), None where its case file is absent."""
    model = run.case_value("contact.normal")
    return model if isinstance(model, str) else None


def is_full_case(run, ref):
    """All the sizes of the case's table (Table 1 / Table 2) and at least one rotation."""
    sizes = run.case_value("feed.sizes.diameters_mm")
    rotations = run.case_value("charging.rotations")
    table = ref["cases"].get(run.case_name or "", {}).get("sizes_mm")
    return (isinstance(sizes, list) and table is not None and
            sorted(float(d) for d in sizes) == sorted(table) and
            isinstance(rotations, (int, float)) and rotations >= 1.0 - 1e-9)


def case_set(runs, ref):
    full = [is_full_case(r, ref) for r in runs]
    return "full" if full and all(full) else "reduced" if not any(full) else "mixed"


def band_assumption(run):
    """The assumption a band run moves (its one override among ASSUMPTIONS), None for a
    prediction run."""
    keys = {a.split("=", 1)[0].strip() for a in run.summary.get("overrides", []) or []
            if isinstance(a, str)}
    moved = [name for name, key in ASSUMPTIONS.items() if key in keys]
    if len(moved) > 1:
        raise BadInput(f"{run.summary_path}: a band run moves one assumption at a time; this one "
                       f"moves {', '.join(moved)}")
    return moved[0] if moved else None


def build(runs, ref):
    """Predictions of the primary contact model (the report's linear eq. (4) where runs of it
    are given) at the top level with their assumption bands; each other model's predictions
    under variants.<model>."""
    groups = {}
    for r in runs:
        groups.setdefault(contact_model(r), []).append(r)
    primary = PRIMARY_MODEL if PRIMARY_MODEL in groups else next(iter(groups), None)
    # Band runs may stop early (their numbers are measured by then): the case set is that of
    # the prediction runs.
    out = {"source": ref["source"],
           "case_set": case_set([r for r in runs if band_assumption(r) is None], ref),
           "contact_model": primary, "measured": {}, "report_dem": {}}
    points = [r for r in groups.get(primary, []) if band_assumption(r) is None]
    band_runs = [r for r in groups.get(primary, []) if r not in points]
    out.update(_model_results(points, ref, out))
    out.update(_bands(out, points, band_runs, ref))
    out["band_runs"] = {r.folder: band_assumption(r) for r in band_runs}
    out["variants"] = {str(m): _model_results([r for r in g if band_assumption(r) is None],
                                              ref, None)
                       for m, g in groups.items() if m != primary}
    return out


def _flat(results):
    """(quantity, tilt, index) -> value of one model's compared predictions (index: the rod
    band's percentile, 0-2)."""
    return _flat_any({key: results[key] for key in QUANTITY_NAMES})


def _flat_any(nested, is_value=lambda x: not isinstance(x, list)):
    """_flat for anything in the predictions' layout (bands, names, flags): a dict is by tilt,
    a list that is not itself one value is by percentile."""
    flat = {}
    for key, x in nested.items():
        if isinstance(x, dict):
            flat.update({(key, t, None): y for t, y in x.items()})
        elif not is_value(x):
            flat.update({(key, None, k): y for k, y in enumerate(x) if y is not None})
        else:
            flat[(key, None, None)] = x
    return flat


def _flat_bands(bands):
    """_flat_any for the bands, whose values are [lo, hi] pairs: a scalar quantity's band (the
    Nagoya velocity) is one pair, not a list of percentiles."""
    return _flat_any(bands, is_value=lambda x: not any(isinstance(e, list) for e in x))


def _nest(flat):
    """The inverse of _flat for any values (bands, names, flags): the predictions' layout."""
    out = {}
    for (key, tilt, k), x in flat.items():
        if tilt is not None:
            out.setdefault(key, {})[tilt] = x
        elif k is not None:
            out.setdefault(key, [None, None, None])[k] = x
        else:
            out[key] = x
    return out


def _measured_flat(measured):
    """The measurements in _flat's keys; the rod's [from, to] are its 2.275 and 97.725 %."""
    flat = _flat_any({k: x for k, x in measured.items() if k != "rod_band_47_4_m"})
    lo, hi = measured["rod_band_47_4_m"]
    flat[("rod_band_47_4_m", None, 0)] = lo
    flat[("rod_band_47_4_m", None, 2)] = hi
    return flat


def _bands(v, points, band_runs, ref):
    """bands (the [lo, hi] every assumption together spans, the point prediction included),
    bands_by_assumption, dominant_assumption (the widest one-at-a-time span) and
    measured_inside_band, in the predictions' layout."""
    point = _flat(v)
    spans = {}  # flat key -> assumption -> [lo, hi]

    def add(assumption, values):
        for k, x in values.items():
            if x is None or point.get(k) is None:
                continue
            lo, hi = spans.setdefault(k, {}).get(assumption, [point[k], point[k]])
            spans[k][assumption] = [min(lo, x), max(hi, x)]

    for run in band_runs:
        add(band_assumption(run), _flat(_model_results([run], ref, None)))
    rod_ref = ref["cases"][RIG]["rod_band_m"]
    rod_run = find_run(points, RIG, rod_ref["tilt_angle_deg"])
    if rod_run is not None:
        for band in _rod_band(rod_run, rod_ref, band_rods=True):
            add(ROD_HEIGHT, {("rod_band_47_4_m", None, k): x for k, x in enumerate(band)})
    measured_flat = _measured_flat(v["measured"])
    bands, dominant, inside = {}, {}, {}
    for k, by in spans.items():
        bands[k] = [min(lo for lo, _ in by.values()), max(hi for _, hi in by.values())]
        widest = max(by, key=lambda a: (by[a][1] - by[a][0], a))
        dominant[k] = widest if by[widest][1] > by[widest][0] else None
        m = measured_flat.get(k)
        inside[k] = None if m is None else bands[k][0] <= m <= bands[k][1]
    return {"bands": _nest(bands), "bands_by_assumption": _nest({k: spans[k] for k in spans}),
            "dominant_assumption": _nest(dominant), "measured_inside_band": _nest(inside)}


def _model_results(runs, ref, reference_out):
    """The predictions and their errors from one model's runs; the measurements and the
    report's DEM go into reference_out when given."""
    rig = ref["cases"][RIG]
    nagoya = ref["cases"][NAGOYA]
    v_ref, w_ref, rod_ref = rig["discharge_velocity_m_per_s"], rig["flow_width_m"], rig["rod_band_m"]
    out = {"runs": {}, "missing": []}
    measured = reference_out["measured"] if reference_out else {}
    report_dem = reference_out["report_dem"] if reference_out else {}

    def use(case, tilt):
        run = find_run(runs, case, tilt)
        label = f"{case} {_key(tilt)}"
        if run is None:
            if label not in out["missing"]:
                out["missing"].append(label)
        else:
            out["runs"][label] = run.folder
        return run

    velocities, v_errors = {}, {}
    for tilt, value in zip(v_ref["tilt_angle_deg"], v_ref["measured"]):
        run = use(RIG, tilt)
        v = _finite(run.outlet("surface_velocity_m_per_s")) if run else None
        velocities[_key(tilt)] = v
        v_errors[_key(tilt)] = reference.error_percent(v, value)
    out["discharge_velocity_m_per_s"] = velocities
    out["discharge_velocity_error_percent"] = v_errors
    measured["discharge_velocity_m_per_s"] = _by_tilt(v_ref, "measured")
    report_dem["discharge_velocity_m_per_s"] = _by_tilt(v_ref, "report_dem")

    widths, w_errors, long_widths, long_errors = {}, {}, {}, {}
    for tilt, value in zip(w_ref["tilt_angle_deg"], w_ref["measured"]):
        run = use(RIG, tilt)
        w = _finite(run.outlet("flow_width_m")) if run else None
        widths[_key(tilt)] = w
        w_errors[_key(tilt)] = reference.error_percent(w, value)
        # The second reading, along the section's long axis (docs/instruments.md, FlowWidth):
        # shown beside the compared one, not judged.
        lw = _finite(run.outlet("flow_width_long_axis_m")) if run else None
        long_widths[_key(tilt)] = lw
        long_errors[_key(tilt)] = reference.error_percent(lw, value)
    out["flow_width_m"] = widths
    out["flow_width_error_percent"] = w_errors
    out["flow_width_long_axis_m"] = long_widths
    out["flow_width_long_axis_error_percent"] = long_errors
    measured["flow_width_m"] = _by_tilt(w_ref, "measured")
    report_dem["flow_width_m"] = _by_tilt(w_ref, "report_dem")

    n_ref = nagoya["discharge_velocity_m_per_s"]
    run = use(NAGOYA, n_ref["tilt_angle_deg"][0])
    mean = _finite(run.outlet("mean_velocity_m_per_s")) if run else None
    out["nagoya_velocity_m_per_s"] = mean
    out["nagoya_surface_velocity_m_per_s"] = (
        _finite(run.outlet("surface_velocity_m_per_s")) if run else None)
    out["nagoya_velocity_error_percent"] = reference.error_percent(mean, n_ref["measured"][0])
    measured["nagoya_velocity_m_per_s"] = n_ref["measured"][0]
    report_dem["nagoya_velocity_m_per_s"] = n_ref["report_dem"][0]

    run = use(RIG, rod_ref["tilt_angle_deg"])
    band = _rod_band(run, rod_ref) if run else None
    lo, hi = rod_ref["measured_from_wall_m"]
    out["rod_band_47_4_m"] = band
    out["rod_band_47_4_error_percent"] = (
        {"p2_275": reference.error_percent(band[0], lo),
         "p97_725": reference.error_percent(band[2], hi)} if band else None)
    measured["rod_band_47_4_m"] = [lo, hi]

    # Every rig run's share of the feed that leaves through the outlet (target 0.99).
    fractions = {}
    for r in sorted((r for r in runs if r.case_name == RIG and r.tilt_angle_deg is not None),
                    key=lambda r: -r.tilt_angle_deg):
        fractions[_key(r.tilt_angle_deg)] = _finite(r.outlet("fraction_of_feed"))
    out["outlet_fraction_of_feed"] = fractions
    return out


def _rod_band(run, rod_ref, band_rods=False):
    """The band of the run's rod at the reference's insertion angle; with band_rods, the
    bands of the rods at the ends of its height range instead (a list)."""
    found = []
    for name, rod in sorted(run.rod_bands.items()):
        angle = rod["insertion_angle_deg"]
        if (angle is not None and reference.same_tilt(angle, rod_ref["insertion_angle_deg"]) and
                (BAND_ROD in name) == band_rods):
            found.append([_finite(b) for b in rod["band_m"]])
    return found if band_rods else (found[0] if found else None)


def _finite(x):
    return x if x is not None and x == x else None


def _by_tilt(entry, column):
    return {_key(t): v for t, v in zip(entry["tilt_angle_deg"], entry[column])}


def markdown(v):
    """Table 3 side by side (measured, report's DEM, burden per contact model), then width,
    Nagoya, rod and the outlet fraction of the feed."""
    def cell(value, error, digits=2, scale=1.0):
        if value is None:
            return "– (no run)"
        return f"{fmt(value, digits, scale)} ({fmt(error, 1, signed=True)} %)"

    def long_axis_cell(r, t):
        if r["flow_width_long_axis_m"].get(t) is None and r["flow_width_m"].get(t) is not None:
            return "– (run made before the long axis)"
        return cell(r["flow_width_long_axis_m"].get(t),
                    r["flow_width_long_axis_error_percent"].get(t), 1, 1e3)

    primary = v["contact_model"]
    models = [(f"{MODEL_NAMES.get(primary, primary)} (primary)" if v["variants"]
               else MODEL_NAMES.get(primary, primary), v)]
    models += [(f"{MODEL_NAMES.get(m, m)} (variant)", r) for m, r in v["variants"].items()]
    tilts = list(v["discharge_velocity_m_per_s"])
    parts = ["# Validation against the report", "",
             f"Source: {v['source']}.", "",
             f"Case set: **{v['case_set']}** (full: every size class of Table 1 / Table 2 and "
             "one rotation). Errors are (burden − measured) / measured. Generated by "
             "`scripts/burden_report.py report ... --validation`; do not edit by hand.", "",
             f"Contact model of the predictions: **{MODEL_NAMES.get(primary, primary)}**" +
             (("; variants: " + ", ".join(MODEL_NAMES.get(m, m) for m in v["variants"]))
              if v["variants"] else "") + ".", "",
             "## Discharge velocity at the chute outlet, 1/3-scale rig (Table 3) [m/s]", "",
             table(["tilt angle [°]"] + tilts,
                   [["measured (PIV, surface)"] +
                    [fmt(v["measured"]["discharge_velocity_m_per_s"][t], 2) for t in tilts],
                    ["report's DEM"] +
                    [fmt(v["report_dem"]["discharge_velocity_m_per_s"][t], 2) for t in tilts]] +
                   [[f"burden, {name}" if len(models) > 1 else "burden (surface, camera side)"] +
                    [cell(r["discharge_velocity_m_per_s"][t],
                          r["discharge_velocity_error_percent"][t]) for t in tilts]
                    for name, r in models]), ""]
    wt = list(v["flow_width_m"])
    parts += ["## Flow width at the outlet, 1/3-scale rig [mm]", "",
              "Compared: the width across the chute (lateral). Beside it, not judged: the "
              "width along the outlet section's long axis, the other reading of the report's "
              "camera (docs/instruments.md, FlowWidth).", "",
              table(["tilt angle [°]", "measured", "report's DEM"] +
                    [f"burden, {name}" if len(models) > 1 else "burden" for name, _ in models] +
                    [f"long axis, {name}" if len(models) > 1 else "burden, long axis"
                     for name, _ in models],
                    [[t, fmt(v["measured"]["flow_width_m"][t], 0, 1e3),
                      fmt(v["report_dem"]["flow_width_m"][t], 0, 1e3)] +
                     [cell(r["flow_width_m"][t], r["flow_width_error_percent"][t], 1, 1e3)
                      for _, r in models] +
                     [long_axis_cell(r, t) for _, r in models]
                     for t in wt]), ""]
    parts += ["## Nagoya No. 3, mean particle velocity after discharge, tilt 51.1° [m/s]", "",
              table(["model", "measured (PIV)", "report's DEM", "burden (slab mean)",
                     "burden (surface)"],
                    [[name, fmt(v["measured"]["nagoya_velocity_m_per_s"], 2),
                      fmt(v["report_dem"]["nagoya_velocity_m_per_s"], 2),
                      cell(r["nagoya_velocity_m_per_s"], r["nagoya_velocity_error_percent"]),
                      fmt(r["nagoya_surface_velocity_m_per_s"], 2)] for name, r in models]), ""]
    lo, hi = v["measured"]["rod_band_47_4_m"]
    rows = [["measured (Fig. 13, approximate)", fmt(lo, 0, 1e3), "–", fmt(hi, 0, 1e3)]]
    for name, r in models:
        band, err = r["rod_band_47_4_m"], r["rod_band_47_4_error_percent"]
        label = f"burden, {name}" if len(models) > 1 else "burden"
        rows.append([label] + ([cell(band[0], err["p2_275"], 0, 1e3), fmt(band[1], 0, 1e3),
                                cell(band[2], err["p97_725"], 0, 1e3)]
                               if band else ["– (no run)"] * 3))
    parts += ["## Rod at 0°, 1/3-scale rig, tilt 47.4°: band from the wall [mm]", "",
              table(["", "2.275 %", "50 %", "97.725 %"], rows), ""]
    fraction_tilts = sorted({t for _, r in models for t in r["outlet_fraction_of_feed"]},
                            key=lambda t: -float(t))
    if fraction_tilts:
        parts += ["## Share of the feed that leaves through the outlet, 1/3-scale rig "
                  "(target ≥ 0.99)", "",
                  table(["tilt angle [°]"] + fraction_tilts,
                        [[name] + [fmt(r["outlet_fraction_of_feed"].get(t), 3)
                                   for t in fraction_tilts] for name, r in models]), ""]
    parts += _band_section(v)
    for name, r in models:
        if r["missing"]:
            parts += [f"Missing runs ({name}): " + ", ".join(r["missing"]) + ".", ""]
    for name, r in models:
        parts += [f"Runs used ({name}):", ""] + [f"- {k}: `{p}`" for k, p in r["runs"].items()]
        parts += [""]
    return "\n".join(parts)


QUANTITY_NAMES = {"discharge_velocity_m_per_s": ("discharge velocity", "m/s", 3, 1.0),
                  "flow_width_m": ("flow width", "mm", 0, 1e3),
                  "nagoya_velocity_m_per_s": ("Nagoya velocity", "m/s", 3, 1.0),
                  "rod_band_47_4_m": ("rod 0°, 47.4°", "mm", 0, 1e3)}
PERCENTILES = ("2.275 %", "50 %", "97.725 %")


def _band_section(v):
    """Point prediction, band, measurement, inside or not, and the dominant assumption."""
    head = ["## Assumption bands (primary model)", ""]
    if not v["bands"]:
        return head + ["No band runs were given: the predictions have no assumption band yet "
                       "(docs/cases.md, \"Plausible ranges\", lists the ranges).", ""]
    point, bands = _flat(v), _flat_bands(v["bands"])
    dominant, inside = _flat_any(v["dominant_assumption"]), _flat_any(v["measured_inside_band"])
    measured, report_dem = _measured_flat(v["measured"]), _flat_any(v["report_dem"])
    rows = []
    for k, (lo, hi) in bands.items():
        name, unit, digits, scale = QUANTITY_NAMES[k[0]]
        where = f"{k[1]}°" if k[1] is not None else PERCENTILES[k[2]] if k[2] is not None else ""
        flag = inside.get(k)
        rows.append([f"{name} {where} [{unit}]", fmt(point.get(k), digits, scale),
                     f"[{fmt(lo, digits, scale)}, {fmt(hi, digits, scale)}]",
                     fmt(measured.get(k), digits, scale), fmt(report_dem.get(k), digits, scale),
                     "–" if flag is None else "yes" if flag else "**no**",
                     dominant.get(k) or "– (no assumption moves it)"])
    return head + [table(["quantity", "prediction", "band", "measured", "report's DEM",
                          "measured inside", "dominant assumption"], rows), ""]


def write(runs, ref, json_path, md_path, plot_dir=None):
    """validation.json and validation.md; with plot_dir, the velocity plot there too."""
    v = build(runs, ref)
    if plot_dir:
        from . import plots  # matplotlib only where a plot is asked for
        os.makedirs(plot_dir, exist_ok=True)
        plots.validation_velocity(v, plot_dir)
    for path in (json_path, md_path):
        if path and os.path.dirname(path):
            os.makedirs(os.path.dirname(path), exist_ok=True)
    if json_path:
        with open(json_path, "w") as f:
            json.dump(v, f, indent=2)
            f.write("\n")
    if md_path:
        with open(md_path, "w") as f:
            f.write(markdown(v))
    return v
