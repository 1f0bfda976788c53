#!/usr/bin/env python3
"""Writes the small glTF files in this folder (all made for shadelab's tests,
CC0). Run from this folder: python3 make.py. Each hostile file breaks one
rule; valid files cover what the sample corpus lacks."""
import base64, json, struct

def pack(fmt, values):
    return b"".join(struct.pack("<" + fmt, *v) if isinstance(v, tuple) else struct.pack("<" + fmt, v) for v in values)

# A unit quad in the XY plane facing +Z, two triangles, no normals.
QUAD = [(-1.0, -1.0, 0.0), (1.0, -1.0, 0.0), (1.0, 1.0, 0.0), (-1.0, 1.0, 0.0)]
QUAD_INDICES = [0, 1, 2, 0, 2, 3]

def gltf(positions, indices, *, count=None, index_count=None, extra=None, uri=None, index_type=5123, mode=4):
    pos = pack("3f", positions)
    idx = pack("H" if index_type == 5123 else "I", indices)
    data = pos + idx
    doc = {
        "asset": {"version": "2.0", "generator": "shadelab tests/data/gltf/make.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "mode": mode}]}],
        "buffers": [{"byteLength": len(data), "uri": uri or "data:application/octet-stream;base64," + base64.b64encode(data).decode()}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": len(pos)},
            {"buffer": 0, "byteOffset": len(pos), "byteLength": len(idx)},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": count if count is not None else len(positions), "type": "VEC3",
             "min": [-1, -1, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": index_type, "count": index_count if index_count is not None else len(indices), "type": "SCALAR"},
        ],
    }
    if extra:
        extra(doc)
    return doc

def write(name, doc):
    with open(name, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")

def glb(doc, bin_data):
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    bin_data += b"\0" * (-len(bin_data) % 4)
    body = struct.pack("<I4s", len(js), b"JSON") + js + struct.pack("<I4s", len(bin_data), b"BIN\0") + bin_data
    return b"glTF" + struct.pack("<II", 2, 12 + len(body)) + body

# Valid: the quad, and the quad as a .glb.
write("quad.gltf", gltf(QUAD, QUAD_INDICES))
doc = gltf(QUAD, QUAD_INDICES)
data = pack("3f", QUAD) + pack("H", QUAD_INDICES)
del doc["buffers"][0]["uri"]
open("quad.glb", "wb").write(glb(doc, data))
# Truncated: the same .glb cut in the middle of its BIN chunk.
whole = glb(doc, data)
open("truncated.glb", "wb").write(whole[: len(whole) - 20])

# A mirrored node (scale -1 in x) over the quad: winding must be flipped.
write("mirrored.gltf", gltf(QUAD, QUAD_INDICES, extra=lambda d: d["nodes"].__setitem__(0, {"mesh": 0, "scale": [-1, 1, 1]})))

# Hostile files, one broken rule each.
open("empty.gltf", "w").close()
open("invalid-json.gltf", "w").write('{"asset": {"version": "2.0"}, "scenes": [}\n')
write("missing-bin.gltf", gltf(QUAD, QUAD_INDICES, uri="not-there.bin"))
write("accessor-outside-buffer.gltf", gltf(QUAD, QUAD_INDICES, count=40))
write("index-out-of-range.gltf", gltf(QUAD, [0, 1, 2, 0, 2, 7]))
write("nan-position.gltf", gltf([(-1.0, -1.0, 0.0), (1.0, float("nan"), 0.0), (1.0, 1.0, 0.0), (-1.0, 1.0, 0.0)], QUAD_INDICES))
write("infinite-position.gltf", gltf([(-1.0, -1.0, 0.0), (1.0, -1.0, float("inf")), (1.0, 1.0, 0.0), (-1.0, 1.0, 0.0)], QUAD_INDICES))
write("billions-of-vertices.gltf", gltf(QUAD, QUAD_INDICES, count=3_000_000_000))
write("draco-required.gltf", gltf(QUAD, QUAD_INDICES, extra=lambda d: d.update(
    extensionsUsed=["KHR_draco_mesh_compression"], extensionsRequired=["KHR_draco_mesh_compression"])))
write("points-only.gltf", gltf(QUAD, QUAD_INDICES, mode=0))
def cycle(d):
    d["nodes"] = [{"mesh": 0, "children": [1]}, {"children": [0]}]
write("node-cycle.gltf", gltf(QUAD, QUAD_INDICES, extra=cycle))

# Valid: features the corpus has few of, in one file (also a fuzzing seed):
# a strip and a fan primitive, u8 normalised COLOR_0, a sparse accessor,
# a perspective camera, and a spot and a directional light.
def features(d):
    pos = pack("3f", QUAD)
    idx = pack("H", QUAD_INDICES)
    colours = bytes([255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255])
    sparse_idx = pack("H", [2])
    sparse_val = pack("3f", [(1.0, 1.5, 0.0)])
    data = pos + idx + colours + sparse_idx + b"\0\0" + sparse_val
    d["buffers"] = [{"byteLength": len(data), "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}]
    o = len(pos) + len(idx)
    d["bufferViews"] += [
        {"buffer": 0, "byteOffset": o, "byteLength": 16},
        {"buffer": 0, "byteOffset": o + 16, "byteLength": 2},
        {"buffer": 0, "byteOffset": o + 20, "byteLength": 12},
    ]
    d["accessors"] += [
        {"bufferView": 2, "componentType": 5121, "normalized": True, "count": 4, "type": "VEC4"},
        {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1, -1, 0], "max": [1, 1.5, 0],
         "sparse": {"count": 1, "indices": {"bufferView": 3, "componentType": 5123}, "values": {"bufferView": 4}}},
    ]
    d["meshes"] = [{"primitives": [
        {"attributes": {"POSITION": 0, "COLOR_0": 2}, "mode": 5},
        {"attributes": {"POSITION": 3}, "mode": 6},
    ]}]
    d["cameras"] = [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}]
    d["extensionsUsed"] = ["KHR_lights_punctual"]
    d["extensions"] = {"KHR_lights_punctual": {"lights": [
        {"type": "spot", "intensity": 20, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.6}},
        {"type": "directional", "color": [1, 0.9, 0.8], "intensity": 2},
    ]}}
    d["nodes"] = [
        {"mesh": 0, "children": [1, 2, 3]},
        {"camera": 0, "translation": [0, 0, 5]},
        {"extensions": {"KHR_lights_punctual": {"light": 0}}, "translation": [0, 0, 3]},
        {"extensions": {"KHR_lights_punctual": {"light": 1}}, "rotation": [-0.38268343, 0, 0, 0.9238795]},
    ]
write("features.gltf", gltf(QUAD, QUAD_INDICES, extra=features))
