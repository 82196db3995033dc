"""A curved eye as a Mitsuba 3 scene that models what render's exact tracer models (shared by
`crosscheck_mitsuba_curved.py` and `bench_exact_mitsuba.py`).

The eye is baked by the product (`bake --count N --export-csv`, which writes every lens's centre,
axis, radius and spacing) on the unit hemisphere `assets/hemisphere.obj`, and rebuilt here:
- a dielectric sphere a lens (n = 1.491; `bake`'s radii are half the nearest-neighbour distance,
  so spheres touch and never overlap, and Mitsuba's separate dielectrics are our one glass body);
- the pigment layer as renderer/src/cpu/scene.rs builds it: every vertex of the envelope moved
  inward along its normal by D times the radius of the lens nearest to it (D = n / (2 (n − 1)),
  the ball's focal depth); the envelope is the unit hemisphere about the origin, whose smooth
  normals are radial. It is a black surface emitting the pigment colour;
- each lens's rhabdom where our tracer finds it: the points of the pigment layer within
  `RHABDOM` spacings of the lens's axis. Mitsuba gets a disk of that radius across the axis where
  the axis meets the pigment layer (found by tracing the layer), raised 1e-4 radii, emitting the
  rhabdom colour. The layer curves away from the disk by under 1e-3 radii at its rim.
The colours are restated from placement/src/optics.rs.
"""
import math
import pathlib
import subprocess

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
BAKE = ROOT / "target" / "release" / "bake"
RENDER = ROOT / "target" / "release" / "render"
HEMISPHERE = ROOT / "assets" / "hemisphere.obj"

IOR = 1.491
DEPTH = IOR / (2 * (IOR - 1))  # lens radii from the centre to the pigment layer
RHABDOM = 0.25  # rhabdom radius over the lens spacing
PIGMENT = [0.55, 0.20, 0.08]
RHABDOM_COLOR = [0.01, 0.01, 0.012]


def bake(tmp: pathlib.Path, count: int):
    """The layout and its CSV rows (id, x, y, z, nx, ny, nz, r, spacing, ...)."""
    layout, csv = tmp / f"eye{count}.lens", tmp / f"eye{count}.csv"
    subprocess.run([str(BAKE), str(HEMISPHERE), "-o", str(layout), "--count", str(count), "--export-csv", str(csv)],
                   check=True, capture_output=True)
    rows = np.array([[float(v) for v in line.split(",")] for line in csv.read_text().splitlines()[1:]])
    return layout, rows


def pigment_obj(tmp: pathlib.Path, rows: np.ndarray) -> pathlib.Path:
    """The pigment layer as an OBJ: the hemisphere's vertices moved in by D x the nearest lens's radius."""
    verts, faces = [], []
    for line in HEMISPHERE.read_text().splitlines():
        if line.startswith("v "):
            verts.append([float(v) for v in line.split()[1:4]])
        elif line.startswith("f "):
            faces.append([int(v.split("/")[0]) for v in line.split()[1:4]])
    v = np.array(verts)
    centres, radii = rows[:, 1:4], rows[:, 7]
    nearest = np.array([np.argmin(((centres - p) ** 2).sum(axis=1)) for p in v])
    normals = v / np.linalg.norm(v, axis=1, keepdims=True)
    moved = v - normals * (DEPTH * radii[nearest])[:, None]
    path = tmp / "pigment.obj"
    path.write_text("".join(f"v {x:.9g} {y:.9g} {z:.9g}\n" for x, y, z in moved)
                    + "".join(f"f {a} {b} {c}\n" for a, b, c in faces))
    return path


def rotation_to(axis) -> np.ndarray:
    """A rotation taking +z to `axis` (unit)."""
    z = np.array([0.0, 0.0, 1.0])
    a = np.asarray(axis, dtype=float)
    v, c = np.cross(z, a), float(np.dot(z, a))
    if np.linalg.norm(v) < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    k = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + k + k @ k / (1 + c)


def layer_depths(mi, layer, rows: np.ndarray) -> np.ndarray:
    """Distance from each lens's centre along its axis, inward, to the pigment layer (inf: none)."""
    centres, axes = rows[:, 1:4], -rows[:, 4:7]
    if mi.variant().startswith("scalar"):
        hits = [layer.ray_intersect(mi.Ray3f(mi.Point3f(*map(float, c)), mi.Vector3f(*map(float, a))))
                for c, a in zip(centres, axes)]
        return np.array([float(h.t) if h.is_valid() else math.inf for h in hits])
    column = lambda v, k: mi.Float(v[:, k].astype(np.float32))  # noqa: E731
    hit = layer.ray_intersect(mi.Ray3f(mi.Point3f(*(column(centres, k) for k in range(3))),
                                       mi.Vector3f(*(column(axes, k) for k in range(3)))))
    return np.where(np.array(hit.is_valid()), np.array(hit.t, dtype=np.float64), math.inf)


def scene(mi, tmp: pathlib.Path, rows: np.ndarray, sensor: dict, environment, max_depth: int = 256) -> dict:
    """The eye of `rows` seen by `sensor` in a constant `environment`, as a Mitsuba scene dict; paths are
    followed to `max_depth` bounces, as ours are to their default 256 interface events (light crossing
    lens after lens takes many: a cut at 32 still loses 1.5% of it), without Russian roulette."""
    T = mi.ScalarTransform4f
    black = {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.0, 0.0, 0.0]}}
    pigment = {"type": "obj", "filename": str(pigment_obj(tmp, rows)), "face_normals": True, "bsdf": black,
               "emitter": {"type": "area", "radiance": {"type": "rgb", "value": PIGMENT}}}
    layer = mi.load_dict({"type": "scene", "pigment": pigment})
    out = {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": max_depth, "rr_depth": max_depth},
        "sensor": sensor,
        "environment": {"type": "constant", "radiance": {"type": "rgb", "value": list(environment)}},
        "pigment": pigment,
    }
    depths = layer_depths(mi, layer, rows)
    for k, (_, x, y, z, nx, ny, nz, r, spacing, *_) in enumerate(rows):
        centre, axis = np.array([x, y, z]), np.array([nx, ny, nz])
        out[f"lens{k}"] = {"type": "sphere", "center": centre.tolist(), "radius": float(r),
                           "bsdf": {"type": "dielectric", "int_ior": IOR, "ext_ior": 1.0}}
        depth = depths[k] if math.isfinite(depths[k]) else DEPTH * r
        m = np.eye(4)
        m[:3, :3] = rotation_to(axis) * (RHABDOM * spacing)
        m[:3, 3] = centre - axis * (depth - 1e-4 * r)
        out[f"rhabdom{k}"] = {"type": "disk", "to_world": T(m.tolist()), "bsdf": black,
                              "emitter": {"type": "area", "radiance": {"type": "rgb", "value": RHABDOM_COLOR}}}
    return out


def perspective(mi, origin, target, up, fov: float, size: int, spp: int) -> dict:
    return {"type": "perspective", "fov": fov, "fov_axis": "y",
            "to_world": mi.ScalarTransform4f().look_at(origin=list(origin), target=list(target), up=list(up)),
            "film": {"type": "hdrfilm", "width": size, "height": size, "rfilter": {"type": "box"},
                     "pixel_format": "rgb"},
            "sampler": {"type": "independent", "sample_count": spp}}


def linear(png: pathlib.Path) -> np.ndarray:
    """An sRGB PNG's linear RGB."""
    from PIL import Image
    srgb = np.asarray(Image.open(png).convert("RGB"), dtype=np.float64) / 255.0
    return np.where(srgb <= 0.04045, srgb / 12.92, ((srgb + 0.055) / 1.055) ** 2.4)


def luminance(rgb: np.ndarray) -> np.ndarray:
    return rgb @ np.array([0.2126, 0.7152, 0.0722])


def ours(layout: pathlib.Path, png: pathlib.Path, origin, target, up, fov: float, size: int, *args: str):
    """Renders the layout with `render`; its linear RGB and its JSON report."""
    import json
    vec = lambda v: ",".join(f"{c:.9g}" for c in v)  # noqa: E731
    report = png.with_suffix(".json")
    subprocess.run([str(RENDER), str(layout), "-o", str(png), "--size", str(size), f"--look-from={vec(origin)}",
                    f"--look-at={vec(target)}", f"--up={vec(up)}", "--fov", str(fov), "--report", str(report),
                    *args], check=True, capture_output=True)
    return linear(png), json.loads(report.read_text())


def import_mitsuba():
    """Mitsuba in its fastest variant that runs here: LLVM's JIT (Dr.Jit's kernels need LLVM >= 18 on
    x86, for `fminimum`; LLVM 15, this machine's default, aborts the process compiling them, so a
    newer libLLVM is looked for unless DRJIT_LIBLLVM_PATH says which), else scalar."""
    import glob
    import os
    if "DRJIT_LIBLLVM_PATH" not in os.environ:
        found = sorted(glob.glob("/usr/lib/x86_64-linux-gnu/libLLVM.so.1[89]*")
                       + glob.glob("/usr/lib/x86_64-linux-gnu/libLLVM.so.2*"))
        if found:
            os.environ["DRJIT_LIBLLVM_PATH"] = found[-1]
    import mitsuba as mi
    llvm = ("llvm_ad_rgb",) if "DRJIT_LIBLLVM_PATH" in os.environ else ()
    for variant in (*llvm, "scalar_rgb"):
        try:
            mi.set_variant(variant)
            probe = mi.load_dict({"type": "scene", "integrator": {"type": "path"}, "s": {"type": "sphere"},
                                  "sensor": {"type": "perspective", "film": {"type": "hdrfilm", "width": 4,
                                                                             "height": 4}}})
            mi.render(probe, spp=1)
            return mi
        except Exception:  # noqa: BLE001 - no LLVM, or its JIT failing on this machine
            continue
    raise RuntimeError("no Mitsuba variant runs here")


def degrees_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    cos = (a * b).sum(axis=-1) / (np.linalg.norm(a, axis=-1) * np.linalg.norm(b, axis=-1))
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))

