"""Checks that a `burden render` still shows what it should, from its pixels and the camera the
renderer recorded in render.json: particle-coloured pixels where the chute projects, and the
colour bar's gradient where the bar was placed. A blank picture fails both.

Particle-coloured: a saturated colour of hue below 170 deg, i.e. the speed map (Turbo) from
green up, ~1.5 m/s and faster, as the particles in the chute and the stream are; neither the
walls (grey), nor the background (white) nor the gas map (Blues, hue ~205-215 deg) has one.
Shading by the sphere shader changes a colour's value, not its hue."""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                "scripts"))
from render import views  # noqa: E402

SATURATED = 60             # max - min of R, G, B: a colour of the map, not grey, white, black
PARTICLE_HUE_MAX_DEG = 170  # below the gas map's blues
CHUTE_SPAN = (0.2, 0.85)   # the part of the chute axis checked (the PIV section sits past it)
MIN_CHUTE_FRACTION = 0.15  # of the pixels near the chute axis that must be particle-coloured
MIN_BAR_FRACTION = 0.9     # of the colour bar's pixels that must be coloured
MIN_BAR_CONTRAST = 120     # RGB distance between the bar's two ends


def saturated(image):
    rgb = image[..., :3].astype(int)
    return rgb.max(axis=-1) - rgb.min(axis=-1) >= SATURATED


def particle_coloured(image):
    rgb = image[..., :3].astype(float) / 255.0
    high, low = rgb.max(axis=-1), rgb.min(axis=-1)
    span = np.where(high > low, high - low, 1.0)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    hue = np.where(high == r, ((g - b) / span) % 6.0,
                   np.where(high == g, (b - r) / span + 2.0, (r - g) / span + 4.0)) * 60.0
    return saturated(image) & (hue < PARTICLE_HUE_MAX_DEG)


def chute_failures(image, camera, size, axis_points, radius_px):
    """The pixels within radius_px of the projected chute axis (CHUTE_SPAN of it) must be
    particle-coloured often enough; [] when they are, else what is wrong."""
    a, b = (np.array(views.project(camera, size, p)) for p in axis_points)
    height, width = image.shape[:2]
    rows, cols = np.mgrid[0:height, 0:width]
    d = b - a
    s = ((cols - a[0]) * d[0] + (rows - a[1]) * d[1]) / max(d.dot(d), 1e-9)
    near = np.hypot(cols - (a[0] + s * d[0]), rows - (a[1] + s * d[1])) <= radius_px
    mask = near & (s >= CHUTE_SPAN[0]) & (s <= CHUTE_SPAN[1])
    if mask.sum() < 50:
        return [f"the chute projects onto {mask.sum()} pixels only (outside the picture?)"]
    fraction = particle_coloured(image)[mask].mean()
    if fraction < MIN_CHUTE_FRACTION:
        return [f"{fraction:.1%} of the {mask.sum()} pixels along the chute are particle-"
                f"coloured (at least {MIN_CHUTE_FRACTION:.0%} expected)"]
    return []


def colour_bar_failures(image, bar, min_fraction=MIN_BAR_FRACTION):
    """The bar (ParaView's normalised position from the lower left, length, thickness) must be
    a coloured gradient, at least min_fraction of it saturated (the gas map's light end is
    nearly white); [] when it is."""
    height, width = image.shape[:2]
    x0 = int(bar["position"][0] * width)
    top = int((1.0 - bar["position"][1] - bar["length"]) * height)
    bottom = int((1.0 - bar["position"][1]) * height)
    # The middle column of the bar, looked for within a bar's width of the nominal place.
    best = None
    for x in range(max(0, x0 - bar["thickness_px"]), min(width, x0 + 2 * bar["thickness_px"])):
        column = image[top:bottom, x, :3]
        fraction = saturated(column[None])[0].mean()
        if best is None or fraction > best[0]:
            best = (fraction, column)
    fraction, column = best
    if fraction < min_fraction:
        return [f"colour bar: {fraction:.0%} of its pixels coloured near x = {x0} px, rows "
                f"{top}-{bottom} (at least {min_fraction:.0%} expected)"]
    inner = column[int(0.05 * len(column)):int(0.95 * len(column))].astype(int)
    contrast = np.linalg.norm(inner[0] - inner[-1])
    if contrast < MIN_BAR_CONTRAST:
        return [f"colour bar: its ends differ by {contrast:.0f} in RGB (a gradient differs "
                f"by at least {MIN_BAR_CONTRAST})"]
    return []


def read_png(path):
    import matplotlib.image
    image = matplotlib.image.imread(path)
    return (image * 255).round().astype(np.uint8) if image.dtype != np.uint8 else image
