#!/usr/bin/env python3
"""Cross-check the packing metrics against an independent sampler.

MeshLab (pymeshlab) samples the hemisphere eye with its Poisson-disk filter; `bake --method import`
then measures that point set with our metrics, next to our own `poisson` and `hex` sets. Issue #2
measured MeshLab independently at rho 0.76, coverage 0.96, valence6 0.51 for 20,000 points: if our
metric code agrees with those figures on MeshLab's points, the metrics (not only our samplers) are
trustworthy.

    pip install pymeshlab
    cargo build --release --bin bake
    python3 tools/crosscheck_sampling.py [COUNT]
"""
import json
import pathlib
import subprocess
import sys
import tempfile

import pymeshlab

ROOT = pathlib.Path(__file__).resolve().parent.parent
MESH = ROOT / "assets" / "hemisphere.obj"
BAKE = ROOT / "target" / "release" / "bake"
KEYS = ("lenses", "rho", "nn_cv", "coverage", "valence6")


def measure(tmp: pathlib.Path, name: str, *args: str) -> dict:
    report = tmp / f"{name}.json"
    subprocess.run([str(BAKE), str(MESH), "-o", str(tmp / f"{name}.lens"), "--report", str(report), *args],
                   check=True, stderr=subprocess.DEVNULL)
    return json.loads(report.read_text())


def meshlab_points(count: int) -> list:
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(str(MESH))
    # MeshLab takes a target count but does not hit it exactly; search the radius as users must.
    ms.generate_sampling_poisson_disk(samplenum=count, exactnumflag=True)
    return ms.current_mesh().vertex_matrix().tolist()


def main() -> None:
    count = int(sys.argv[1]) if len(sys.argv) > 1 else 20000
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        points = meshlab_points(count)
        csv = tmp / "meshlab.csv"
        csv.write_text("x,y,z\n" + "".join(f"{x},{y},{z}\n" for x, y, z in points))
        rows = {
            "meshlab poisson-disk (ours measuring)": measure(tmp, "meshlab", "--method", "import", "--lenses", str(csv)),
            "compound-eye poisson": measure(tmp, "poisson", "--method", "poisson", "--count", str(count)),
            "compound-eye hex": measure(tmp, "hex", "--method", "hex", "--count", str(count)),
        }
    print(f"{'set':40s} " + " ".join(f"{k:>9s}" for k in KEYS))
    for name, r in rows.items():
        print(f"{name:40s} " + " ".join(f"{r[k]:9.3f}" if isinstance(r[k], float) else f"{r[k]:9d}" for k in KEYS))
    print(f"{'meshlab as measured in issue #2':40s} {'20000':>9s} {0.76:9.3f} {'':>9s} {0.96:9.3f} {0.51:9.3f}")


if __name__ == "__main__":
    main()
