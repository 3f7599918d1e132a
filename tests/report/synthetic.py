"""Synthetic run folders in the documented formats (docs/instruments.md, docs/output.md) for the
report tests: every number is chosen here, so the tests know the answers."""
import json
import os
import struct

import numpy as np

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts",
                      "burden_report.py")
ROD_BIN_M = 0.05
LANDING_BIN_M = 0.1
LANDING_BINS = 30
CLASS_DIAMETERS_MM = (5, 10, 20)
PLANE_DEPTHS_M = (0.2, 0.5, 1.0)


def write_csv(path, header, rows):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(",".join(header) + "\n")
        for row in rows:
            f.write(",".join(f"{x:.9g}" if isinstance(x, float) else str(x) for x in row) + "\n")


def instrument(run, name, time, file):
    return os.path.join(run, "postProcessing", "burden", name, time, file)


def make_run(folder, case="onethird-scale", tilt=51.1, surface_v=3.2, mean_v=2.9, width_m=0.2,
             rod_band_m=(0.30, 0.45, 0.60), rod_angle_deg=0.0, band_shift_m=(0.0, 0.0, 0.0),
             landing_shift_bins=0, with_instruments=True, with_vtp=True, with_records=True,
             overrides=(), case_toml=None, fraction_of_feed=None, extra_rods=()):
    """A run folder as `burden run` leaves it. The rod band is given exactly in summary.json;
    the trajectory lines are r = 1 + depth + shift; each size class lands in a block of bins
    starting at bin 5 + 3 k + landing_shift_bins. `overrides` are the --set assignments the
    summary records, `case_toml` the text of the run's copy of its case file."""
    os.makedirs(folder, exist_ok=True)
    if case_toml is not None:
        with open(os.path.join(folder, "case.toml"), "w") as f:
            f.write(case_toml)
    summary = {
        "status": "completed", "simulated_time_s": 2.0,
        "case": f"cases/{case}/case.toml",
        "charging": {"tilt_angle_deg": [tilt], "rotation_speed_rpm": 13.4},
        "feed": {"mass_flow_kg_per_s": 60.2},
        "mass_kg": {"inserted": 100.0, "in_system": 30.0, "deleted": 69.5, "out_of_domain": 0.5},
        "outlet": {"surface_velocity_m_per_s": surface_v, "mean_velocity_m_per_s": mean_v,
                   "flow_width_m": width_m, "mass_flow_kg_per_s": 59.0, "piv_frames": 4},
        "rods": [{"name": "rod0", "band_m": list(rod_band_m), "impacts": 5, "mass_kg": 1.0,
                  "insertion_angle_deg": rod_angle_deg}],
        "overrides": list(overrides),
    }
    summary["rods"] += [{"name": name, "band_m": list(band), "impacts": 5, "mass_kg": 1.0,
                         "insertion_angle_deg": rod_angle_deg} for name, band in extra_rods]
    if fraction_of_feed is not None:
        summary["outlet"]["fraction_of_feed"] = fraction_of_feed
    with open(os.path.join(folder, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    if not with_instruments:
        return folder
    piv = [[0.25 + 0.01 * k, 0.0, 100, 30, surface_v, surface_v + 0.1, mean_v, mean_v + 0.1, 1.5]
           for k in range(4)]
    write_csv(instrument(folder, "outletPIV", "0.25", "frames.csv"),
              ["time_s", "azimuth_rad", "slab_count", "surface_count", "surface_velocity_m_per_s",
               "surface_speed_m_per_s", "mean_velocity_m_per_s", "mean_speed_m_per_s",
               "slab_mass_kg"], piv)
    write_csv(instrument(folder, "flowWidth", "0.25", "frames.csv"),
              ["time_s", "azimuth_rad", "count", "edge_low_m", "edge_high_m", "mean_diameter_m",
               "width_m"],
              [[0.25, 0.0, 100, -0.1, 0.09, 0.01, width_m]])
    write_csv(instrument(folder, "outletMassFlow", "0", "mass_flow.csv"),
              ["t_start_s", "t_end_s", "forward_mass_kg", "backward_mass_kg", "forward_count",
               "backward_count", "mass_flow_kg_per_s"],
              [[0.1 * k, 0.1 * (k + 1), 5.9, 0.0, 50, 0, 59.0] for k in range(10)])
    positions = [0.3, 0.4, 0.45, 0.5, 0.6]
    write_csv(instrument(folder, "rod0", "0.5", "impacts.csv"),
              ["time_s", "id", "position_from_wall_m", "mass_kg", "diameter_m", "vx_m_per_s",
               "vy_m_per_s", "vz_m_per_s"],
              [[0.5 + 0.01 * k, k, x, 0.2, 0.01, 1.0, 0.0, -3.0] for k, x in enumerate(positions)])
    hist = [[ROD_BIN_M * k, ROD_BIN_M * (k + 1),
             0.2 * sum(ROD_BIN_M * k <= x < ROD_BIN_M * (k + 1) for x in positions),
             sum(ROD_BIN_M * k <= x < ROD_BIN_M * (k + 1) for x in positions)] for k in range(20)]
    write_csv(instrument(folder, "rod0", "0.5", "histogram.csv"),
              ["from_wall_m", "to_wall_m", "mass_kg", "count"], hist)
    lines = []
    for depth in PLANE_DEPTHS_M:
        r = [1.0 + depth + s for s in (0.0, 0.05, 0.1)]
        r = [x + s for x, s in zip(r, band_shift_m)]
        lines.append([depth, 1.5 - depth, 50, 2.0] + r + [1.6 - x for x in r])
    write_csv(instrument(folder, "trajectory", "0.5", "lines.csv"),
              ["depth_below_tip_m", "z_m", "count", "mass_kg", "lower_radius_m", "main_radius_m",
               "upper_radius_m", "lower_from_wall_m", "main_from_wall_m", "upper_from_wall_m"],
              lines)
    write_csv(instrument(folder, "trajectory", "0.5", "crossings.csv"),
              ["time_s", "id", "plane", "x_m", "y_m", "z_m", "radial_distance_m", "mass_kg",
               "diameter_m"], [[0.6, 1, 0, 1.2, 0.0, 1.3, 1.2, 0.04, 0.01]])
    write_csv(instrument(folder, "landing", "0.6", "radial.csv"), radial_header(),
              radial_rows(landing_shift_bins))
    if with_records:
        write_csv(instrument(folder, "stockLine", "0.6", "records.csv"), RECORD_HEADER,
                  landing_records(landing_shift_bins))
    if with_vtp:
        write_vtp(os.path.join(folder, "VTK", "particles_100.vtp"), snapshot_points())
        write_vtp(os.path.join(folder, "VTK", "particles_0.vtp"), snapshot_points()[:1])
    return folder


def class_masses(shift_bins):
    """Per class k: 1, 2, 1 kg in bins 5+3k+shift .. 7+3k+shift (mean at the middle bin)."""
    masses = np.zeros((len(CLASS_DIAMETERS_MM), LANDING_BINS))
    for k in range(len(CLASS_DIAMETERS_MM)):
        start = 5 + 3 * k + shift_bins
        masses[k, start:start + 3] = (1.0, 2.0, 1.0)
    return masses


RECORD_HEADER = ["time_s", "id", "reason", "x_m", "y_m", "z_m", "radius_m", "mass_kg",
                 "vx_m_per_s", "vy_m_per_s", "vz_m_per_s", "rolling_friction", "material"]


def landing_records(shift_bins):
    """The particles behind class_masses(): per class and bin one particle at the bin centre,
    at the azimuth of a 3-4-5 triangle (x, y exact in 9 digits); plus one heavy particle that left the domain (not a landing)."""
    masses = class_masses(shift_bins)
    rows, pid = [], 0
    for k, d_mm in enumerate(CLASS_DIAMETERS_MM):
        for b in np.nonzero(masses[k])[0]:
            r = LANDING_BIN_M * (b + 0.5)
            rows.append([0.7, pid, "landed", 0.8 * r, 0.6 * r, 0.0,
                         d_mm / 2000.0, float(masses[k, b]), 0.0, 0.0, -1.0, 0.1, 0])
            pid += 1
    rows.append([0.8, pid, "out_of_domain", 9.0, 0.0, 1.0, 0.0025, 50.0, 1.0, 0.0, 0.0, 0.1, 0])
    return rows


def radial_header():
    return (["from_m", "to_m", "mass_kg", "mass_fraction", "count", "mean_diameter_m",
             "harmonic_mean_diameter_m"] + [f"mass_d{d:g}mm_kg" for d in CLASS_DIAMETERS_MM])


def radial_rows(shift_bins):
    masses = class_masses(shift_bins)
    d = np.array(CLASS_DIAMETERS_MM) / 1000.0
    total = masses.sum()
    rows = []
    for b in range(LANDING_BINS):
        m = masses[:, b]
        mb = m.sum()
        mean = float(np.sum(m * d) / mb) if mb > 0 else float("nan")
        harmonic = float(mb / np.sum(m / d)) if mb > 0 else float("nan")
        rows.append([LANDING_BIN_M * b, LANDING_BIN_M * (b + 1), float(mb), float(mb / total),
                     int(4 * mb), mean, harmonic] + [float(x) for x in m])
    return rows


def snapshot_points():
    t = np.linspace(0.0, 1.0, 50)
    return np.column_stack([1.0 + t, 0.5 * t, 1.5 - t])


def write_vtp(path, points):
    """VTK XML PolyData laid out as dem/io/vtk_writer.cpp writes it (raw appended, UInt64)."""
    n = len(points)
    arrays = [("Float64", "diameter", 1, np.full(n, 0.01).tobytes()),
              ("UInt64", "id", 1, np.arange(n, dtype="<u8").tobytes())]
    pd, block = "", b""
    for t, name, c, data in arrays:
        pd += (f'<DataArray type="{t}" Name="{name}" NumberOfComponents="{c}" '
               f'format="appended" offset="{len(block)}"/>\n')
        block += struct.pack("<Q", len(data)) + data
    offset = len(block)
    pts = np.asarray(points, dtype="<f8").tobytes()
    block += struct.pack("<Q", len(pts)) + pts
    xml = (f'<?xml version="1.0"?>\n<VTKFile type="PolyData" version="1.0" '
           f'byte_order="LittleEndian" header_type="UInt64">\n<PolyData>\n'
           f'<Piece NumberOfPoints="{n}" NumberOfVerts="{n}" NumberOfLines="0" '
           f'NumberOfStrips="0" NumberOfPolys="0">\n<PointData Scalars="diameter">\n{pd}'
           f'</PointData>\n<Points>\n<DataArray type="Float64" Name="Points" '
           f'NumberOfComponents="3" format="appended" offset="{offset}"/>\n</Points>\n'
           f'</Piece>\n</PolyData>\n<AppendedData encoding="raw">\n   _')
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(xml.encode() + block + b"\n</AppendedData>\n</VTKFile>\n")

