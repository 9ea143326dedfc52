# Blender's glTF importer as the real client of the .glb files ltcir writes (tests/blender/check_glb.sh).
# Usage: blender -b --factory-startup --python import_glb.py -- FILE.glb
# Prints one line: vertices, polygons, uv layers, materials, textured materials, and the world bounding box.
import sys

import numpy

numpy.bool = bool  # Blender 3.4's importer uses numpy.bool, which numpy 1.24 removed
import bpy  # noqa: E402

path = sys.argv[sys.argv.index("--") + 1]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=path)
verts = polys = uvs = 0
mats = set()
textured = set()
lo = [float("inf")] * 3
hi = [float("-inf")] * 3
for ob in bpy.data.objects:
    if ob.type != "MESH":
        continue
    me = ob.data
    verts += len(me.vertices)
    polys += len(me.polygons)
    uvs = max(uvs, len(me.uv_layers))
    for v in me.vertices:
        p = ob.matrix_world @ v.co
        for k in range(3):
            lo[k] = min(lo[k], p[k])
            hi[k] = max(hi[k], p[k])
    for m in me.materials:
        if m is None:
            continue
        mats.add(m.name)
        if m.node_tree and any(n.type == "TEX_IMAGE" and n.image for n in m.node_tree.nodes):
            textured.add(m.name)
print("GLB vertices=%d polygons=%d uv_layers=%d materials=%d textured=%d bbox=%s"
      % (verts, polys, uvs, len(mats), len(textured),
         ",".join("%.4f" % x for x in lo + hi)))
