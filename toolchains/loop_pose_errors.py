#!/usr/bin/env python3
"""Error of the metric loop poses that the main map kept, for runs of lcv_firmware_demo.

Usage: toolchains/loop_pose_errors.py [--by-distance] OUT_DIR [OUT_DIR ...]
For every loop of OUT_DIR/loops.csv with a metric pose that the map kept (in_map 1, kept_by_map 1),
the pose of the match frame seen from the query frame (pose_x, pose_y, pose_yaw) against the same
relative pose of the ground truth (OUT_DIR/groundtruth_kitti.txt, KITTI camera convention: planar
x forward = t_z, y left = -t_x, yaw = atan2(-r02, r22) as lcv::planar_motion). Prints per run the
count, the translation error's median and 90th percentile, and the median and 90th percentile of
the true distance between the two frames. With --by-distance, also per band of the estimated
translation's length (the loop's |(pose_x, pose_y)|): count, translation error p50 / p90 / rms and
yaw error rms. (docs/demo_comparison.md, "The map" and "Loop-pose noise", were produced with it.)
"""
import csv
import math
import sys


def load(path):
    poses = []
    with open(path) as f:
        for line in f:
            a = [float(x) for x in line.split()]
            poses.append((a[11], -a[3], math.atan2(-a[2], a[10])))
    return poses


def relative(a, b):
    dx, dy = b[0] - a[0], b[1] - a[1]
    c, s = math.cos(a[2]), math.sin(a[2])
    return (c * dx + s * dy, -s * dx + c * dy)


def percentile(values, fraction):
    ordered = sorted(values)
    if not ordered:
        return float("nan")
    position = fraction * (len(ordered) - 1)
    low = int(math.floor(position))
    high = min(low + 1, len(ordered) - 1)
    return ordered[low] + (ordered[high] - ordered[low]) * (position - low)


BANDS = [(0.0, 0.25), (0.25, 0.5), (0.5, 1.0), (1.0, 2.0), (2.0, 4.0), (4.0, math.inf)]


def rms(values):
    return math.sqrt(sum(v * v for v in values) / len(values))


def main():
    arguments = sys.argv[1:]
    by_distance = "--by-distance" in arguments
    folders = [a for a in arguments if a != "--by-distance"]
    if not folders:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        sys.exit(2)
    for folder in folders:
        truth = load(folder + "/groundtruth_kitti.txt")
        errors = []
        apart = []
        bands = [([], []) for _ in BANDS]  # per band: translation errors, yaw errors
        with open(folder + "/loops.csv") as f:
            for row in csv.DictReader(f):
                if row["in_map"] != "1" or row["kept_by_map"] != "1" or row["pose_x"] == "":
                    continue
                query, match = int(row["query"]), int(row["match"])
                tx, ty = relative(truth[query], truth[match])
                x, y = float(row["pose_x"]), float(row["pose_y"])
                error = math.hypot(x - tx, y - ty)
                errors.append(error)
                apart.append(math.hypot(tx, ty))
                yaw = truth[match][2] - truth[query][2]
                yaw_error = abs((float(row["pose_yaw"]) - yaw + math.pi) % (2 * math.pi) - math.pi)
                estimated = math.hypot(x, y)
                for (low, high), (band_errors, band_yaws) in zip(BANDS, bands):
                    if low <= estimated < high:
                        band_errors.append(error)
                        band_yaws.append(yaw_error)
        print("%s: %d kept loops with a pose; pose error p50 %.3f p90 %.3f m; frames apart p50 "
              "%.2f p90 %.2f m" % (folder, len(errors), percentile(errors, 0.5),
                                   percentile(errors, 0.9), percentile(apart, 0.5),
                                   percentile(apart, 0.9)))
        if not by_distance:
            continue
        for (low, high), (band_errors, band_yaws) in zip(BANDS, bands):
            if not band_errors:
                continue
            print("  estimated %.2f-%.2f m: %d loops; error p50 %.3f p90 %.3f rms %.3f m; yaw rms "
                  "%.4f rad" % (low, high, len(band_errors), percentile(band_errors, 0.5),
                                percentile(band_errors, 0.9), rms(band_errors), rms(band_yaws)))


if __name__ == "__main__":
    main()
