#!/usr/bin/env python3
"""Open3D baseline of bench_match_sensors: the same scans, the same starts, printed beside our matcher and
PCL's scaled ICP (their per-scan results come from the C++ bench's scans.csv).

Usage (bench/run_match_open3d.sh sets up the venv and calls this):
    match_open3d.py SCAN_DIR [--max-scans N] [--sensors a,b] [--views 1,3]

For every scan in SCAN_DIR/scans.csv with baseline = 1 (the scans the PCL baseline ran on; at most N per
sensor and view count, the first ones), and every database item: Open3D's scaled point-to-point ICP
(TransformationEstimationPointToPoint(with_scaling=True)) of the scan (source) against the item's surface
samples (target, the files the PCL baseline used) from the matcher's 36 starts (principal axes with 4 sign
flips and the 32 super-Fibonacci rotations of uniform_rotations.csv; translation from the centroids, scale
from the RMS radii clamped to [0.5, 2]), coarse to fine like the matcher (all starts 15 iterations on a
12 mm voxel downsample, the best 3 20 iterations on 4 mm, the best 15 on the full scan), then refined by
point-to-plane ICP (rigid, on the scaled scan, target normals from the mesh, 15 iterations). Starts and items
are ranked by the mean squared distance of the scan to the nearest target sample divided by s^2 (scan units).
Times are per object match (all starts and stages for one item) on one thread (OMP_NUM_THREADS=1).
Writes SCAN_DIR/open3d_results.csv and prints a table and one JSON line.
"""
import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import csv  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
import open3d as o3d  # noqa: E402

reg = o3d.pipelines.registration


def load_cloud(path, with_normals):
    data = np.loadtxt(path, comments="#", ndmin=2)
    pcd = o3d.geometry.PointCloud()
    pcd.points = o3d.utility.Vector3dVector(data[:, :3])
    if with_normals and data.shape[1] >= 6:
        pcd.normals = o3d.utility.Vector3dVector(data[:, 3:6])
    return pcd


def floats(row, keys):
    return np.array([float(row[k]) for k in keys])


def start_rotations(axes_m, axes_s, spread):
    flips = [(1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1)]
    return [axes_m @ np.diag(f) @ axes_s.T for f in flips] + spread


def residual(source, target, T):
    """Mean squared distance of T source to the target's nearest sample, over s^2 (scan units)."""
    s = np.cbrt(np.linalg.det(T[:3, :3]))
    moved = o3d.geometry.PointCloud(source)
    moved.transform(T)
    d = np.asarray(moved.compute_point_cloud_distance(target))
    return float(np.mean(d * d)) / (s * s)


def p2p(source, target, T, max_dist, iterations):
    est = reg.TransformationEstimationPointToPoint(with_scaling=True)
    crit = reg.ICPConvergenceCriteria(relative_fitness=1e-12, relative_rmse=1e-12, max_iteration=iterations)
    return np.asarray(reg.registration_icp(source, target, max_dist, T, est, crit).transformation)


def fit_item(scan, item, spread):
    """Best scaled fit of the scan to one item; returns (4x4 T with p_M = T p_W, mean squared residual)."""
    full, fine, coarse, c_s, axes_s, rms_s = scan
    s0 = float(np.clip(item["rms"] / rms_s, 0.5, 2.0))
    fits = []
    for R in start_rotations(item["axes"], axes_s, spread):
        T = np.eye(4)
        T[:3, :3] = s0 * R
        T[:3, 3] = item["centroid"] - s0 * R @ c_s
        T = p2p(coarse, item["samples"], T, 0.05, 15)
        fits.append((residual(coarse, item["samples"], T), T))
    fits.sort(key=lambda f: f[0])
    best = None
    for _, T0 in fits[:3]:
        T = p2p(fine, item["samples"], T0, 0.02, 20)
        r = residual(fine, item["samples"], T)
        if best is None or r < best[0]:
            best = (r, T)
    T = p2p(full, item["samples"], best[1], 0.01, 15)
    # Point-to-plane refinement (rigid) of the scaled scan.
    scaled = o3d.geometry.PointCloud(full)
    scaled.transform(T)
    crit = reg.ICPConvergenceCriteria(relative_fitness=1e-12, relative_rmse=1e-12, max_iteration=15)
    plane = reg.registration_icp(scaled, item["samples"], 0.01, np.eye(4), reg.TransformationEstimationPointToPlane(),
                                 crit)
    T = np.asarray(plane.transformation) @ T
    return T, residual(full, item["samples"], T)


def pose_errors(T, a, R_wo, t_wo, revolved):
    s = np.cbrt(np.linalg.det(T[:3, :3]))
    u, _, vt = np.linalg.svd(T[:3, :3] / s)
    R_ms = u @ vt
    R_wo_est = R_ms.T
    if revolved:
        c = float(R_wo_est[:, 2] @ R_wo[:, 2])
    else:
        c = (np.trace(R_wo_est.T @ R_wo) - 1.0) / 2.0
    rot = np.degrees(np.arccos(np.clip(c, -1.0, 1.0)))
    origin = R_wo_est @ (-T[:3, 3]) / s
    return rot, np.linalg.norm(origin - t_wo) * 1e3, abs(s * a - 1.0) * 100.0


def median(v):
    return float(np.median(v)) if len(v) else float("nan")


def p90(v):
    return float(np.percentile(v, 90)) if len(v) else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scan_dir")
    ap.add_argument("--max-scans", type=int, default=0, help="per sensor and view count (0: every baseline scan)")
    ap.add_argument("--sensors", default="", help="comma-separated subset")
    ap.add_argument("--views", default="1,3")
    args = ap.parse_args()
    d = args.scan_dir
    with open(os.path.join(d, "uniform_rotations.csv")) as f:
        spread = [np.array([float(x) for x in r.values()]).reshape(3, 3) for r in csv.DictReader(f)]
    items = []
    with open(os.path.join(d, "items.csv")) as f:
        for r in csv.DictReader(f):
            items.append({
                "name": r["name"],
                "samples": load_cloud(r["samples"], True),
                "centroid": floats(r, ["cx", "cy", "cz"]),
                "axes": floats(r, ["a%d%d" % (i, j) for i in range(3) for j in range(3)]).reshape(3, 3),
                "rms": float(r["rms_radius"]),
            })
    with open(os.path.join(d, "scans.csv")) as f:
        rows = [r for r in csv.DictReader(f) if r["baseline"] == "1"]
    sensors = [s for s in args.sensors.split(",") if s]
    views = [int(v) for v in args.views.split(",") if v]
    rows = [r for r in rows if (not sensors or r["sensor"] in sensors) and int(r["views"]) in views]
    if args.max_scans > 0:
        rows = [r for r in rows if int(r["n"]) < args.max_scans]
    print("Open3D %s, numpy %s; %d scans x %d items, OMP_NUM_THREADS=%s" %
          (o3d.__version__, np.__version__, len(rows), len(items), os.environ.get("OMP_NUM_THREADS")), flush=True)
    out = []
    for r in rows:
        if int(r["num_points"]) < 30:  # the C++ bench counted it as a miss too
            out.append(dict(r, o3d_winner=-1, o3d_rot_deg=180.0, o3d_trans_mm=1e3, o3d_scale_pct=100.0,
                            o3d_object_ms=0.0, o3d_database_ms=0.0))
            continue
        full = load_cloud(r["file"], False)
        scan = (full, full.voxel_down_sample(0.004), full.voxel_down_sample(0.012),
                floats(r, ["sx", "sy", "sz"]),
                floats(r, ["s%d%d" % (i, j) for i in range(3) for j in range(3)]).reshape(3, 3),
                float(r["scan_rms"]))
        truth_item = int(r["item"])
        best, winner, total, own = np.inf, -1, 0.0, None
        for j, item in enumerate(items):
            t0 = time.perf_counter()
            T, res = fit_item(scan, item, spread)
            ms = (time.perf_counter() - t0) * 1e3
            total += ms
            if res < best:
                best, winner = res, j
            if j == truth_item:
                own = (T, ms)
        rot, trn, scl = pose_errors(own[0], float(r["scale_a"]),
                                    floats(r, ["R%d%d" % (i, j) for i in range(3) for j in range(3)]).reshape(3, 3),
                                    floats(r, ["tx", "ty", "tz"]), r["revolved"] == "1")
        out.append(dict(r, o3d_winner=winner, o3d_rot_deg=rot, o3d_trans_mm=trn, o3d_scale_pct=scl,
                        o3d_object_ms=own[1], o3d_database_ms=total))
        print("  %-11s v%s #%-3s %-20s -> ours %-20s pcl %-20s open3d %-20s (%.0f ms)" %
              (r["sensor"], r["views"], r["n"], r["item_name"], name_of(items, r["ours_winner"]),
               name_of(items, r["pcl_winner"]), items[winner]["name"] if winner >= 0 else "-", total), flush=True)
    if out:
        with open(os.path.join(d, "open3d_results.csv"), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(out[0].keys()))
            w.writeheader()
            w.writerows(out)
    print("\n%-12s %5s %-8s %5s %7s %8s %8s %8s %8s %9s %9s" %
          ("sensor", "views", "method", "scans", "top1%", "rot_med", "trn_med", "scl_med%", "scl_p90%", "obj_ms",
           "db_ms"))
    summary = {"bench": "match_open3d", "open3d": o3d.__version__}
    for sensor in dict.fromkeys(r["sensor"] for r in out):
        for v in views:
            sel = [r for r in out if r["sensor"] == sensor and int(r["views"]) == v]
            if not sel:
                continue
            for method in ("ours", "pcl", "o3d"):
                top1 = 100.0 * np.mean([int(r[method + "_winner"]) == int(r["item"]) for r in sel])
                col = {k: [float(r[method + "_" + k]) for r in sel]
                       for k in ("rot_deg", "trans_mm", "scale_pct", "object_ms", "database_ms")}
                print("%-12s %5d %-8s %5d %7.1f %8.2f %8.2f %8.2f %8.2f %9.1f %9.0f" %
                      (sensor, v, {"o3d": "open3d"}.get(method, method), len(sel), top1, median(col["rot_deg"]),
                       median(col["trans_mm"]), median(col["scale_pct"]), p90(col["scale_pct"]),
                       median(col["object_ms"]), median(col["database_ms"])))
                key = "%s_v%d_%s" % (sensor, v, method)
                summary.update({key + "_n": len(sel), key + "_top1_pct": top1,
                                key + "_scale_med_pct": median(col["scale_pct"]),
                                key + "_object_ms_med": median(col["object_ms"])})
            ratio = median([float(r["o3d_object_ms"]) for r in sel]) / median([float(r["ours_object_ms"]) for r in sel])
            print("%-12s %5d open3d/ours object-match time %.1fx" % (sensor, v, ratio))
            summary["%s_v%d_open3d_over_ours_object_time" % (sensor, v)] = ratio
    print(json.dumps(summary))


def name_of(items, index):
    i = int(index)
    return items[i]["name"] if i >= 0 else "-"


if __name__ == "__main__":
    main()
