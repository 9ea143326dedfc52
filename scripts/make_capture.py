# A capture of a Blender dataset's scene at another size and view count, rendered by Blender Cycles as the dataset
# was (scripts/cycles_speed.py's setup_scene: gt.glb, the map as the world, gt.json's bounces and shadows, pixel
# filter width 0.01, RGBA float EXR with A = coverage), and the same photographs box-filtered to a smaller size.
#
#   blender -b --factory-startup -t 2 -P scripts/make_capture.py -- --scene DIR --out OUT [options]
#
#   --views N       the training views (scripts/capture_cameras.py's spiral; default 100)
#   --size S        their size, S x S (default 800)
#   --down F        also write the capture at S/F x S/F, each pixel the mean of F x F (RGB and A) (default 4; 1: no)
#   --spp N         Cycles' samples per pixel (default 64)
#   --seed N        (default 1)
#   --first I       render from view I on (resume an interrupted run; the views before it are kept)
#   --threads N     (default 2)
#
# Writes OUT/transforms_train_S.json with OUT/train_S/r_NNN.exr, and OUT/transforms_train_{S/F}.json with
# OUT/train_{S/F}/r_NNN.exr, and OUT/capture.json (what was rendered, Blender's version, each view's render time).
# The smaller capture is what a sensor of S/F pixels a side with box-shaped pixels records of the same light
# (Cycles' 0.01-pixel filter samples the pixel centre: the S x S photographs are point-sampled, the S/F ones are
# their F x F box means, as ltcir's box pixel filter with F x F rays models them).
import argparse
import json
import os
import sys
import time

import numpy

numpy.bool = bool  # Blender 3.4's glTF importer uses numpy.bool, which numpy 1.24 removed
import bpy  # noqa: E402
from mathutils import Matrix  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import capture_cameras  # noqa: E402
from cycles_speed import render, setup_scene  # noqa: E402


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(prog="make_capture.py")
    p.add_argument("--scene", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--views", type=int, default=100)
    p.add_argument("--size", type=int, default=800)
    p.add_argument("--down", type=int, default=4)
    p.add_argument("--spp", type=int, default=64)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--first", type=int, default=0)
    p.add_argument("--threads", type=int, default=2)
    a = p.parse_args(argv)
    a.env = "env_train.exr"
    return a


def box_down(src, dst, f):
    """dst: the F x F box means of the EXR src (RGBA float), as an RGBA float EXR (ZIP)"""
    img = bpy.data.images.load(src, check_existing=False)
    w, h = img.size
    px = numpy.empty(w * h * 4, dtype=numpy.float32)
    img.pixels.foreach_get(px)
    px = px.reshape(h // f, f, w // f, f, 4).mean(axis=(1, 3), dtype=numpy.float64).astype(numpy.float32)
    out = bpy.data.images.new("down", width=w // f, height=h // f, alpha=True, float_buffer=True)
    out.colorspace_settings.is_data = True  # linear values as they are
    out.pixels.foreach_set(px.ravel())
    out.filepath_raw = dst
    out.file_format = "OPEN_EXR"
    out.use_half_precision = False
    out.save()
    bpy.data.images.remove(img)
    bpy.data.images.remove(out)


def main():
    a = parse_args()
    a.scene = os.path.abspath(a.scene)
    with open(os.path.join(a.scene, "gt.json")) as f:
        gt = json.load(f)
    if a.size % a.down:
        sys.exit("make_capture.py: --size must be a multiple of --down")
    big = capture_cameras.transforms(a.views, a.size, a.size, "train_%d" % a.size)
    small = capture_cameras.transforms(a.views, a.size // a.down, a.size // a.down, "train_%d" % (a.size // a.down))
    os.makedirs(a.out, exist_ok=True)
    for tf in (big, small) if a.down > 1 else (big,):
        os.makedirs(os.path.join(a.out, "train_%d" % tf["w"]), exist_ok=True)
        with open(os.path.join(a.out, "transforms_train_%d.json" % tf["w"]), "w") as f:
            json.dump(tf, f, indent=1)
    scene, cam = setup_scene(a, gt, big)
    info = {"blender": bpy.app.version_string, "scene": os.path.basename(a.scene), "views": a.views, "size": a.size,
            "down": a.down, "spp": a.spp, "seed": a.seed, "threads": a.threads, "load_at_start": os.getloadavg(),
            "renders": []}
    t0 = time.time()
    for i, fr in enumerate(big["frames"]):
        if i < a.first:
            continue
        path = os.path.join(a.out, fr["file_path"][2:] + ".exr")
        cam.matrix_world = Matrix(fr["transform_matrix"])
        wall, cpu = render(scene, a.spp, a.seed + i, path, "view %d" % i)
        if a.down > 1:
            box_down(path, os.path.join(a.out, small["frames"][i]["file_path"][2:] + ".exr"), a.down)
        info["renders"].append({"view": i, "wall_s": wall, "cpu_s": cpu, "load1": os.getloadavg()[0]})
        print("make_capture: view %d of %d: %.1f s (cpu %.1f s), load %.1f, %.0f s so far" %
              (i + 1, a.views, wall, cpu, os.getloadavg()[0], time.time() - t0), flush=True)
    info["load_at_end"] = os.getloadavg()
    with open(os.path.join(a.out, "capture.json"), "w") as f:
        json.dump(info, f, indent=1)


main()
