#!/usr/bin/env python3
"""Cross-check the deep pseudopupil against Mitsuba 3's thin-lens camera, an independent renderer.

The default eye (3,000 glass-sphere lenses, n = 1.491, on a unit hemisphere; baked again with
`bake --export-csv`, which writes each lens's centre, axis, radius, spacing and rhabdomere-pattern
orientation) is built as a Mitsuba scene: a dielectric sphere a lens, the pigment layer as a sphere
just inside every lens's focal plane (`D r` behind its centre, D = 1.518) emitting the antidromic pigment's
dim red, and on it the seven rhabdomere tips of each lens as small disks emitting the tips' glow,
placed and turned by the layout's orientations; nothing else gives light. Mitsuba's `thinlens`
sensor and `render --focus --na` look from 25° above the equator at the centre of curvature,
focused there (NA 0.2). The script prints the linear-luminance difference per pixel and over 8 x 8
blocks (which averages Mitsuba's noise out), the spot pattern's brightness in both, and writes a
side-by-side image (Mitsuba left, ours right).

    pip install mitsuba numpy
    cargo build --release --bin bake --bin render
    python3 tools/crosscheck_mitsuba_dpp.py [SPP] [OUT.png]   (Mitsuba samples a pixel; default 256)

The fly's tips and the antidromic colours are restated here from renderer/src/optics/rhabdom.rs
and light.rs; the measured figures are in the README ("Through the microscope").
"""
import math
import pathlib
import subprocess
import sys
import tempfile

import mitsuba as mi
import numpy as np

for variant in ("scalar_rgb",):
    try:
        mi.set_variant(variant)
        break
    except Exception:  # noqa: BLE001 - (llvm_ad_rgb's JIT fails on this machine's LLVM for this scene)
        continue
from mitsuba import ScalarTransform4f as T  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from crosscheck_mitsuba import blocks, luminance  # noqa: E402  (the flat-patch cross-check's metrics)
from mitsuba_eye import rotation_to  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parent.parent
BAKE = ROOT / "target" / "release" / "bake"
RENDER = ROOT / "target" / "release" / "render"

IOR = 1.491
DEPTH = IOR / (2 * (IOR - 1))  # lens radii behind the centre
STEP, OUTER, INNER = 2.0 / 16.0, 0.85 / 16.0, 0.55 / 16.0
ROW = math.sqrt(3) / 2 * STEP
TIPS = [(-1.5 * STEP, -ROW, OUTER), (-STEP, 0.0, OUTER), (-0.5 * STEP, ROW, OUTER), (0.5 * STEP, ROW, OUTER),
        (STEP, 0.0, OUTER), (0.5 * STEP, -ROW, OUTER), (0.0, 0.0, INNER)]
GLOW = [1.0, 0.85, 0.7]
PIGMENT = [0.04, 0.005, 0.003]
SIZE, FOV, DISTANCE, NA = 128, 9.0, 5.0, 0.2
ELEVATION = math.radians(25.0)
EYE = [0.0, DISTANCE * math.sin(ELEVATION), DISTANCE * math.cos(ELEVATION)]


def lenses(tmp: pathlib.Path):
    layout, csv = tmp / "eye.lens", tmp / "eye.csv"
    subprocess.run([str(BAKE), str(ROOT / "assets" / "hemisphere.obj"), "-o", str(layout), "--count", "3000",
                    "--export-csv", str(csv)], check=True, capture_output=True)
    rows = [line.split(",") for line in csv.read_text().splitlines()[1:]]
    return layout, [[float(v) for v in r] for r in rows]


def mitsuba(rows, spp: int) -> np.ndarray:
    view = np.array(EYE) / DISTANCE
    black = {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.0, 0.0, 0.0]}}
    # The pigment sphere just below every lens's tips: the lenses' radii vary by a few per cent, so
    # a sphere at the mean depth would bury the deeper ones' tips.
    floor = min(math.sqrt(r[1] ** 2 + r[2] ** 2 + r[3] ** 2) - DEPTH * r[7] for r in rows) - 1e-3
    scene = {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 32, "rr_depth": 64},
        "sensor": {
            "type": "thinlens", "fov": FOV, "fov_axis": "y",
            "aperture_radius": DISTANCE * math.tan(math.asin(NA)), "focus_distance": DISTANCE,
            "to_world": T().look_at(origin=EYE, target=[0, 0, 0], up=[0, 1, 0]),
            "film": {"type": "hdrfilm", "width": SIZE, "height": SIZE, "rfilter": {"type": "box"},
                     "pixel_format": "rgb"},
            "sampler": {"type": "independent", "sample_count": spp},
        },
        "pigment": {"type": "sphere", "center": [0, 0, 0], "radius": floor, "bsdf": black,
                    "emitter": {"type": "area", "radiance": {"type": "rgb", "value": PIGMENT}}},
    }
    kept = 0
    for k, (_, x, y, z, nx, ny, nz, r, spacing, ox, oy, oz, mirror) in enumerate(rows):
        axis = np.array([nx, ny, nz])
        if np.dot(axis, view) < math.cos(math.radians(45.0)):
            continue  # far outside the aperture's cone: no light of these reaches the camera
        kept += 1
        centre = np.array([x, y, z])
        scene[f"lens{k}"] = {"type": "sphere", "center": centre.tolist(), "radius": r,
                             "bsdf": {"type": "dielectric", "int_ior": IOR, "ext_ior": 1.0}}
        ex = np.array([ox, oy, oz])
        ey = np.cross(axis, ex) * mirror
        foot = centre - axis * (DEPTH * r - 1e-4 * r)
        turn = rotation_to(axis)
        for t, (px, py, pr) in enumerate(TIPS):
            at = foot + (ex * px + ey * py) * spacing
            m = np.eye(4)
            m[:3, :3] = turn * (pr * spacing)
            m[:3, 3] = at
            scene[f"tip{k}_{t}"] = {"type": "disk", "to_world": T(m.tolist()), "bsdf": black,
                                   "emitter": {"type": "area", "radiance": {"type": "rgb", "value": GLOW}}}
    print(f"Mitsuba ({mi.variant()}): {kept} lenses and {7 * kept} tips within 45 degrees of the view",
          flush=True)
    return np.array(mi.render(mi.load_dict(scene)), dtype=np.float64)[:, :, :3]


def ours(layout: pathlib.Path, tmp: pathlib.Path, *args: str) -> np.ndarray:
    png = tmp / "ours.png"
    subprocess.run([str(RENDER), str(layout), "-o", str(png), "--size", str(SIZE),
                    "--look-from=" + ",".join(f"{c:.9g}" for c in EYE), "--look-at=0,0,0", "--up=0,1,0",
                    "--fov", str(FOV), "--focus", str(DISTANCE), "--na", str(NA), "--rhabdom", "fly",
                    "--light", "antidromic", *args], check=True, capture_output=True)
    srgb = np.array(mi.Bitmap(str(png)), dtype=np.float64)[:, :, :3] / 255.0
    return np.where(srgb <= 0.04045, srgb / 12.92, ((srgb + 0.055) / 1.055) ** 2.4)


def main() -> None:
    spp = int(sys.argv[1]) if len(sys.argv) > 1 else 256
    out = pathlib.Path(sys.argv[2]) if len(sys.argv) > 2 else None
    with tempfile.TemporaryDirectory() as d:
        tmp = pathlib.Path(d)
        layout, rows = lenses(tmp)
        reference = mitsuba(rows, spp)
        lum_ref = luminance(reference)
        centre = lum_ref[SIZE // 4: 3 * SIZE // 4, SIZE // 4: 3 * SIZE // 4]
        print(f"Mitsuba: mean {lum_ref.mean():.4f}, the pattern's square (the middle half) {centre.mean():.4f}")
        images = {}
        for name, args in (("exact", ("--preset", "exact", "--spp", "64")), ("balanced", ("--spp", "64"))):
            rgb = ours(layout, tmp, *args)
            images[name] = rgb
            lum = luminance(rgb)
            mid = lum[SIZE // 4: 3 * SIZE // 4, SIZE // 4: 3 * SIZE // 4]
            print(f"{name}: mean {lum.mean():.4f}, the middle half {mid.mean():.4f}; against Mitsuba: pixel "
                  f"{np.abs(lum - lum_ref).mean():.4f}, 8x8 blocks {np.abs(blocks(lum) - blocks(lum_ref)).mean():.4f}, "
                  f"correlation {np.corrcoef(lum.ravel(), lum_ref.ravel())[0, 1]:.3f}", flush=True)
        if out is not None:
            side = np.concatenate([reference, images["exact"]], axis=1)
            encoded = np.where(side <= 0.0031308, 12.92 * side, 1.055 * np.clip(side, 0, 1) ** (1 / 2.4) - 0.055)
            mi.Bitmap((np.clip(encoded, 0, 1) * 255).astype(np.uint8)).write(str(out))
            print(f"wrote {out}")


if __name__ == "__main__":
    main()
