#!/usr/bin/env python3
"""The exact tracer against Mitsuba 3's path tracer at equal error, on the same scene and machine, in
one run.

The scene (`mitsuba_eye.py`): a hemisphere of about 500 glass-sphere lenses baked by `bake`, its
pigment layer and rhabdom disks as our tracer places them, head-on from 5 units in a white world,
256 x 256. Each renderer's error is measured against its own converged image (the two model the
same optics but not every detail — `crosscheck_mitsuba_curved.py` compares them with each other):
mean absolute error of linear luminance over the eye's pixels.

- Mitsuba (`path`, max depth 256 as ours, box filter, independent sampler): a 1024-sample reference, then
  4 ... 64 samples a pixel, each timed over `mi.render` alone after a warm-up render that compiles
  its kernels (scene loading is timed once, besides). The reference's own error is estimated from
  two independent 512-sample halves.
- Ours (`render --backend cpu`, the exact preset): a reference at a target error of 0.0015, then
  fixed counts of 1 ... 16 samples a pixel and targets 0.004 and 0.002; each timed by the report's
  `seconds` (the frame's trace). The reference's own error is its report's estimate.

The script prints both error-against-time series and, for each of Mitsuba's sample counts, the
time our tracer takes to the same error (interpolated log-log along the envelope of our series;
where Mitsuba's error is above all of ours, our cheapest run's time, an upper bound, marked `<=`),
and the ratio.

    pip install mitsuba numpy pillow
    apt-get install libllvm19   (Mitsuba's LLVM variant needs LLVM >= 18 here; else it runs scalar)
    cargo build --release --bin bake --bin render
    python3 tools/bench_exact_mitsuba.py [LENSES]     (default 504)
"""
import json
import math
import pathlib
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import mitsuba_eye as eye  # noqa: E402

SIZE, DISTANCE = 256, 5.0
FOV = 2 * math.degrees(math.atan(1.1 / DISTANCE))
FROM, AT, UP = (0.0, 0.0, DISTANCE), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0)
WHITE = (1.0, 1.0, 1.0)
MITSUBA_SPP = (4, 8, 16, 32, 64)
MITSUBA_REFERENCE = 1024
OUR_COUNTS = (1, 2, 4, 8, 16)
OUR_TARGETS = (0.004, 0.002)
OUR_REFERENCE = 0.0015


def mean_error(a: np.ndarray, b: np.ndarray, mask: np.ndarray) -> float:
    return float(np.abs(eye.luminance(a) - eye.luminance(b))[mask].mean())


def main() -> None:
    lenses = int(sys.argv[1]) if len(sys.argv) > 1 else 504
    mi = eye.import_mitsuba()
    with tempfile.TemporaryDirectory() as d:
        tmp = pathlib.Path(d)
        layout, rows = eye.bake(tmp, lenses)

        def ours(*args: str):
            png = tmp / f"ours{'_'.join(args)}.png"
            return eye.ours(layout, png, FROM, AT, UP, FOV, SIZE, "--backend", "cpu", "--env-color", "1,1,1", *args)

        reference, report = ours("--target-error", str(OUR_REFERENCE))
        background = reference[0, 0]
        mask = np.any(np.abs(reference - background) > 1e-6, axis=2)
        print(json.dumps({"lenses": len(rows), "size": SIZE, "eye_pixels": int(mask.sum()),
                          "mitsuba_variant": mi.variant()}), flush=True)
        print(json.dumps({"ours_reference": {"target": OUR_REFERENCE, "seconds": round(report["seconds"], 2),
                                             "estimated_error": round(report["convergence"]["estimated_error"], 5),
                                             "mean_spp": round(report["convergence"]["mean_spp"], 1)}}), flush=True)
        our_series = []
        for args in [("--spp", str(n)) for n in OUR_COUNTS] + [("--target-error", str(e)) for e in OUR_TARGETS]:
            rgb, report = ours(*args)
            c = report["convergence"]
            row = {"args": " ".join(args), "seconds": round(report["seconds"], 3),
                   "measured_error": round(mean_error(rgb, reference, mask), 5),
                   "estimated_error": c and round(c["estimated_error"], 5),
                   "mean_spp": c["mean_spp"] if c else report["quality"]["spp"]}
            our_series.append(row)
            print(json.dumps({"ours": row}), flush=True)

        start = time.perf_counter()
        scene = mi.load_dict(eye.scene(mi, tmp, rows, eye.perspective(mi, FROM, AT, UP, FOV, SIZE, 1), WHITE))
        load = time.perf_counter() - start

        def render(spp: int, seed: int = 0):
            start = time.perf_counter()
            image = np.array(mi.render(scene, spp=spp, seed=seed), dtype=np.float64)[:, :, :3]
            return image, time.perf_counter() - start

        _, compile_seconds = render(1)
        halves = [render(MITSUBA_REFERENCE // 2, seed=1000 + k)[0] for k in range(2)]
        mitsuba_reference = 0.5 * (halves[0] + halves[1])
        own = 0.5 * float(np.abs(eye.luminance(halves[0]) - eye.luminance(halves[1]))[mask].mean())
        print(json.dumps({"mitsuba_reference": {"spp": MITSUBA_REFERENCE, "estimated_error": round(own, 5),
                                                "load_seconds": round(load, 2),
                                                "first_render_seconds": round(compile_seconds, 2)}}), flush=True)
        # Our time to each error, log-log along our series' envelope: by time, each run kept only
        # where its error is below every cheaper run's (1 and 2 samples a pixel are about equal).
        envelope = []
        for r in sorted(our_series, key=lambda r: r["seconds"]):
            if not envelope or r["measured_error"] < envelope[-1]["measured_error"]:
                envelope.append(r)
        errors = np.log([r["measured_error"] for r in envelope])
        seconds = np.log([r["seconds"] for r in envelope])
        order = np.argsort(errors)
        for spp in MITSUBA_SPP:
            image, took = render(spp, seed=spp)
            error = mean_error(image, mitsuba_reference, mask)
            ours_seconds = float(np.exp(np.interp(math.log(error), errors[order], seconds[order])))
            bound = "<=" if math.log(error) > errors.max() else ""
            print(json.dumps({"mitsuba": {"spp": spp, "seconds": round(took, 3), "measured_error": round(error, 5)},
                              "ours_at_that_error_seconds": f"{bound}{ours_seconds:.3f}",
                              "time_ratio_ours_over_mitsuba": f"{bound}{ours_seconds / took:.3f}"}), flush=True)


if __name__ == "__main__":
    main()
