#!/usr/bin/env python3
"""Frame-to-frame errors of the odometry, for the trajectories lcv_firmware_demo writes.

Usage: toolchains/odometry_increment_errors.py OUT_DIR [OUT_DIR ...]
Reads OUT_DIR/{odometry,groundtruth}_tum.txt (planar, z up: yaw from the quaternion) and compares
each frame's odometry increment with the true one: the yaw error of the increment (mean = a bias
that the trajectory integrates, standard deviation = the noise of one frame), the same on the
straight frames only (true yaw change below 0.01 rad), the error of the increment's length, and
the yaw error the odometry has gathered at the last frame. Independent of any alignment, so it
separates a per-frame bias from the random walk that ATE figures mix with it.
(docs/vision.md, "The sub-pixel fit", was produced with it.)
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from analyse_demo import load_tum as load  # noqa: E402  (planar: yaw = 2 atan2(qz, qw))


def mean_sd(values):
    if not values:
        return 0.0, 0.0
    m = sum(values) / len(values)
    return m, math.sqrt(sum((v - m) ** 2 for v in values) / len(values))


def main():
    if len(sys.argv) < 2:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    for out in sys.argv[1:]:
        odometry = load(out + '/odometry_tum.txt')
        truth = load(out + '/groundtruth_tum.txt')
        n = min(len(odometry), len(truth))
        yaw, straight, length = [], [], []
        for i in range(1, n):
            true_turn = math.remainder(truth[i][2] - truth[i - 1][2], 2.0 * math.pi)
            turn = math.remainder(odometry[i][2] - odometry[i - 1][2], 2.0 * math.pi)
            yaw.append(turn - true_turn)
            if abs(true_turn) < 0.01:
                straight.append(turn - true_turn)
            length.append(math.hypot(odometry[i][0] - odometry[i - 1][0],
                                     odometry[i][1] - odometry[i - 1][1]) -
                          math.hypot(truth[i][0] - truth[i - 1][0], truth[i][1] - truth[i - 1][1]))
        ym, ys = mean_sd(yaw)
        sm, ss = mean_sd(straight)
        lm, ls = mean_sd(length)
        final = math.remainder(odometry[n - 1][2] - truth[n - 1][2], 2.0 * math.pi)
        print('%s: %d frames; yaw error per frame mean %+.2e sd %.2e rad (straight frames %d: mean '
              '%+.2e sd %.2e); length error per frame mean %+.2e sd %.2e m; yaw error at the last '
              'frame %+.4f rad' % (out, n, ym, ys, len(straight), sm, ss, lm, ls, final))
    return 0


if __name__ == '__main__':
    sys.exit(main())
