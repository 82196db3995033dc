#!/usr/bin/env python3
"""Cross-check the exact CPU tracer (and the GPU presets) against Mitsuba 3, an independent renderer.

A flat hexagonal patch of touching glass spheres (n = 1.491, radius 0.5, spacing 1) over its pigment
plane at the ball lens's focal depth, with a dark rhabdom disk under every lens, is built twice: as a
layout (`bake --method import` on a flat quad, so the product's own pipeline makes it) and as a
Mitsuba scene (spheres with a dielectric BSDF, the pigment plane and the rhabdom disks as emitters
of their colours, a constant environment). Both render it from the same cameras — head-on, 20° off
and 54° off along a lattice direction (the side pupil) — and the script prints the difference in
linear luminance: per pixel, and over 8 x 8 blocks (which averages Mitsuba's sampling noise out).

    pip install mitsuba
    cargo build --release --bin bake --bin render
    python3 tools/crosscheck_mitsuba.py [SPP]        (Mitsuba samples a pixel; default 256)

Measured figures are in the README (section "Speed against accuracy").
"""
import json
import math
import pathlib
import subprocess
import sys
import tempfile

import mitsuba as mi
import numpy as np

mi.set_variant("scalar_rgb")
from mitsuba import ScalarTransform4f as T  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parent.parent
BAKE = ROOT / "target" / "release" / "bake"
RENDER = ROOT / "target" / "release" / "render"

IOR = 1.491
RADIUS = 0.5
SPACING = 1.0
ROWS = 10  # the patch has 2 ROWS + 1 rows of 2 ROWS + 1 lenses
DEPTH = IOR / (2 * (IOR - 1)) * RADIUS  # the renderer's default: the focal distance
RHABDOM = 0.25 * SPACING
PIGMENT = [0.55, 0.20, 0.08]
RHABDOM_COLOR = [0.01, 0.01, 0.012]
ENVIRONMENT = [0.60, 0.65, 0.72]
SIZE = 128
FOV = 6.0
DISTANCE = 60.0


def centres():
    row = SPACING * math.sqrt(3) / 2
    return [((i + 0.5 * j) * SPACING, j * row, 0.0) for j in range(-ROWS, ROWS + 1) for i in range(-ROWS, ROWS + 1)]


def layout(tmp: pathlib.Path) -> pathlib.Path:
    e = 2.0 * ROWS * SPACING
    (tmp / "patch.obj").write_text(
        f"v {-e} {-e} 0\nv {e} {-e} 0\nv {e} {e} 0\nv {-e} {e} 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 1//1 3//1 4//1\n"
    )
    (tmp / "lenses.csv").write_text("x,y,z\n" + "".join(f"{x},{y},{z}\n" for x, y, z in centres()))
    out = tmp / "patch.lens"
    subprocess.run(
        [str(BAKE), str(tmp / "patch.obj"), "-o", str(out), "--method", "import", "--lenses", str(tmp / "lenses.csv"),
         "--radius", str(RADIUS)],
        check=True, capture_output=True)
    return out


def camera(theta_deg: float):
    t = math.radians(theta_deg)
    return [DISTANCE * math.sin(t), 0.0, DISTANCE * math.cos(t)], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]


def ours(lens: pathlib.Path, tmp: pathlib.Path, theta: float, *args: str) -> np.ndarray:
    frm, at, up = camera(theta)
    png = tmp / "ours.png"
    vec = lambda v: ",".join(f"{c:.9g}" for c in v)  # noqa: E731
    subprocess.run(
        [str(RENDER), str(lens), "-o", str(png), "--size", str(SIZE), f"--look-from={vec(frm)}",
         f"--look-at={vec(at)}", f"--up={vec(up)}", "--fov", str(FOV), *args],
        check=True, capture_output=True)
    srgb = np.array(mi.Bitmap(str(png)), dtype=np.float64)[:, :, :3] / 255.0
    return np.where(srgb <= 0.04045, srgb / 12.92, ((srgb + 0.055) / 1.055) ** 2.4)


def mitsuba(theta: float, spp: int) -> np.ndarray:
    frm, at, up = camera(theta)
    black = {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.0, 0.0, 0.0]}}
    scene = {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 32, "rr_depth": 64},
        "sensor": {
            "type": "perspective", "fov": FOV, "fov_axis": "y",
            "to_world": T().look_at(origin=frm, target=at, up=up),
            "film": {"type": "hdrfilm", "width": SIZE, "height": SIZE, "rfilter": {"type": "box"},
                     "pixel_format": "rgb"},
            "sampler": {"type": "independent", "sample_count": spp},
        },
        "environment": {"type": "constant", "radiance": {"type": "rgb", "value": ENVIRONMENT}},
        "pigment": {
            "type": "rectangle", "to_world": T().translate([0.0, 0.0, -DEPTH]).scale([4.0 * ROWS, 4.0 * ROWS, 1.0]),
            "bsdf": black, "emitter": {"type": "area", "radiance": {"type": "rgb", "value": PIGMENT}},
        },
    }
    for k, (x, y, z) in enumerate(centres()):
        scene[f"lens{k}"] = {"type": "sphere", "center": [x, y, z], "radius": RADIUS,
                             "bsdf": {"type": "dielectric", "int_ior": IOR, "ext_ior": 1.0}}
        scene[f"rhabdom{k}"] = {
            "type": "disk", "to_world": T().translate([x, y, z - DEPTH + 1e-4]).scale(RHABDOM),
            "bsdf": black, "emitter": {"type": "area", "radiance": {"type": "rgb", "value": RHABDOM_COLOR}},
        }
    image = mi.render(mi.load_dict(scene))
    return np.array(image, dtype=np.float64)[:, :, :3]


def luminance(rgb: np.ndarray) -> np.ndarray:
    return rgb @ np.array([0.2126, 0.7152, 0.0722])


def blocks(lum: np.ndarray, n: int = 8) -> np.ndarray:
    h, w = lum.shape
    return lum[: h // n * n, : w // n * n].reshape(h // n, n, w // n, n).mean(axis=(1, 3))


def main() -> None:
    spp = int(sys.argv[1]) if len(sys.argv) > 1 else 256
    results = []
    with tempfile.TemporaryDirectory() as d:
        tmp = pathlib.Path(d)
        lens = layout(tmp)
        for theta in (0.0, 20.0, 54.0):
            reference = luminance(mitsuba(theta, spp))
            row = {"view_deg": theta, "mitsuba_mean": round(float(reference.mean()), 4)}
            for name, args in (("exact", ("--preset", "exact")), ("high", ("--preset", "high")),
                               ("balanced", ()), ("fast", ("--preset", "fast"))):
                lum = luminance(ours(lens, tmp, theta, *args))
                row[name] = {
                    "mean": round(float(lum.mean()), 4),
                    "pixel_abs_err": round(float(np.abs(lum - reference).mean()), 4),
                    "block_abs_err": round(float(np.abs(blocks(lum) - blocks(reference)).mean()), 4),
                }
            results.append(row)
            print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
