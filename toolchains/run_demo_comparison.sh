#!/usr/bin/env bash
# The sampling strategies through the real image pipeline (issue 14, item 4): lcv_firmware_demo on
# the rendered campus, the built-in route and the campus driven along KITTI 00's ground truth
# (--source sim:FILE), for newest-first, uniform (setting 1), exhaustive (every admitted candidate
# verified: unbounded K, an offline reference) and settings 3, 7, 8, 12, 13, over seeds 1..SEEDS
# (guided_sampling.seed; newest-first and exhaustive draw nothing at random and run once). Every
# other key is firmware_demo/config/campus.yaml's (on KITTI 00 with odometry.max_translation_m 2.0: a
# car at 10 Hz moves up to 1.34 m a frame). Writes docs/demo_comparison.md and
# docs/demo_comparison.json (one row per run). Usage:
#   toolchains/run_demo_comparison.sh [SEEDS] [ROUTE ...]      (default 1 seed; campus kitti00)
# Runs already in build/demo_comparison/ are kept (delete the folder to redo them), so more seeds
# can be added later. One run takes 2-5 min on one x86 core: run it pinned, e.g.
#   taskset -c 1 toolchains/run_demo_comparison.sh 2
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=${1:-1}
shift || true
routes=("$@")
[ ${#routes[@]} -eq 0 ] && routes=(campus kitti00)
kitti=../shared/data/trajectories/KITTI_00_gt.txt
demo=${LCV_DEMO:-build/host/bin/lcv_firmware_demo}  # LCV_DEMO: another build of the demo
work=build/demo_comparison
mkdir -p "$work"
# LCV_DEMO_SETTINGS="7 8": only those settings (e.g. more seeds of some of them).
read -r -a settings <<<"${LCV_DEMO_SETTINGS:-newest 1 exhaustive 3 7 8 12 13}"

for route in "${routes[@]}"; do
  case "$route" in
    campus) source_arg=sim ;;
    kitti00)
      [ -f "$kitti" ] || { echo "run_demo_comparison: $kitti not found, kitti00 skipped" >&2; continue; }
      source_arg="sim:$kitti" ;;
    *) echo "usage: $0 [SEEDS] [campus|kitti00 ...]" >&2; exit 2 ;;
  esac
  for setting in "${settings[@]}"; do
    for seed in $(seq 1 "$seeds"); do
      if [ "$setting" = newest ] || [ "$setting" = exhaustive ]; then
        [ "$seed" = 1 ] || continue
      fi
      name="$route-s$setting-seed$seed"
      out="$work/$name"
      if [ -f "$out/report.json" ]; then
        continue
      fi
      config="$work/$name.yaml"
      sed -e "s/^  setting: \"7\"/  setting: \"$setting\"\n  seed: $seed/" \
        firmware_demo/config/campus.yaml >"$config"
      grep -q "^  setting: \"$setting\"" "$config" || {
        echo "run_demo_comparison: could not set the setting in $config" >&2
        exit 1
      }
      # KITTI 00 is a car at 10 Hz: up to 1.34 m a frame, beyond the odometry's plausibility limit
      # for the campus walk (odometry.max_translation_m, 1 m), which refused 1036 of its frames.
      if [ "$route" = kitti00 ]; then
        printf 'odometry:\n  max_translation_m: 2.0\n' >>"$config"
      fi
      echo "run_demo_comparison: $name" >&2
      rm -rf "$out.partial"
      "$demo" --source "$source_arg" --config "$config" --out "$out.partial" --quiet \
        >"$work/$name.log" 2>&1 || {
        echo "run_demo_comparison: $name failed (exit $?), see $work/$name.log" >&2
        exit 1
      }
      rm -rf "$out"
      mv "$out.partial" "$out"
    done
  done
done

python3 - "$work" <<'EOF'
import csv, json, os, re, statistics, sys

work = sys.argv[1]
header = open('lib/guided_sampling/include/lcv/guided_sampling/strategy.hpp').read()
default = re.search(r'kDefaultSettingName\s*=\s*"([^"]+)"', header).group(1)
names = {'newest': 'newest-first', '1': 'uniform (1)', 'exhaustive': 'exhaustive'}
route_names = {'campus': 'campus (built-in, 3000 frames)', 'kitti00': 'KITTI 00 route (4541 frames)'}
rows = []
for entry in sorted(os.listdir(work)):
    m = re.fullmatch(r'(campus|kitti00)-s([0-9a-z]+)-seed([0-9]+)', entry)
    if not m or not os.path.isfile(os.path.join(work, entry, 'report.json')):
        continue
    route, setting, seed = m.group(1), m.group(2), int(m.group(3))
    report = json.load(open(os.path.join(work, entry, 'report.json')))
    # Detection latency: per query frame with a correct verified match, the frames from the query
    # frame (its retrieval candidates arrive with it) to the first correct match's verification.
    first = {}
    with open(os.path.join(work, entry, 'loops.csv')) as f:
        for loop in csv.DictReader(f):
            if loop['correct'] == '1':
                q = int(loop['query'])
                at = int(loop['verified_at_frame'])
                first[q] = min(first.get(q, at), at)
    latencies = sorted(at - q for q, at in first.items())
    p50 = latencies[(len(latencies) - 1) // 2] if latencies else None
    row = {
        'route': route,
        'setting': setting,
        'seed': seed,
        'loop_precision': report['loop_precision'],
        'loop_recall': report['loop_recall'],
        'recall_at_precision_1': report['recall_at_precision_1'],
        'auc': report['auc'],
        'ate_corrected_m': report['ate_corrected_m'],
        'online_ate_m': report['online_ate_m'],
        'detection_latency_frames_p50': p50,
        'verifications': report['verifications'],
        'map_loops': report['map_loops'],
        'map_loop_precision': report['map_loop_precision'],
    }
    if setting == default:
        row['default'] = True
    rows.append(row)

with open('docs/demo_comparison.json', 'w') as f:
    json.dump(rows, f, indent=1)
    f.write('\n')

order = ['newest', '1', 'exhaustive', '3', '7', '8', '12', '13']
def fmt(values, digits):
    values = [v for v in values if v is not None]
    if not values:
        return '—'
    mean = statistics.mean(values)
    if len(values) == 1:
        return f'{mean:.{digits}f}'
    return f'{mean:.{digits}f} ± {statistics.pstdev(values):.{digits}f}'

lines = []
lines.append('# The strategies through the image pipeline (rendered campus)')
lines.append('')
lines.append('Produced by `toolchains/run_demo_comparison.sh` from the runs in `build/demo_comparison/`: '
             '`lcv_firmware_demo` (deterministic mode) with `firmware_demo/config/campus.yaml` and only '
             '`guided_sampling.setting` and `guided_sampling.seed` changed. Every figure is the demo\'s '
             '`report.json` except the detection latency (from `loops.csv`: per query frame with a correct '
             'verified match, frames from the query frame to the first such verification). Exhaustive '
             'verifies every admitted candidate of every frame (unbounded K, an offline reference); the '
             'others K = 5. Mean ± standard deviation over the seeds where a strategy draws at random; '
             f'the shipped default (`kDefaultSettingName`, setting {default}) is marked *. The same '
             'figures, one row per run, are in `docs/demo_comparison.json`.')
for route in ['campus', 'kitti00']:
    mine = [r for r in rows if r['route'] == route]
    if not mine:
        continue
    lines.append('')
    lines.append(f'## {route_names[route]}')
    lines.append('')
    lines.append('| strategy | seeds | loop precision | loop recall | recall@P=1 | AUC | map ATE (m) | online ATE (m) | detection latency p50 (frames) | verifications | map loops (precision) |')
    lines.append('|---|---|---|---|---|---|---|---|---|---|---|')
    for setting in order:
        sel = [r for r in mine if r['setting'] == setting]
        if not sel:
            continue
        name = names.get(setting, f'setting {setting}') + (' *' if setting == default else '')
        lines.append('| ' + ' | '.join([
            name, str(len(sel)),
            fmt([r['loop_precision'] for r in sel], 3), fmt([r['loop_recall'] for r in sel], 3),
            fmt([r['recall_at_precision_1'] for r in sel], 3), fmt([r['auc'] for r in sel], 3),
            fmt([r['ate_corrected_m'] for r in sel], 2), fmt([r['online_ate_m'] for r in sel], 2),
            fmt([r['detection_latency_frames_p50'] for r in sel], 0),
            fmt([r['verifications'] for r in sel], 0),
            fmt([r['map_loops'] for r in sel], 0) + ' (' + fmt([r['map_loop_precision'] for r in sel], 3) + ')',
        ]) + ' |')
# The tables replace what lies between the markers of docs/demo_comparison.md; the text around
# them (the reading of the figures) is kept.
begin, end = '<!-- tables: toolchains/run_demo_comparison.sh -->', '<!-- end of tables -->'
generated = begin + '\n' + '\n'.join(lines) + '\n' + end
path = 'docs/demo_comparison.md'
text = open(path).read() if os.path.exists(path) else ''
if begin in text and end in text:
    text = text[:text.index(begin)] + generated + text[text.index(end) + len(end):]
else:
    text = generated + '\n'
with open(path + '.tmp', 'w') as f:
    f.write(text)
os.replace(path + '.tmp', path)
print(f'run_demo_comparison: {len(rows)} runs -> docs/demo_comparison.md, docs/demo_comparison.json')
EOF
