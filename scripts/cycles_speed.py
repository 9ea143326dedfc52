# Cycles' sample-count sweep for the speed comparison with ltcir (docs/render_cycles_speed.md).
#
#   blender -b --factory-startup -t 2 -P scripts/cycles_speed.py -- --scene DIR --out OUT [options]
#
# DIR is one scene of the Blender datasets (sphere_tiles, suzanne_tiles). The scene is set up as gt.json says the
# dataset was rendered: gt.glb imported, the world an Environment Texture of the map (equirectangular, Closest
# interpolation, strength 1), the camera from transform_matrix and camera_angle_x, WxH at 100 %, Cycles on the
# CPU, no denoising, fixed sample count (adaptive sampling off), pixel filter width 0.01, view transform
# Standard, gt.json's bounces and shadows. The frames are written as the dataset's are: RGB = radiance with the
# environment visible behind the object, A = object coverage (film transparent, the Environment pass added back
# to the combined pass in the compositor), RGBA float EXR, ZIP.
#
# For every chosen frame of the split it renders a reference at --ref-spp (seed --ref-seed) and then the sweep
# at each of --spp (seed --seed, so the sweep's samples are not a prefix of the reference's), and writes
#
#   OUT/ref/transforms.json                the chosen frames (camera_angle_x, w, h, file_path, transform_matrix)
#   OUT/ref/<file_path>.exr                the references
#   OUT/spp<NNNN>/<file_path>.exr          the sweep (a folder per sample count: ltcir eval --pred)
#   OUT/timings.json                       per frame and sample count: the render's wall and CPU time (--timings)
#
# Timing: persistent data is on and a 1-sample warm-up render of the first frame runs first, so object export,
# the BVH and the image textures are built once (as ltcir builds its scene and light once); then each frame and
# sample count is one bpy.ops.render.render() call timed with time.perf_counter() (wall, includes Cycles' sync of
# the changed camera / sample settings and the 128x128 compositing, excludes saving the EXR), its CPU time (user +
# system of every thread, getrusage) beside it. --repeats R makes R passes over all frames and counts (the
# fastest is kept); scripts/cycles_speed.sh instead runs this script once per pass, between ltcir's passes, with
# --skip-ref --no-write --timings timings_rN.json after the first. Each render is wrapped in "cycles_speed: begin TAG" /
# "end TAG" lines on stdout, so that Blender's own stats lines between them ("Time:" of the "Finished" line:
# Cycles' render time, 10 ms resolution; "Sample N/M") can be read from the log (scripts/cycles_speed_report.py).
import argparse
import json
import os
import resource
import sys
import time

import numpy

numpy.bool = bool  # Blender 3.4's glTF importer uses numpy.bool, which numpy 1.24 removed
import bpy  # noqa: E402
from mathutils import Matrix  # noqa: E402


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(prog="cycles_speed.py")
    p.add_argument("--scene", required=True, help="a Blender dataset scene folder (gt.glb, gt.json, env_*.exr)")
    p.add_argument("--out", required=True, help="output folder (created)")
    p.add_argument("--split", default="test", help="transforms_<split>.json (default test)")
    p.add_argument("--env", default=None,
                   help="environment map file in the scene folder (default env_train.exr; env_relight.exr for relight)")
    p.add_argument("--frames", default="0,1,2,3", help="frame indices of the split, comma-separated")
    p.add_argument("--ref-spp", type=int, default=1024)
    p.add_argument("--spp", default="4,8,16,32,64,128,256", help="the sweep's sample counts")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--ref-seed", type=int, default=7919)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--repeats", type=int, default=1,
                   help="passes over the frames and sample counts; each render's fastest time is kept")
    p.add_argument("--skip-ref", action="store_true", help="reuse OUT/ref (only the sweep is rendered)")
    p.add_argument("--no-write", action="store_true", help="write no sweep EXRs (a timing-only pass)")
    p.add_argument("--timings", default="timings.json", help="the timings file's name in OUT")
    return p.parse_args(argv)


def setup_scene(a, gt, tf):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    bpy.ops.import_scene.gltf(filepath=os.path.join(a.scene, "gt.glb"))
    meshes = [o for o in scene.objects if o.type == "MESH"]
    for o in list(scene.objects):
        if o.type not in ("MESH",):
            bpy.data.objects.remove(o)  # the importer's own cameras / lights, if any
    shadows = gt.get("shadows", "on") == "on"
    for o in meshes:
        o.visible_shadow = shadows  # "shadows off": the object does not block its own shadow rays
    # world: the map as Blender's Environment Texture reads it, Closest interpolation (docs/render.md)
    world = bpy.data.worlds.new("env")
    scene.world = world
    world.use_nodes = True
    nt = world.node_tree
    nt.nodes.clear()
    tex = nt.nodes.new("ShaderNodeTexEnvironment")
    tex.image = bpy.data.images.load(os.path.join(a.scene, a.env))
    tex.interpolation = "Closest"
    tex.projection = "EQUIRECTANGULAR"
    bg = nt.nodes.new("ShaderNodeBackground")
    bg.inputs["Strength"].default_value = 1.0
    wo = nt.nodes.new("ShaderNodeOutputWorld")
    nt.links.new(tex.outputs["Color"], bg.inputs["Color"])
    nt.links.new(bg.outputs["Background"], wo.inputs["Surface"])
    rot = float(tf.get("env_rotation_z_deg", gt.get("env_rotate_deg", 0.0)))
    if rot != 0.0:
        mp = nt.nodes.new("ShaderNodeMapping")
        tc = nt.nodes.new("ShaderNodeTexCoord")
        mp.inputs["Rotation"].default_value[2] = rot * 3.141592653589793 / 180.0
        nt.links.new(tc.outputs["Generated"], mp.inputs["Vector"])
        nt.links.new(mp.outputs["Vector"], tex.inputs["Vector"])
    # camera
    cd = bpy.data.cameras.new("cam")
    cd.sensor_fit = "HORIZONTAL"
    cd.lens_unit = "FOV"
    cd.angle = float(tf["camera_angle_x"])
    cd.clip_start = 0.05
    cd.clip_end = 1000.0
    cam = bpy.data.objects.new("cam", cd)
    scene.collection.objects.link(cam)
    scene.camera = cam
    # render settings
    r = scene.render
    r.engine = "CYCLES"
    r.resolution_x = int(tf.get("w", gt.get("res", 128)))
    r.resolution_y = int(tf.get("h", gt.get("res", 128)))
    r.resolution_percentage = 100
    r.film_transparent = True
    r.threads_mode = "FIXED"
    r.threads = a.threads
    r.use_persistent_data = True
    r.image_settings.file_format = "OPEN_EXR"
    r.image_settings.color_mode = "RGBA"
    r.image_settings.color_depth = "32"
    r.image_settings.exr_codec = "ZIP"
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0
    c = scene.cycles
    c.device = "CPU"
    c.use_denoising = False
    c.use_adaptive_sampling = False
    c.filter_width = 0.01
    c.pixel_filter_type = "BLACKMAN_HARRIS"
    b = int(gt.get("bounces", 0))
    c.max_bounces = b
    c.diffuse_bounces = b
    c.glossy_bounces = b
    c.transmission_bounces = b
    c.volume_bounces = b
    c.transparent_max_bounces = max(b, 8)
    c.use_animated_seed = False
    # compositor: RGB = combined (object, premultiplied) + the Environment pass (the background behind it),
    # A = coverage: the dataset frames' layout
    vl = scene.view_layers[0]
    vl.use_pass_environment = True
    scene.use_nodes = True
    ct = scene.node_tree
    ct.nodes.clear()
    rl = ct.nodes.new("CompositorNodeRLayers")
    add = ct.nodes.new("CompositorNodeMixRGB")
    add.blend_type = "ADD"
    add.use_clamp = False
    add.inputs[0].default_value = 1.0
    comp = ct.nodes.new("CompositorNodeComposite")
    comp.use_alpha = True
    ct.links.new(rl.outputs["Image"], add.inputs[1])
    ct.links.new(rl.outputs["Env"], add.inputs[2])
    ct.links.new(add.outputs["Image"], comp.inputs["Image"])
    ct.links.new(rl.outputs["Alpha"], comp.inputs["Alpha"])
    return scene, cam



def render(scene, spp, seed, path, tag):
    """One timed render; the log gets 'cycles_speed: begin TAG' / 'end TAG' around Blender's stats lines."""
    scene.cycles.samples = spp
    scene.view_layers[0].samples = spp  # with persistent data Cycles re-reads only the view layer's count
    scene.cycles.seed = seed
    print("cycles_speed: begin %s" % tag, flush=True)
    r0 = resource.getrusage(resource.RUSAGE_SELF)
    t0 = time.perf_counter()
    bpy.ops.render.render(write_still=False)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_SELF)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)  # every thread of the process
    print("cycles_speed: end %s wall %.6f cpu %.6f" % (tag, wall, cpu), flush=True)
    if path:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        bpy.data.images["Render Result"].save_render(filepath=path, scene=scene)
    return wall, cpu


def main():
    a = parse_args()
    a.scene = os.path.abspath(a.scene)
    with open(os.path.join(a.scene, "gt.json")) as f:
        gt = json.load(f)
    with open(os.path.join(a.scene, "transforms_%s.json" % a.split)) as f:
        tf = json.load(f)
    if a.env is None:
        a.env = "env_relight.exr" if a.split == "relight" else "env_train.exr"
    idx = [int(x) for x in a.frames.split(",") if x.strip()]
    spps = [int(x) for x in a.spp.split(",") if x.strip()]
    frames = [tf["frames"][i] for i in idx]
    if not a.skip_ref:
        os.makedirs(os.path.join(a.out, "ref"), exist_ok=True)
        sub = {k: v for k, v in tf.items() if k != "frames"}
        sub["frames"] = frames
        with open(os.path.join(a.out, "ref", "transforms.json"), "w") as f:
            json.dump(sub, f, indent=1)
    scene, cam = setup_scene(a, gt, tf)

    def exr(folder, fr):
        p = fr["file_path"]
        while p.startswith("./"):
            p = p[2:]
        if not p.endswith(".exr"):
            p += ".exr"
        return os.path.join(a.out, folder, p)

    # warm-up: export, BVH, textures, kernels (not counted)
    cam.matrix_world = Matrix(frames[0]["transform_matrix"])
    w0 = render(scene, 1, a.seed, None, "warmup")[0]
    w1 = render(scene, 1, a.seed, None, "one_spp")[0]
    res = {"blender": bpy.app.version_string, "scene": os.path.basename(a.scene.rstrip("/")), "split": a.split,
           "env": a.env, "frames": idx, "ref_spp": a.ref_spp, "spp": spps, "threads": a.threads,
           "bounces": gt.get("bounces"), "shadows": gt.get("shadows"), "seed": a.seed, "ref_seed": a.ref_seed,
           "repeats": a.repeats, "warmup_wall_s": w0, "one_spp_wall_s": w1, "load_at_start": os.getloadavg(),
           "per_frame": []}
    entries = [{"index": i, "file_path": fr["file_path"], "sweep": []} for i, fr in zip(idx, frames)]
    if not a.skip_ref:
        for e, fr in zip(entries, frames):
            cam.matrix_world = Matrix(fr["transform_matrix"])
            e["ref_wall_s"], e["ref_cpu_s"] = render(scene, a.ref_spp, a.ref_seed, exr("ref", fr),
                                                     "frame %d ref" % e["index"])
    # the sweep; the repeats are whole passes over the frames and sample counts, so that a burst of the other
    # jobs on a shared machine spoils one repeat of several renders rather than every repeat of one
    walls = {}
    for rep in range(max(1, a.repeats)):
        for e, fr in zip(entries, frames):
            cam.matrix_world = Matrix(fr["transform_matrix"])
            for s in spps:
                w, c = render(scene, s, a.seed, exr("spp%04d" % s, fr) if rep == 0 and not a.no_write else None,
                              "frame %d spp %d rep %d" % (e["index"], s, rep))
                walls.setdefault((e["index"], s), []).append((w, c, os.getloadavg()[0]))
                print("cycles_speed: frame %d %4d spp rep %d %.3f s (cpu %.3f s) load %.2f"
                      % (e["index"], s, rep, w, c, os.getloadavg()[0]), flush=True)
    for e in entries:
        for s in spps:
            ws = walls[(e["index"], s)]
            e["sweep"].append({"spp": s, "wall_s": min(w for w, _, _ in ws), "walls_s": [w for w, _, _ in ws],
                               "cpu_s": min(c for _, c, _ in ws), "cpus_s": [c for _, c, _ in ws],
                               "load1": [l for _, _, l in ws]})
    res["per_frame"] = entries
    res["load_at_end"] = os.getloadavg()
    with open(os.path.join(a.out, a.timings), "w") as f:
        json.dump(res, f, indent=1)
    print("cycles_speed: wrote %s" % os.path.join(a.out, a.timings), flush=True)


if __name__ == "__main__":  # scripts/make_capture.py imports setup_scene and render
    main()
