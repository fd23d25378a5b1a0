#!/usr/bin/env bash
# Produces docs/results.md and docs/results/*.svg: lcv_eval over all 13 settings of the paper plus
# newest-first and exhaustive, at K = 1, 2, 5, 10, on the built-in campus route and on KITTI 00,
# over several seeds (mean and spread). Usage:
#   toolchains/run_results.sh [SEEDS]        (default 3 seeds; builds the host preset first)
# Takes a few minutes; every figure in docs/results.md comes from this one command.
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=${1:-3}
cmake --preset host >/dev/null
cmake --build --preset host --target lcv_eval >/dev/null
eval_bin=build/host/bin/lcv_eval
work=build/results
rm -rf "$work"
mkdir -p "$work" docs/results
kitti=../shared/data/trajectories/KITTI_00_gt.txt
routes=(campus)
[ -f "$kitti" ] && routes+=(kitti00)
settings=(1 2 3 4 5 6 7 8 9 10 11 12 13 newest exhaustive)
ks=(1 2 5 10)

run() {  # route setting k seed
  local route=$1 setting=$2 k=$3 seed=$4
  local name="$route-s$setting-k$k-seed$seed"
  local args=(--setting "$setting" --pairs-per-frame "$k" --seed "$seed" --quiet --map-solves 0
              --report "$work/$name.json" --out "$work/$name")
  if [ "$route" = kitti00 ]; then args+=(--trajectory "$kitti"); else args+=(--frames 6000); fi
  "$eval_bin" "${args[@]}" >/dev/null
}

total=0
for route in "${routes[@]}"; do
  for seed in $(seq 1 "$seeds"); do
    for setting in "${settings[@]}"; do
      for k in "${ks[@]}"; do
        [ "$setting" = exhaustive ] && [ "$k" != 5 ] && continue  # exhaustive ignores K
        run "$route" "$setting" "$k" "$seed"
        total=$((total + 1))
      done
    done
    echo "run_results: $route seed $seed done ($total runs)" >&2
  done
done

value() { sed -n "s/^  \"$2\": \\([-0-9.e]*\\).*/\\1/p" "$1"; }
stat() {  # key files... -> "mean ± sd"
  local key=$1; shift
  for f in "$@"; do value "$f" "$key"; done |
    awk '{s+=$1; q+=$1*$1; n++} END {m=s/n; v=q/n-m*m; if (v<0) v=0; printf "%.3f ± %.3f", m, sqrt(v)}'
}

out=docs/results.md
{
  echo "# Results: guided sampling against the baselines"
  echo
  echo "Produced by \`toolchains/run_results.sh $seeds\` ($(date -u +%Y-%m-%d), $total runs of"
  echo "\`build/host/bin/lcv_eval\` on the constraint-level simulator, docs/guided_sampling.md):"
  echo "every setting of the paper, newest-first and exhaustive, K = 1, 2, 5, 10, seeds 1..$seeds;"
  echo "mean ± standard deviation over the seeds. recall@P=1 is the recall at 100 % precision, AUC the"
  echo "area under the precision-recall curve (TH swept from 8). Exhaustive verifies every candidate"
  echo "(N_t = 50 per frame) whatever K."
  for route in "${routes[@]}"; do
    echo
    if [ "$route" = kitti00 ]; then echo "## KITTI 00 (ground truth of ../shared/data/trajectories, 4541 frames, 3.7 km)"; else echo "## Built-in campus route (6000 frames, 1.3 km)"; fi
    for metric in recall_at_precision_1 auc; do
      echo
      echo "| $metric | K = 1 | K = 2 | K = 5 | K = 10 |"
      echo "|---|---|---|---|---|"
      for setting in "${settings[@]}"; do
        row="| $setting"
        for k in "${ks[@]}"; do
          kk=$k; [ "$setting" = exhaustive ] && kk=5
          row="$row | $(stat "$metric" "$work/$route-s$setting-k$kk-seed"*.json)"
        done
        echo "$row |"
      done
    done
    # Combined precision-recall plot, K = 5, seed 1.
    items=()
    for setting in "${settings[@]}"; do items+=("$setting=$work/$route-s$setting-k5-seed1/pr_curve.csv"); done
    "$eval_bin" --combine-pr "docs/results/pr_${route}_k5.svg" "${items[@]}"
    cp "$work/$route-s11-k5-seed1/trajectory.svg" "docs/results/trajectory_${route}_s11_k5.svg"
    cp "$work/$route-s1-k5-seed1/hypothesis_samples.svg" "docs/results/hypothesis_samples_${route}_uniform.svg"
    cp "$work/$route-s7-k5-seed1/hypothesis_samples.svg" "docs/results/hypothesis_samples_${route}_bf.svg"
    cp "$work/$route-s13-k5-seed1/window_ratios.svg" "docs/results/window_ratios_${route}_s13.svg"
    cp "$work/$route-s3-k5-seed1/fig_t.svg" "docs/results/fig_t_${route}_s3.svg"
    echo
    echo "Plots (K = 5, seed 1): [precision-recall of every setting](results/pr_${route}_k5.svg),"
    echo "[trajectory with verified loops, setting 11](results/trajectory_${route}_s11_k5.svg),"
    echo "(b) times sampled per hypothesis: [uniform](results/hypothesis_samples_${route}_uniform.svg) vs"
    echo "[BF](results/hypothesis_samples_${route}_bf.svg), (c)/(d) [ratios per window, setting 13](results/window_ratios_${route}_s13.svg),"
    echo "[Fig. T, TS vs uniform against hypothesis error](results/fig_t_${route}_s3.svg)."
  done
} >"$out"
echo "run_results: wrote $out and docs/results/ ($total runs)" >&2
