#!/usr/bin/env python3
"""Where the demo's trajectory error is: reads an lcv_firmware_demo output folder (default
build/demo) and prints, per block of frames, the largest unaligned position error of the odometry
and of the corrected trajectory against the ground truth, the frames that have a true loop partner
(closer than 10 m, at least 100 m of travel apart) with their heading relative to the closest
partner, the frames recalled (a correct matched loop), and the loops the map kept. With
--verified-from F, also which query frames the matched verifications made at frames >= F were
for. Standard library only. Usage: toolchains/analyse_demo.py [DIR] [--block N] [--verified-from F]
"""
import argparse
import collections
import csv
import math
import os


def load_tum(path):
    poses = []
    with open(path) as f:
        for line in f:
            if line.startswith('#') or not line.strip():
                continue
            v = [float(x) for x in line.split()]
            poses.append((v[1], v[2], 2.0 * math.atan2(v[6], v[7])))
    return poses


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument('dir', nargs='?', default='build/demo')
    parser.add_argument('--block', type=int, default=500)
    parser.add_argument('--verified-from', type=int, default=None)
    args = parser.parse_args()
    truth = load_tum(os.path.join(args.dir, 'groundtruth_tum.txt'))
    odometry = load_tum(os.path.join(args.dir, 'odometry_tum.txt'))
    corrected = load_tum(os.path.join(args.dir, 'trajectory_tum.txt'))
    with open(os.path.join(args.dir, 'loops.csv')) as f:
        loops = list(csv.DictReader(f))
    n = min(len(truth), len(odometry), len(corrected))
    travelled = [0.0]
    for i in range(1, n):
        travelled.append(travelled[-1] + math.dist(truth[i][:2], truth[i - 1][:2]))
    # Closest true partner of every frame (MISSION.md: < 10 m, >= 100 m of travel apart).
    direction = [None] * n
    for i in range(n):
        best = None
        for j in range(i):
            if travelled[i] - travelled[j] < 100.0:
                break
            d = math.dist(truth[i][:2], truth[j][:2])
            if d < 10.0 and (best is None or d < best[0]):
                best = (d, j)
        if best is not None:
            turn = abs((truth[i][2] - truth[best[1]][2] + math.pi) % (2 * math.pi) - math.pi)
            direction[i] = ('same' if turn < math.pi / 4 else
                            'opposite' if turn > 3 * math.pi / 4 else 'crossing')
    recalled = {int(r['query']) for r in loops if r['correct'] == '1'}
    kept = collections.Counter(int(r['query']) // args.block for r in loops
                               if r['kept_by_map'] == '1')
    print('frames | odometry max err | corrected max err | with partner (same/opposite/crossing)'
          ' | recalled | loops kept')
    for start in range(0, n, args.block):
        frames = range(start, min(n, start + args.block))
        e_odo = max(math.dist(odometry[i][:2], truth[i][:2]) for i in frames)
        e_cor = max(math.dist(corrected[i][:2], truth[i][:2]) for i in frames)
        kinds = collections.Counter(direction[i] for i in frames if direction[i] is not None)
        print(f'{start}-{frames[-1]} | {e_odo:.2f} m | {e_cor:.2f} m | {sum(kinds.values())} '
              f'({kinds["same"]}/{kinds["opposite"]}/{kinds["crossing"]}) | '
              f'{sum(1 for i in frames if i in recalled)} | {kept[start // args.block]}')
    if args.verified_from is not None:
        late = [r for r in loops if int(r['verified_at_frame']) >= args.verified_from]
        by_query = collections.Counter(int(r['query']) // args.block * args.block for r in late)
        print(f'matched verifications at frames >= {args.verified_from}: {len(late)}, '
              'by query block:', dict(sorted(by_query.items())))


if __name__ == '__main__':
    main()
