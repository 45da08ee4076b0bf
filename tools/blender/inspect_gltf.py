# Imports a glTF/GLB into Blender (headless) and prints its meshes' shape keys as JSON.
# Usage: blender -b --python tools/blender/inspect_gltf.py -- FILE.glb OUT.json
import json
import sys

import bpy
import numpy

# Debian's Blender 3.4 glTF importer still uses numpy.bool, which numpy 1.24 removed.
numpy.bool = bool

path, out_path = sys.argv[sys.argv.index("--") + 1:][:2]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=path)
out = {}
for ob in bpy.context.scene.objects:
    if ob.type != "MESH":
        continue
    me = ob.data
    keys = me.shape_keys.key_blocks if me.shape_keys else []
    out[ob.name] = {
        "vertices": len(me.vertices),
        "shape_keys": {k.name: [c for v in k.data for c in v.co] for k in keys},
    }
with open(out_path, "w") as f:
    json.dump(out, f)
