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
mapfile -t settings < <("$eval_bin" --list-settings)  # the strategy table (strategy.hpp)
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

# Sensitivity to the odometry drift on KITTI 00 at K = 5: the heading bias of the simulator's
# odometry (the default, 0.0003 rad/m, is calibrated in docs/guided_sampling.md).
biases=(0.0001 0.0002 0.0003 0.0005 0.0008)
drift_settings=(1 7 8 newest exhaustive)
if [ -f "$kitti" ]; then
  for bias in "${biases[@]}"; do
    printf 'simulator:\n  odometry_heading_bias_per_metre: %s\n' "$bias" >"$work/bias-$bias.yaml"
    for seed in $(seq 1 "$seeds"); do
      for setting in "${drift_settings[@]}"; do
        "$eval_bin" --trajectory "$kitti" --config "$work/bias-$bias.yaml" --setting "$setting" \
          --pairs-per-frame 5 --seed "$seed" --quiet --map-solves 0 \
          --report "$work/drift-$bias-s$setting-seed$seed.json" >/dev/null
        total=$((total + 1))
      done
    done
  done
  echo "run_results: drift sensitivity done ($total runs)" >&2
fi

value() { sed -n "s/^  \"$2\": \\([-0-9.e]*\\).*/\\1/p" "$1"; }
stat() {  # key files... -> "mean ± sd"
  local key=$1; shift
  for f in "$@"; do value "$f" "$key"; done |
    awk '{s+=$1; q+=$1*$1; n++} END {m=s/n; v=q/n-m*m; if (v<0) v=0; printf "%.3f ± %.3f", m, sqrt(v)}'
}

mean() {  # key files... -> mean
  local key=$1; shift
  for f in "$@"; do value "$f" "$key"; done | awk '{s+=$1; n++} END {printf "%.4f", s/n}'
}
ratio() { awk -v a="$1" -v b="$2" 'BEGIN {printf "%.0f %%", 100 * a / b}'; }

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
    # The issue's target at K = 5: the best guided setting (by mean recall@P=1) against the rest.
    best=1; best_value=0
    for setting in 1 2 3 4 5 6 7 8 9 10 11 12 13; do
      v=$(mean recall_at_precision_1 "$work/$route-s$setting-k5-seed"*.json)
      if awk -v a="$v" -v b="$best_value" 'BEGIN {exit !(a > b)}'; then best=$setting; best_value=$v; fi
    done
    best_auc=$(mean auc "$work/$route-s$best-k5-seed"*.json)
    ex_r=$(mean recall_at_precision_1 "$work/$route-sexhaustive-k5-seed"*.json)
    ex_auc=$(mean auc "$work/$route-sexhaustive-k5-seed"*.json)
    new_r=$(mean recall_at_precision_1 "$work/$route-snewest-k5-seed"*.json)
    uni_r=$(mean recall_at_precision_1 "$work/$route-s1-k5-seed"*.json)
    echo
    echo "At K = 5 the best guided setting is $best: recall@P=1 $best_value = $(ratio "$best_value" "$ex_r") of"
    echo "exhaustive's $ex_r, AUC $best_auc = $(ratio "$best_auc" "$ex_auc") of exhaustive's $ex_auc;"
    echo "newest-first $new_r ($(ratio "$best_value" "$new_r") of it), uniform (setting 1) $uni_r."
    drift_pct=$(mean odometry_translation_error_pct "$work/$route-s1-k5-seed"*.json | awk '{printf "%.2f", $1}')
    drift_deg=$(mean odometry_rotation_error_deg_per_m "$work/$route-s1-k5-seed"*.json | awk '{printf "%.4f", $1}')
    echo "The simulated odometry drifts $drift_pct % and $drift_deg deg/m (KITTI segment metric, mean"
    echo "over the seeds; docs/guided_sampling.md, the simulator)."
  done
  if [ -f "$kitti" ]; then
    echo
    echo "## Sensitivity to the odometry drift (KITTI 00, K = 5)"
    echo
    echo "The simulator's heading bias varied (\`simulator.odometry_heading_bias_per_metre\`; the"
    echo "default 0.0003 is the row marked *); drift in the KITTI benchmark's segment metric"
    echo "(mean over the seeds). For comparison, published on KITTI: VISO2-S 2.44 % and 0.0114 deg/m."
    echo
    echo "| heading bias (rad/m) | drift % | deg/m | uniform (1) | BF TS (7) | BF NS+TS (8) | newest-first | exhaustive | best of 7, 8 / exhaustive |"
    echo "|---|---|---|---|---|---|---|---|---|"
    for bias in "${biases[@]}"; do
      f="$work/drift-$bias"
      mark=""; [ "$bias" = 0.0003 ] && mark=" *"
      r7=$(mean recall_at_precision_1 "$f-s7-seed"*.json)
      r8=$(mean recall_at_precision_1 "$f-s8-seed"*.json)
      rex=$(mean recall_at_precision_1 "$f-sexhaustive-seed"*.json)
      rbest=$(awk -v a="$r7" -v b="$r8" 'BEGIN {print (a > b ? a : b)}')
      drift_pct=$(mean odometry_translation_error_pct "$f-s1-seed"*.json | awk '{printf "%.2f", $1}')
      drift_deg=$(mean odometry_rotation_error_deg_per_m "$f-s1-seed"*.json | awk '{printf "%.4f", $1}')
      echo "| $bias$mark | $drift_pct | $drift_deg | $(stat recall_at_precision_1 "$f-s1-seed"*.json) | $(stat recall_at_precision_1 "$f-s7-seed"*.json) | $(stat recall_at_precision_1 "$f-s8-seed"*.json) | $(stat recall_at_precision_1 "$f-snewest-seed"*.json) | $(stat recall_at_precision_1 "$f-sexhaustive-seed"*.json) | $(ratio "$rbest" "$rex") |"
    done
    echo
    echo "recall@P=1, mean ± sd over seeds 1..$seeds."
  fi
} >"$out"
echo "run_results: wrote $out and docs/results/ ($total runs)" >&2
