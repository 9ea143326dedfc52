"""The cameras of a capture like the Blender datasets' (tests/data/blender/README.md): N views 4.2 units from the
origin looking at it, 40 degrees of horizontal field of view, their directions on a spiral over the sphere -- heights
evenly spaced from sin(66.1 deg) down to sin(-36.9 deg), each view 137.5 deg (the golden angle) further round than
the last, starting at -107 deg: the training split's spiral and range of heights (its first view is this one's; its
heights are spaced 0.071 apart and its last three held at the bottom, these evenly over the range).

    python3 scripts/capture_cameras.py --views N --width W --height H --out transforms.json [--folder train]

writes a transforms JSON (camera_angle_x, w, h, env_rotation_z_deg 0, frames of file_path FOLDER/r_NNN and
transform_matrix); make_capture.py renders it with Blender, make_ldr_capture.sh turns frames into JPEGs.
"""
import argparse
import json
import math


def look_at(eye):
    """camera-to-world (row-major 4 x 4) of a camera at eye looking at the origin, +Z up: it looks down its -Z"""
    f = [-c for c in eye]
    n = math.sqrt(sum(c * c for c in f))
    f = [c / n for c in f]
    up = [0.0, 0.0, 1.0]
    x = [f[1] * up[2] - f[2] * up[1], f[2] * up[0] - f[0] * up[2], f[0] * up[1] - f[1] * up[0]]
    n = math.sqrt(sum(c * c for c in x))
    x = [c / n for c in x]
    y = [x[1] * f[2] - x[2] * f[1], x[2] * f[0] - x[0] * f[2], x[0] * f[1] - x[1] * f[0]]
    return [[x[0], y[0], -f[0], eye[0]], [x[1], y[1], -f[1], eye[1]], [x[2], y[2], -f[2], eye[2]], [0, 0, 0, 1]]


def cameras(n, radius=4.2, top=66.1, bottom=-36.9, first=-107.0, step=137.5):
    out = []
    zt, zb = math.sin(math.radians(top)), math.sin(math.radians(bottom))
    for i in range(n):
        z = zt + (zb - zt) * (i / (n - 1) if n > 1 else 0.0)
        phi = math.radians(first + step * i)
        r = math.sqrt(max(0.0, 1.0 - z * z))
        out.append(look_at([radius * r * math.cos(phi), radius * r * math.sin(phi), radius * z]))
    return out


def transforms(n, w, h, folder, angle=math.radians(40.0)):
    return {"camera_angle_x": angle, "w": w, "h": h, "env_rotation_z_deg": 0.0,
            "frames": [{"file_path": "./%s/r_%03d" % (folder, i), "transform_matrix": m}
                       for i, m in enumerate(cameras(n))]}


def main():
    p = argparse.ArgumentParser(prog="capture_cameras.py")
    p.add_argument("--views", type=int, required=True)
    p.add_argument("--width", type=int, required=True)
    p.add_argument("--height", type=int, required=True)
    p.add_argument("--folder", default="train")
    p.add_argument("--out", required=True)
    a = p.parse_args()
    with open(a.out, "w") as f:
        json.dump(transforms(a.views, a.width, a.height, a.folder), f, indent=1)


if __name__ == "__main__":
    main()
