#!/usr/bin/env python3
"""Cross-check the exact tracer against Mitsuba 3 on a curved eye: a hemisphere of about 500 glass-sphere
lenses head-on in a white world, each lens's apex brightness binned by the angle between its axis and
the direction to the camera (0-90 degrees, 5-degree bins).

The eye is baked by `bake` and rebuilt for Mitsuba by `mitsuba_eye.py`, with every lens's pigment
depth and rhabdom as our tracer places them. A lens's *apex brightness* is the mean linear luminance
of the pixels within a third of its image radius of where its centre projects: the light its chief
rays bring, through the middle of the ball. Lenses whose image is under 3 pixels across (the rim
seen edge-on) are left out. Both images are processed the same way; the script prints one row a bin
(lenses, Mitsuba, ours, difference) and the image-wide error over 8 x 8 blocks.

    pip install mitsuba numpy pillow
    cargo build --release --bin bake --bin render
    python3 tools/crosscheck_mitsuba_curved.py [SPP] [LENSES] [RENDER FLAGS...]
        (Mitsuba samples a pixel, default 512; lenses, default 504; then flags for our render,
        e.g. --path-depth 16 to see what cutting paths short costs at the rim)

The figures are in the README ("Speed against accuracy").
"""
import json
import math
import pathlib
import sys
import tempfile

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import mitsuba_eye as eye  # noqa: E402

SIZE, DISTANCE = 384, 5.0
FOV = 2 * math.degrees(math.atan(1.1 / DISTANCE))
FROM, AT, UP = np.array([0.0, 0.0, DISTANCE]), np.array([0.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
WHITE = (1.0, 1.0, 1.0)
BIN = 5.0
APEX = 1.0 / 3.0  # of the lens's image radius


def project(p: np.ndarray):
    """Pixel coordinates (x right, y down) of world point p, and the pixels per world unit there."""
    forward = (AT - FROM) / np.linalg.norm(AT - FROM)
    right = np.cross(forward, UP)
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    d = p - FROM
    depth = d @ forward
    scale = SIZE / 2 / math.tan(math.radians(FOV) / 2) / depth
    return SIZE / 2 + (d @ right) * scale, SIZE / 2 - (d @ up) * scale, scale


def apex_brightness(lum: np.ndarray, rows: np.ndarray):
    ys, xs = np.mgrid[0:SIZE, 0:SIZE] + 0.5
    out = []
    for row in rows:
        centre, r = row[1:4], row[7]
        px, py, scale = project(centre)
        radius = r * scale
        near = (xs - px) ** 2 + (ys - py) ** 2 <= (APEX * radius) ** 2
        out.append(float(lum[near].mean()) if radius >= 1.5 and near.any() else math.nan)
    return np.array(out)


def blocks(lum: np.ndarray, n: int = 8) -> np.ndarray:
    h, w = lum.shape
    return lum[: h // n * n, : w // n * n].reshape(h // n, n, w // n, n).mean(axis=(1, 3))


def main() -> None:
    spp = int(sys.argv[1]) if len(sys.argv) > 1 else 512
    lenses = int(sys.argv[2]) if len(sys.argv) > 2 else 504
    flags = sys.argv[3:]
    mi = eye.import_mitsuba()
    with tempfile.TemporaryDirectory() as d:
        tmp = pathlib.Path(d)
        layout, rows = eye.bake(tmp, lenses)
        ours, report = eye.ours(layout, tmp / "ours.png", FROM, AT, UP, FOV, SIZE, "--backend", "cpu",
                                "--env-color", "1,1,1", "--target-error", "0.002", *flags)
        scene = mi.load_dict(eye.scene(mi, tmp, rows, eye.perspective(mi, FROM, AT, UP, FOV, SIZE, spp), WHITE))
        theirs = np.array(mi.render(scene), dtype=np.float64)[:, :, :3]
        lum_ours, lum_theirs = eye.luminance(ours), eye.luminance(theirs)
        mask = np.any(np.abs(ours - ours[0, 0]) > 1e-6, axis=2)
        print(json.dumps({"lenses": len(rows), "mitsuba_variant": mi.variant(), "mitsuba_spp": spp, "flags": flags,
                          "ours_estimated_error": round(report["convergence"]["estimated_error"], 5),
                          "block_abs_err": round(float(np.abs(blocks(lum_ours) - blocks(lum_theirs))[
                              blocks(mask.astype(float)) == 1.0].mean()), 4)}), flush=True)
        angles = eye.degrees_between(rows[:, 4:7], FROM[None, :] - rows[:, 1:4])
        a_ours, a_theirs = apex_brightness(lum_ours, rows), apex_brightness(lum_theirs, rows)
        print("| view angle (deg) | lenses | Mitsuba | ours | ours - Mitsuba |")
        print("|---|---|---|---|---|")
        worst = 0.0
        for lo in np.arange(0.0, 90.0, BIN):
            sel = (angles >= lo) & (angles < lo + BIN) & ~np.isnan(a_ours) & ~np.isnan(a_theirs)
            if not sel.any():
                continue
            m, o = a_theirs[sel].mean(), a_ours[sel].mean()
            worst = max(worst, abs(o - m))
            print(f"| {lo:.0f}-{lo + BIN:.0f} | {sel.sum()} | {m:.4f} | {o:.4f} | {o - m:+.4f} |", flush=True)
        print(json.dumps({"worst_bin_difference": round(worst, 4)}))


if __name__ == "__main__":
    main()
