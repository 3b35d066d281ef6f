#!/usr/bin/python3
"""Open3D frame-to-frame RGB-D odometry over a semap/TUM sequence: a baseline for semap's registration.

Reads SEQ_DIR/rgb.txt, depth.txt (TUM lists, 'timestamp path'), camera.yaml (the keys semap reads in
lib/semap/io/camera.cpp: fx fy cx cy width height depth_scale, or 'preset: default|fr1|fr2|fr3' filling
the rest; depth_png / depth_scale = metres) and, for --initial groundtruth, groundtruth.txt. Colour frames
are paired with depth frames within 0.02 s as TUM's associate.py (and semap) do: closest pairs first, each
frame used once. Each frame k is registered to frame k-1 by open3d.pipelines.odometry.compute_rgbd_odometry
(identity initial guess, Open3D's default options but depth_max = --max-depth) and the poses are written as
a TUM trajectory. Needs Debian's python3-open3d (0.16) and numpy.

    /usr/bin/python3 scripts/open3d_odometry.py SEQ_DIR --out poses.txt [--jacobian hybrid|color]
        [--max-depth 4.0] [--frames N] [--initial groundtruth|identity] [--json stats.json] [--min-overlap F]
    build/apps/semap eval trajectory --est poses.txt --gt SEQ_DIR/groundtruth.txt

Conventions: poses are camera to world, T_W_C (TUM). compute_rgbd_odometry(source, target) returns the
motion mapping source-camera points into the target camera; with source = frame k and target = frame k-1
that is T_(k-1)_k, so T_W_Ck = T_W_Ck-1 * T_(k-1)_k. The first pose is the ground-truth pose nearest the
first frame (--initial groundtruth, the default) or identity. When the odometry reports failure the last
successful relative motion is reused (constant velocity; identity before any success) and the frame is
counted as failed. Open3D 0.16 hardly ever reports failure: it returns success with an identity or wild
motion even for an all-zero depth frame. --min-overlap F (default 0: off) also fails a frame whose final
correspondence count (information[5, 5]) is below F * width * height.

Time per frame (wall clock, in --json and on stdout) = reading that frame's two images + building its
RGBDImage + the odometry call; frame 0 has no odometry call and is left out of the statistics. The
convention was checked on a semap synth walk at 30 Hz: the returned motion matches the ground-truth
T_(k-1)_k to ~1 mm, its inverse is off by twice the motion.
"""
import argparse
import bisect
import json
import os
import sys
import time

import numpy as np
import open3d as o3d

MAX_DT = 0.02  # s, colour-depth association window (TUM associate.py, semap)
PRESETS = {  # lib/semap/io/camera.cpp IntrinsicsPreset: fx fy cx cy width height depth_scale
    "default": (525.0, 525.0, 319.5, 239.5, 640, 480, 5000.0),
    "fr1": (517.3, 516.5, 318.6, 255.3, 640, 480, 5000.0),
    "fr2": (520.9, 521.0, 325.1, 249.7, 640, 480, 5000.0),
    "fr3": (535.4, 539.2, 320.1, 247.6, 640, 480, 5000.0),
}
KEYS = ("fx", "fy", "cx", "cy", "width", "height", "depth_scale")


class InputError(Exception):
    pass


def data_lines(path, what):
    """(line number, words) of the non-blank, non-comment lines of a text file."""
    if not os.path.isfile(path):
        raise InputError(f"{path}: {what} missing")
    with open(path, encoding="utf-8", errors="replace") as f:
        for no, line in enumerate(f, 1):
            line = line.split("#", 1)[0].strip()
            if line:
                yield no, line.replace(",", " ").split()


def read_camera(path):
    given, preset = {}, None
    for no, words in data_lines(path, "camera file"):
        key, _, value = " ".join(words).partition(":")
        key, value = key.strip(), value.strip()
        if key.startswith("%YAML") or key.startswith("---"):
            continue
        if key == "preset":
            if value not in PRESETS:
                raise InputError(f"{path}:{no}: unknown preset '{value}' ({', '.join(PRESETS)})")
            preset = value
            continue
        if key not in KEYS:
            raise InputError(f"{path}:{no}: unknown key '{key}' ({' '.join(KEYS)} preset)")
        try:
            given[key] = float(value)
        except ValueError:
            raise InputError(f"{path}:{no}: value of '{key}' is not a number") from None
    missing = [k for k in KEYS if k not in given]
    if missing and not preset:
        raise InputError(f"{path}: gives no {', '.join(missing)} (and no 'preset: NAME')")
    k = dict(zip(KEYS, PRESETS[preset])) if preset else {}
    k.update(given)
    w, h = int(k["width"]), int(k["height"])
    if not (w > 0 and h > 0 and w == k["width"] and h == k["height"] and k["fx"] >= 1 and k["fy"] >= 1
            and 0 <= k["cx"] <= w and 0 <= k["cy"] <= h and 1 <= k["depth_scale"] <= 1e6):
        raise InputError(f"{path}: invalid intrinsics {k}")
    return k


def read_list(path):
    entries = []
    for no, words in data_lines(path, "image list"):
        try:
            t = float(words[0])
            assert len(words) >= 2 and np.isfinite(t) and (not entries or t > entries[-1][0])
        except (ValueError, AssertionError):
            raise InputError(f"{path}:{no}: expected 'timestamp path' with increasing timestamps") from None
        entries.append((t, os.path.join(os.path.dirname(path), words[1])))
    if not entries:
        raise InputError(f"{path}: list has no entries")
    return entries


def associate(rgb, depth):
    """(rgb entry, depth entry) pairs within MAX_DT, closest first, each used once, in rgb order."""
    times = [t for t, _ in depth]
    cands = []
    for i, (t, _) in enumerate(rgb):
        j = bisect.bisect_left(times, t - MAX_DT)
        while j < len(times) and times[j] <= t + MAX_DT:
            cands.append((abs(times[j] - t), i, j))
            j += 1
    used_rgb, used_depth, pairs = set(), set(), []
    for _, i, j in sorted(cands):
        if i not in used_rgb and j not in used_depth:
            used_rgb.add(i)
            used_depth.add(j)
            pairs.append((i, j))
    return [(rgb[i], depth[j]) for i, j in sorted(pairs)]


def quat_to_matrix(x, y, z, w):
    n = np.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def matrix_to_quat(R):
    """(qx, qy, qz, qw) of a rotation matrix, qw >= 0 (Shepperd's method)."""
    i = int(np.argmax([R[0, 0], R[1, 1], R[2, 2], np.trace(R)]))
    if i == 3:
        w = np.sqrt(1 + np.trace(R)) / 2
        q = [(R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w), (R[1, 0] - R[0, 1]) / (4 * w), w]
    else:
        j, k = (i + 1) % 3, (i + 2) % 3
        q = [0.0] * 4
        q[i] = np.sqrt(1 + R[i, i] - R[j, j] - R[k, k]) / 2
        q[j] = (R[j, i] + R[i, j]) / (4 * q[i])
        q[k] = (R[k, i] + R[i, k]) / (4 * q[i])
        q[3] = (R[k, j] - R[j, k]) / (4 * q[i])
    q = np.array(q) / np.linalg.norm(q)
    return q if q[3] >= 0 else -q


def groundtruth_pose(path, t0):
    best = None
    for no, words in data_lines(path, "ground truth"):
        try:
            v = [float(x) for x in words[:8]]
            assert len(v) == 8 and all(np.isfinite(v)) and np.linalg.norm(v[4:]) > 1e-6
        except (ValueError, AssertionError):
            raise InputError(f"{path}:{no}: expected 'timestamp tx ty tz qx qy qz qw'") from None
        if best is None or abs(v[0] - t0) < abs(best[0] - t0):
            best = v
    if best is None or abs(best[0] - t0) > MAX_DT:
        raise InputError(f"{path}: no pose within {MAX_DT} s of the first frame ({t0:.6f}); "
                         "try --initial identity")
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = quat_to_matrix(*best[4:8]), best[1:4]
    return T


def read_rgbd(color_path, depth_path, cam, max_depth):
    images = []
    for path in (color_path, depth_path):
        if not os.path.isfile(path):
            raise InputError(f"{path}: image missing")
        img = o3d.io.read_image(path)
        if img.is_empty() or np.asarray(img).shape[:2] != (cam["height"], cam["width"]):
            raise InputError(f"{path}: unreadable or not {int(cam['width'])}x{int(cam['height'])}")
        images.append(img)
    return o3d.geometry.RGBDImage.create_from_color_and_depth(
        images[0], images[1], depth_scale=cam["depth_scale"], depth_trunc=max_depth, convert_rgb_to_intensity=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("seq")
    ap.add_argument("--out", required=True, help="TUM trajectory to write")
    ap.add_argument("--jacobian", choices=("hybrid", "color"), default="hybrid")
    ap.add_argument("--max-depth", type=float, default=4.0, help="depth beyond this is ignored [m]")
    ap.add_argument("--frames", type=int, help="only the first N associated frames")
    ap.add_argument("--initial", choices=("groundtruth", "identity"), default="groundtruth")
    ap.add_argument("--json", help="write frames, failed, ms/frame median and mean")
    ap.add_argument("--min-overlap", type=float, default=0.0,
                    help="also fail frames with fewer correspondences than this fraction of the pixels")
    a = ap.parse_args()
    if a.frames is not None and a.frames < 1 or not a.max_depth > 0:
        ap.error("--frames must be >= 1 and --max-depth > 0")
    poses, ms, failed, velocity, prev = [], [], 0, np.eye(4), None
    try:
        if not os.path.isdir(a.seq):
            raise InputError(f"{a.seq}: sequence directory does not exist")
        cam = read_camera(os.path.join(a.seq, "camera.yaml"))
        pairs = associate(read_list(os.path.join(a.seq, "rgb.txt")), read_list(os.path.join(a.seq, "depth.txt")))
        if not pairs:
            raise InputError(f"{a.seq}/rgb.txt: no colour frame has a depth frame within {MAX_DT} s")
        pairs = pairs[:a.frames] if a.frames else pairs
        T = (groundtruth_pose(os.path.join(a.seq, "groundtruth.txt"), pairs[0][0][0])
             if a.initial == "groundtruth" else np.eye(4))
        intr = o3d.camera.PinholeCameraIntrinsic(int(cam["width"]), int(cam["height"]),
                                                 cam["fx"], cam["fy"], cam["cx"], cam["cy"])
        odometry = o3d.pipelines.odometry
        jac = (odometry.RGBDOdometryJacobianFromHybridTerm() if a.jacobian == "hybrid"
               else odometry.RGBDOdometryJacobianFromColorTerm())
        option = odometry.OdometryOption(depth_max=a.max_depth)
        for k, ((t, color_path), (_, depth_path)) in enumerate(pairs):
            start = time.perf_counter()
            rgbd = read_rgbd(color_path, depth_path, cam, a.max_depth)
            if prev is not None:  # source = frame k, target = frame k-1: returns T_(k-1)_k
                ok, T_prev_k, info = odometry.compute_rgbd_odometry(rgbd, prev, intr, np.eye(4), jac, option)
                ms.append(1000 * (time.perf_counter() - start))
                if ok and info[5, 5] >= a.min_overlap * cam["width"] * cam["height"]:
                    velocity = T_prev_k
                else:
                    failed += 1
                T = T @ velocity
            poses.append((t, T))
            prev = rgbd
            print(f"\rframe {k + 1}/{len(pairs)}, {failed} failed", end="", file=sys.stderr)
        print(file=sys.stderr)
    except InputError as e:
        print(("\n" if poses else "") + f"open3d_odometry: {e}", file=sys.stderr)
        return 1
    with open(a.out, "w") as f:
        f.write("# timestamp tx ty tz qx qy qz qw\n")
        for t, P in poses:
            f.write(f"{t:.6f} " + " ".join(f"{v:.7f}" for v in (*P[:3, 3], *matrix_to_quat(P[:3, :3]))) + "\n")
    stats = {"frames": len(pairs), "failed": failed,
             "ms_per_frame_median": float(np.median(ms)) if ms else 0.0,
             "ms_per_frame_mean": float(np.mean(ms)) if ms else 0.0, "jacobian": a.jacobian,
             "min_overlap": a.min_overlap}
    print(json.dumps(stats))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(stats, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
