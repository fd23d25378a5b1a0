#!/usr/bin/env python3
"""Lower bound on the in-flight ATE of a run of lcv_firmware_demo.

Usage: toolchains/online_ate_floor.py [--revisit-m R] OUT_DIR [OUT_DIR ...]

Before its first loop an in-flight estimate has nothing but odometry. This prints, per run, the
aligned ATE (as online_ate_m: rigid 2D alignment to the ground truth, the one of
trajectory_error_by_segment.py) of trajectories that follow the odometry exactly up to a frame
and the ground truth itself from that frame on:
- from the first frame at which a correct loop entered this run's map (loops.csv: in_map 1,
  correct 1, verified_at_frame): the best any in-flight estimate built on this run's loops can do;
- from the first frame at which the route first returns within R metres (default 5) of a place
  passed more than 100 m of travel before (the ground truth alone): the best any loop detector
  could allow on this route and odometry.
Then the run's own figures (odometry_kitti.txt, online_kitti.txt, trajectory_kitti.txt). The
floors assume perfect loop information and no error at all after the loop, so they are far below
what any estimate reaches; their point is the part of the error that no loop can remove.
(docs/demo_results.md, "The map in flight", was produced with it.)
"""
import csv
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from trajectory_error_by_segment import align, load, rms  # noqa: E402


def aligned_ate(estimate, truth):
    aligned = align(estimate, truth)
    return rms([math.hypot(p[0] - q[0], p[1] - q[1]) for p, q in zip(aligned, truth)])


def first_correct_loop(folder):
    first = None
    with open(folder + "/loops.csv") as f:
        for row in csv.DictReader(f):
            if row["in_map"] == "1" and row["correct"] == "1":
                frame = int(row["verified_at_frame"])
                first = frame if first is None else min(first, frame)
    return first


def first_revisit(truth, radius, minimum_travel=100.0):
    travel = [0.0]
    for a, b in zip(truth, truth[1:]):
        travel.append(travel[-1] + math.hypot(b[0] - a[0], b[1] - a[1]))
    cell = radius
    grid = {}
    pending = 0  # frames [0, pending) are in the grid
    for t, p in enumerate(truth):
        while pending < t and travel[t] - travel[pending] > minimum_travel:
            q = truth[pending]
            grid.setdefault((int(q[0] // cell), int(q[1] // cell)), []).append(pending)
            pending += 1
        cx, cy = int(p[0] // cell), int(p[1] // cell)
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for s in grid.get((cx + dx, cy + dy), ()):
                    if math.hypot(truth[s][0] - p[0], truth[s][1] - p[1]) < radius:
                        return t
    return None


def main():
    arguments = sys.argv[1:]
    radius = 5.0
    if "--revisit-m" in arguments:
        at = arguments.index("--revisit-m")
        radius = float(arguments[at + 1])
        del arguments[at:at + 2]
    if not arguments:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        sys.exit(2)
    for folder in arguments:
        truth = load(folder + "/groundtruth_kitti.txt")
        odometry = load(folder + "/odometry_kitti.txt")
        figures = []
        for label, frame in (("first correct loop in the map", first_correct_loop(folder)),
                             ("first revisit within %.0f m" % radius, first_revisit(truth, radius))):
            if frame is None:
                figures.append("%s: none" % label)
            else:
                floor = aligned_ate(odometry[:frame] + truth[frame:], truth)
                figures.append("%s at frame %d: floor %.3f m" % (label, frame, floor))
        own = ["%s %.3f" % (name, aligned_ate(load("%s/%s_kitti.txt" % (folder, name)), truth))
               for name in ("odometry", "online", "trajectory")]
        print("%s: %s; %s | run: %s m" % (folder, figures[0], figures[1], ", ".join(own)))


if __name__ == "__main__":
    main()
