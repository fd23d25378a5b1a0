#!/usr/bin/env python3
"""Measures, on an lcv_firmware_demo run of the rendered campus with every candidate verified, what
the constraint simulator's realism switches need (docs/guided_sampling.md "Realism switches"): the
verifier's inliers for different places (> 20 m apart) and for true pairs (< 10 m) by heading
difference and by distance, and retrieval by pass: for each frame and each earlier pass (a run of
consecutive frames within 10 m, at least 100 m of travel back) whether a candidate of the frame
lies in it, by heading difference, and the hit/miss transitions along a pass (same direction).
Standard library only. Usage:
  sed 's/^  setting: "7"/  setting: "exhaustive"/' firmware_demo/config/campus.yaml > /tmp/exh.yaml
  build/host/bin/lcv_firmware_demo --source sim --config /tmp/exh.yaml --out build/exh
  toolchains/measure_sim_realism.py build/exh
"""
import csv, math, sys, collections
d = sys.argv[1] if len(sys.argv) > 1 else 'build/exh'
frames = list(csv.DictReader(open(d + '/frames.csv')))
T = [(float(f['truth_x']), float(f['truth_y']), float(f['truth_yaw'])) for f in frames]
n = len(T)
trav = [0.0]
for i in range(1, n):
    trav.append(trav[-1] + math.hypot(T[i][0]-T[i-1][0], T[i][1]-T[i-1][1]))
ver = list(csv.DictReader(open(d + '/verifications.csv')))
def dist(a, b): return math.hypot(T[a][0]-T[b][0], T[a][1]-T[b][1])
def dyaw(a, b):
    x = abs(T[a][2]-T[b][2]) % (2*math.pi)
    return math.degrees(min(x, 2*math.pi - x))
cand = collections.defaultdict(set)
same, diff = [], []
by_angle = collections.defaultdict(list)
by_dist = collections.defaultdict(list)
for v in ver:
    q, m, k = int(v['query']), int(v['match']), int(v['inliers'])
    if q >= n or m >= n: continue
    cand[q].add(m)
    if dist(q, m) < 10.0:
        same.append(k)
        by_angle[int(dyaw(q, m) // 15)].append(k)
        if dyaw(q, m) < 45: by_dist[int(dist(q, m) // 2)].append(k)
    elif dist(q, m) > 20.0:
        diff.append(k)
def q(xs):
    xs = sorted(xs)
    return ' '.join(str(xs[min(len(xs)-1, (len(xs)-1)*i//20)]) for i in range(21)) if xs else '-'
def summary(name, xs):
    if not xs: print(name, 'none'); return
    print('%s: %d, mean %.2f, >=8 %.3f, quantiles: %s' % (name, len(xs), sum(xs)/len(xs), sum(1 for x in xs if x >= 8)/len(xs), q(xs)))
summary('different places (> 20 m)', diff)
summary('same place (< 10 m)', same)
for b in sorted(by_angle): summary('  view diff %d-%d deg' % (b*15, b*15+15), by_angle[b])
for b in sorted(by_dist): summary('  same dir, distance %d-%d m' % (b*2, b*2+2), by_dist[b])
# retrieval: passes per frame
prev = []  # list of (lo, hi, detected)
trans = collections.Counter()
first = collections.Counter()
det_by_dir = collections.Counter(); tot_by_dir = collections.Counter()
for t in range(n):
    partners = [m for m in range(t) if trav[t]-trav[m] >= 100.0 and dist(t, m) < 10.0]
    passes = []
    for m in partners:
        if passes and m == passes[-1][1] + 1: passes[-1][1] = m
        else: passes.append([m, m])
    cur = []
    for lo, hi in passes:
        detected = any(lo <= c <= hi for c in cand.get(t, ()))
        closest = min(range(lo, hi+1), key=lambda m: dist(t, m))
        heading_bin = min(11, int(dyaw(t, closest) // 15))  # 15-degree bins
        tot_by_dir[heading_bin] += 1; det_by_dir[heading_bin] += detected
        p = None
        for plo, phi, pdet in prev:
            if plo <= hi + 5 and lo <= phi + 5: p = pdet; break
        if heading_bin < 2:  # the chain along same-direction passes
            if p is None: first[detected] += 1
            else: trans[(p, detected)] += 1
        cur.append((lo, hi, detected))
    prev = cur
for b in sorted(tot_by_dir): print('pass-frames at view diff %d-%d deg: %d, retrieved %.3f' % (b*15, b*15+15, tot_by_dir[b], det_by_dir[b]/tot_by_dir[b]))
print('first frame of a same-direction pass detected: %d of %d' % (first[True], first[True]+first[False]))
hh, hm, mh, mm = trans[(True,True)], trans[(True,False)], trans[(False,True)], trans[(False,False)]
print('transitions: hit->hit %d hit->miss %d miss->hit %d miss->miss %d' % (hh, hm, mh, mm))
if hh+hm and mh+mm:
    a = hm/(hh+hm); b = mh/(mh+mm)
    print('P(miss|hit) %.3f  P(hit|miss) %.3f  stationary P(hit) %.3f  mean hit run %.1f  mean miss run %.1f' % (a, b, b/(a+b), 1/a if a else float('inf'), 1/b if b else float('inf')))
