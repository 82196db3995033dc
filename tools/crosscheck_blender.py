"""Cross-check of `bake --export-gltf` in real Blender (PyPI `bpy`), run by hand, not in CI:

    python3 -m venv /tmp/bpy && /tmp/bpy/bin/pip install bpy       # Blender as a module (large)
    cargo build --release
    /tmp/bpy/bin/python tools/crosscheck_blender.py [--size 640] [--samples 64] [--out DIR]
        [--facet-lens drosophila|apis]

It bakes the left eye of the honeybee AM_60185 (assets/real/bees, CC BY 4.0: Taylor et al., see
its SOURCE.md) mesh-free and exports it as glTF; renders it head-on with `render` (`--preset high`); then
imports the .glb into Blender, checks that every lens arrived where the file put it, renders the
same view with Cycles (a general path tracer: the glass spheres refract by their
KHR_materials_ior, the pigment shell and rhabdom disks are diffuse, lit by a uniform world of the
renderer's environment colour) and compares the dark lenses of the two images.

Dark lenses are found the same way in both images, by the rule of `render --lens-stats`
(renderer/src/stats.rs), with each pixel given to the nearest lens whose projected disk covers it
(`render` itself finds which sphere a ray enters first: its own set is the third). A lens's
brightness is the mean linear luminance of its pixels; it is judged when it covers a quarter of
the median lens's pixels; the dark ones are darker than half their brightness in the same view
drawn again with the rhabdoms coloured as the pigment (so each renderer draws the view twice: in
Cycles the rhabdom disks take the pigment's material). Prints the Jaccard indices, writes
DIR/cycles.png, DIR/ours.png, DIR/crosscheck.json and DIR/side_by_side.png (the two renders
cropped to the eye, Cycles left; the README's figure), and exits 1 when the Blender import loses
or moves a lens or the Jaccard against `render`'s pupil is below 0.7.

With `--facet-lens` the export holds facet lenses (`bake --gltf-facet-lens`: each lens's corneal
lens and crystalline cone as glass solids) and `render` draws them (`--lens facet --optics`); the
lenses' centres and radii, for judging, come from `bake --export-csv`, and the import check finds
each lens's apex among the facet-lens mesh's vertices.
"""

import argparse
import json
import math
import struct
import subprocess
import sys
import time
from pathlib import Path

import bpy
import numpy as np
from bpy_extras.object_utils import world_to_camera_view
from mathutils import Matrix, Vector

ROOT = Path(__file__).resolve().parent.parent
EYE = ROOT / "assets/real/bees/AM_60185-real.eye"
# placement::optics::ENVIRONMENT_COLOR (linear RGB): the world of both renders.
ENVIRONMENT = (0.60, 0.65, 0.72)
DARK_FRACTION = 0.5  # renderer/src/stats.rs: dark below half of what the lens shows off its rhabdom


def run(*args):
    print("+", " ".join(str(a) for a in args), flush=True)
    subprocess.run([str(a) for a in args], check=True)


def glb_document(path):
    """The JSON of a .glb and a reader of its float accessors."""
    data = path.read_bytes()
    json_len = struct.unpack_from("<I", data, 12)[0]
    doc = json.loads(data[20 : 20 + json_len])
    bin_at = 20 + json_len
    bin_len = struct.unpack_from("<I", data, bin_at)[0]
    blob = data[bin_at + 8 : bin_at + 8 + bin_len]

    def accessor(index):
        a = doc["accessors"][index]
        view = doc["bufferViews"][a["bufferView"]]
        width = {"VEC3": 3}[a["type"]]
        values = np.frombuffer(blob, np.float32, a["count"] * width, view.get("byteOffset", 0))
        return values.reshape(a["count"], width).astype(np.float64)

    return doc, accessor


def srgb_to_linear(s):
    return np.where(s <= 0.04045, s / 12.92, ((s + 0.055) / 1.055) ** 2.4)


def load_encoded(path):
    """An 8-bit PNG's encoded values in [0, 1], RGB, rows top to bottom."""
    image = bpy.data.images.load(str(path))
    image.colorspace_settings.name = "Non-Color"  # raw encoded values, no colour management
    w, h = image.size
    pixels = np.empty(w * h * 4, np.float32)
    image.pixels.foreach_get(pixels)
    return pixels.reshape(h, w, 4)[::-1, :, :3].astype(np.float64)


def load_linear(path):
    """An 8-bit sRGB PNG as linear RGB, rows top to bottom."""
    return srgb_to_linear(load_encoded(path))


def lens_labels(centres_px, radii_px, depth, size):
    """Which lens each pixel shows: of the lenses whose projected disk covers the pixel, the
    nearest to the camera (`depth`). What `render`'s facet pass finds by rasterising spheres;
    -1 off the eye."""
    label = np.full((size, size), -1, np.int64)
    nearest = np.full((size, size), np.inf)
    ys, xs = np.mgrid[0:size, 0:size] + 0.5
    for i, ((x, y), r) in enumerate(zip(centres_px, radii_px)):
        x0, x1 = int(max(0, x - r)), int(min(size, x + r + 1))
        y0, y1 = int(max(0, y - r)), int(min(size, y + r + 1))
        if x0 >= x1 or y0 >= y1:
            continue
        inside = (xs[y0:y1, x0:x1] - x) ** 2 + (ys[y0:y1, x0:x1] - y) ** 2 <= r * r
        closer = inside & (depth[i] < nearest[y0:y1, x0:x1])
        label[y0:y1, x0:x1][closer] = i
        nearest[y0:y1, x0:x1][closer] = depth[i]
    return label


def dark_set(linear, off_linear, label, count):
    """The dark lenses of an image by `render --lens-stats`'s rule (renderer/src/stats.rs): a
    lens's brightness is the mean linear luminance of its pixels; it is judged when it covers a
    quarter of the median lens's pixels, and dark below half its brightness in `off_linear`, the
    same view without rhabdoms."""
    weights = np.array([0.2126, 0.7152, 0.0722])
    on = label >= 0
    pixels = np.bincount(label[on], minlength=count)
    seen = np.sort(pixels[pixels > 0])
    judged = pixels >= max(int(seen[len(seen) // 2] * 0.25), 1)
    mean = lambda image: np.bincount(
        label[on], weights=(image @ weights)[on], minlength=count) / np.maximum(pixels, 1)
    brightness, off = mean(linear), mean(off_linear)
    return {int(i) for i in np.flatnonzero(judged & (brightness < DARK_FRACTION * off))}


def render_dark_set(csv_path):
    """The dark lenses of `render --lens-stats`, by its own rule (renderer/src/stats.rs: judged
    when covering a quarter of the median lens's pixels, dark below half its brightness without
    rhabdoms, the CSV's last column)."""
    rows = [line.split(",") for line in csv_path.read_text().splitlines()[1:]]
    stats = [(int(r[0]), int(r[3]), float(r[4]), float(r[5])) for r in rows]
    pixels = sorted(p for _, p, _, _ in stats if p > 0)
    least = max(int(pixels[len(pixels) // 2] * 0.25), 1)
    return {i for i, p, b, off in stats if p >= least and off > 0 and b < DARK_FRACTION * off}


def jaccard(a, b):
    return len(a & b) / max(1, len(a | b))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--size", type=int, default=640)
    parser.add_argument("--samples", type=int, default=64)
    parser.add_argument("--out", type=Path, default=ROOT / "target/crosscheck_blender")
    parser.add_argument("--bin", type=Path, default=ROOT / "target/release")
    parser.add_argument("--preset", default="high", help="render's preset (default: high)")
    parser.add_argument("--facet-lens", choices=["drosophila", "apis"],
                        help="export and render facet lenses of this preset instead of spheres")
    args = parser.parse_args()
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    facet = args.facet_lens
    csv = out / "lenses.csv"
    bake_facets = ["--gltf-facet-lens", facet, "--export-csv", csv] if facet else []
    render_facets = ["--lens", "facet", "--optics", facet] if facet else []

    lens, glb = out / "bee.lens", out / "bee.glb"
    run(args.bin / "bake", "--lenses", EYE, "--eye", "left", "-o", lens, "--export-gltf", glb,
        *bake_facets)
    run(args.bin / "render", lens, "-o", out / "ours.png", "--size", f"{args.size}x{args.size}",
        "--report", out / "ours.json", "--lens-stats", out / "ours.csv", "--preset", args.preset,
        *render_facets)
    # The same view without rhabdoms (a rhabdom of radius 1e-9 spacings is the pigment all over;
    # render refuses 0).
    run(args.bin / "render", lens, "-o", out / "ours_off.png", "--size", f"{args.size}x{args.size}",
        "--preset", args.preset, "--rhabdom", "1e-9", *render_facets)
    report = json.loads((out / "ours.json").read_text())
    camera = report["camera"]

    doc, accessor = glb_document(glb)
    model = doc["scenes"][0]["extras"]["compound_eye"]
    metres = model["metres_per_unit"]
    origin = np.array(doc["nodes"][0]["translation"]) / metres
    nodes = {n["name"]: n for n in doc["nodes"]}
    if facet:
        # id,x,y,z,nx,ny,nz,r,spacing,... in layout world units.
        rows = np.loadtxt(csv, delimiter=",", skiprows=1, ndmin=2)
        centres, radii = rows[:, 1:4], rows[:, 7]
    else:
        lens_attrs = nodes["lenses"]["extensions"]["EXT_mesh_gpu_instancing"]["attributes"]
        centres = accessor(lens_attrs["TRANSLATION"]) + origin  # layout world units
        radii = accessor(lens_attrs["SCALE"])[:, 0]

    bpy.ops.wm.read_factory_settings(use_empty=True)
    started = time.time()
    bpy.ops.import_scene.gltf(filepath=str(glb))
    import_s = time.time() - started
    scene = bpy.context.scene
    lens_mesh = "facet lenses" if facet else "lens sphere"
    lens_objects = [o for o in scene.objects if o.type == "MESH" and o.data.name == lens_mesh]
    root = next(o for o in scene.objects if o.name == "compound eye")
    # Layout world point -> Blender world. Blender's importer turns glTF's +y up into its +z up,
    # (x, y, z) -> (x, -z, y), in every node's transform; the root carries the unit scale and the
    # origin, so a point is the root's matrix applied to its converted offset from the origin.
    y_up = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
    to_blender = lambda p: root.matrix_world @ Vector(tuple(y_up @ (p - origin)))
    placed = np.array([to_blender(c) for c in centres])
    if facet:
        # One mesh of every lens: each lens's apex, its centre, is one of its vertices.
        (facets,) = lens_objects
        arrived = np.array([facets.matrix_world @ v.co for v in facets.data.vertices])
    else:
        arrived = np.array([o.matrix_world.translation for o in lens_objects])
    from mathutils.kdtree import KDTree

    tree = KDTree(len(arrived))
    for i, p in enumerate(arrived):
        tree.insert(p, i)
    tree.balance()
    worst_move = max(tree.find(Vector(p))[2] for p in placed) / metres  # layout units
    if facet:
        # Lenses without a facet (at a rim the bake could not close) have no facet lens, in the
        # export as in render: each lens built has its apex among the vertices.
        moves = np.array([tree.find(Vector(p))[2] for p in placed]) / metres
        found = moves < 1e-4 * np.ptp(centres, axis=0).max()
        imported = int(found.sum())
        worst_move = float(moves[found].max())
        expected = model["facet_lens"]["lenses"]
        print(f"{imported} lens apexes found of the {expected} lenses with a facet")
    else:
        imported, expected = len(lens_objects), model["lenses"]
    print(f"Blender imported {imported} lenses of {model['lenses']} in {import_s:.1f} s; "
          f"worst displacement {worst_move:.2e} layout units")

    # The same pinhole camera as render's.
    eye = Vector(to_blender(np.array(camera["from"])))
    target = Vector(to_blender(np.array(camera["at"])))
    up = (root.matrix_world.to_3x3() @ Vector(tuple(y_up @ np.array(camera["up"])))).normalized()
    forward = (target - eye).normalized()
    right = forward.cross(up).normalized()
    true_up = right.cross(forward)
    cam_data = bpy.data.cameras.new("camera")
    cam_data.sensor_fit = "VERTICAL"
    cam_data.angle = math.radians(camera["fov"])
    cam_data.clip_start = 1e-3 * (target - eye).length
    cam_data.clip_end = 1e3 * (target - eye).length
    cam = bpy.data.objects.new("camera", cam_data)
    scene.collection.objects.link(cam)
    cam.matrix_world = Matrix((
        (right.x, true_up.x, -forward.x, eye.x),
        (right.y, true_up.y, -forward.y, eye.y),
        (right.z, true_up.z, -forward.z, eye.z),
        (0, 0, 0, 1),
    ))
    scene.camera = cam
    world = bpy.data.worlds.new("environment")
    if not world.node_tree:
        world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (*ENVIRONMENT, 1.0)
    scene.world = world
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = args.samples
    scene.cycles.use_denoising = False
    scene.cycles.max_bounces = 24
    scene.cycles.transmission_bounces = 24
    scene.cycles.glossy_bounces = 12
    scene.cycles.diffuse_bounces = 2
    scene.cycles.caustics_reflective = True
    scene.cycles.caustics_refractive = True
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.render.resolution_x = scene.render.resolution_y = args.size
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_depth = "8"
    scene.render.filepath = str(out / "cycles.png")
    started = time.time()
    bpy.ops.render.render(write_still=True)
    cycles_s = time.time() - started
    print(f"Cycles: {args.size}x{args.size}, {args.samples} samples a pixel, {cycles_s:.1f} s")
    # Again with the rhabdom disks in the pigment's material: what each lens shows off its rhabdom.
    pigment = bpy.data.materials["pigment"]
    for mesh in bpy.data.meshes:
        for k, material in enumerate(mesh.materials):
            if material is not None and material.name == "rhabdom":
                mesh.materials[k] = pigment
    scene.render.filepath = str(out / "cycles_off.png")
    bpy.ops.render.render(write_still=True)

    # Each lens projected with Blender's own camera.
    size = args.size
    centres_px, radii_px, depth = [], [], []
    tan_half = math.tan(0.5 * cam_data.angle)
    for p, r in zip(placed, radii):
        v = world_to_camera_view(scene, cam, Vector(p))
        centres_px.append((v.x * size, (1.0 - v.y) * size))
        radii_px.append(r * metres / max(v.z, 1e-12) / tan_half * 0.5 * size)
        depth.append(v.z)
    label = lens_labels(np.array(centres_px), np.array(radii_px), np.array(depth), size)
    count = len(centres)
    cycles = dark_set(load_linear(out / "cycles.png"), load_linear(out / "cycles_off.png"), label, count)
    ours = dark_set(load_linear(out / "ours.png"), load_linear(out / "ours_off.png"), label, count)
    reported = render_dark_set(out / "ours.csv")
    result = {
        "lenses": model["lenses"],
        "lens_model": facet or "sphere",
        "imported_lenses": imported,
        "expected_lenses": expected,
        "worst_displacement_layout_units": worst_move,
        "size": size,
        "samples": args.samples,
        "render_preset": args.preset,
        "cycles_seconds": round(cycles_s, 1),
        "dark_lenses": {"cycles": len(cycles), "ours_same_rule": len(ours), "render_report": len(reported)},
        "jaccard_cycles_vs_render_report": round(jaccard(cycles, reported), 3),
        "jaccard_cycles_vs_ours_same_rule": round(jaccard(cycles, ours), 3),
        "jaccard_ours_same_rule_vs_render_report": round(jaccard(ours, reported), 3),
    }
    print(json.dumps(result, indent=2))
    (out / "crosscheck.json").write_text(json.dumps(result, indent=2) + "\n")

    # Side by side, cropped to the eye: Cycles left, ours right.
    rows, cols = np.nonzero(label >= 0)
    margin = size // 40
    y0, y1 = max(rows.min() - margin, 0), min(rows.max() + margin + 1, size)
    x0, x1 = max(cols.min() - margin, 0), min(cols.max() + margin + 1, size)
    crop = lambda image: image[y0:y1, x0:x1]
    pair = np.concatenate(
        [crop(load_encoded(out / "cycles.png")), crop(load_encoded(out / "ours.png"))], axis=1)
    h, w = pair.shape[:2]
    image = bpy.data.images.new("side_by_side", w, h)
    image.colorspace_settings.name = "Non-Color"
    rgba = np.concatenate([pair[::-1], np.ones((h, w, 1))], axis=2).astype(np.float32)
    image.pixels.foreach_set(rgba.ravel())
    image.filepath_raw = str(out / "side_by_side.png")
    image.file_format = "PNG"
    image.save()

    ok = imported == expected and worst_move < 1e-4 * np.ptp(centres, axis=0).max()
    ok &= result["jaccard_cycles_vs_render_report"] >= 0.7
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
