#!/usr/bin/env bash
# Produces docs/results.md and docs/results/*.svg: lcv_eval over all 13 settings of the paper plus
# newest-first and exhaustive, at K = 1, 2, 5, 10, on the built-in campus route and on KITTI 00,
# over several seeds (mean and spread). Usage:
#   toolchains/run_results.sh [SEEDS]        (default 3 seeds; builds the host preset first)
# Takes about 1.5 h on one core; every figure in docs/results.md comes from this one command.
# LCV_RESULTS_KEEP=1 keeps the runs already in build/results (a run is redone only when its report
# or its curves folder is missing, e.g. after deleting it): for a change that touches only the
# figures or the tables, with the same lcv_eval decisions (the golden tests say so).
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=${1:-3}
cmake --preset host >/dev/null
cmake --build --preset host --target lcv_eval >/dev/null
eval_bin=build/host/bin/lcv_eval
work=build/results
keep=${LCV_RESULTS_KEEP:-}
[ -n "$keep" ] || rm -rf "$work"
mkdir -p "$work" docs/results
kept() { [ -n "$keep" ] && [ -f "$1" ]; }  # report file -> reuse the run?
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
  kept "$work/$name.json" && [ -f "$work/$name/fig_t.csv" ] && return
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
        kept "$work/drift-$bias-s$setting-seed$seed.json" && { total=$((total + 1)); continue; }
        "$eval_bin" --trajectory "$kitti" --config "$work/bias-$bias.yaml" --setting "$setting" \
          --pairs-per-frame 5 --seed "$seed" --quiet --map-solves 0 \
          --report "$work/drift-$bias-s$setting-seed$seed.json" >/dev/null
        total=$((total + 1))
      done
    done
  done
  echo "run_results: drift sensitivity done ($total runs)" >&2
fi

# Sensitivity to the simulator's realism switches (docs/guided_sampling.md "Realism switches"), K = 5:
# all on (the default, the runs above), each off alone, all off, and the former simulator (all
# off and the assumed retrieval probability 0.6: tests/evaluation/former_simulator.yaml).
realism_variants=(correlated_off view_off measured_off all_off former)
realism_settings=(7 8 12 13 newest exhaustive)
realism_config() {  # variant -> yaml
  case "$1" in
    correlated_off) printf '%%YAML:1.0\nsimulator:\n  correlated_misses: 0\n' ;;
    view_off) printf '%%YAML:1.0\nsimulator:\n  view_direction: 0\n' ;;
    measured_off) printf '%%YAML:1.0\nsimulator:\n  measured_false_inliers: 0\n' ;;
    all_off) printf '%%YAML:1.0\nsimulator:\n  correlated_misses: 0\n  view_direction: 0\n  measured_false_inliers: 0\n' ;;
    # (without the file's guided_sampling lines: the sampler is the default's, as in every row)
    former) sed '/^guided_sampling:/,/^  draw_probe_limit:/d' tests/evaluation/former_simulator.yaml ;;
  esac
}
for variant in "${realism_variants[@]}"; do
  realism_config "$variant" >"$work/realism-$variant.yaml"
  for route in "${routes[@]}"; do
    for seed in $(seq 1 "$seeds"); do
      for setting in "${realism_settings[@]}"; do
        args=(--config "$work/realism-$variant.yaml" --setting "$setting" --pairs-per-frame 5
              --seed "$seed" --quiet --map-solves 0
              --report "$work/realism-$variant-$route-s$setting-seed$seed.json")
        if [ "$route" = kitti00 ]; then args+=(--trajectory "$kitti"); else args+=(--frames 6000); fi
        kept "$work/realism-$variant-$route-s$setting-seed$seed.json" || "$eval_bin" "${args[@]}" >/dev/null
        total=$((total + 1))
      done
    done
  done
done
echo "run_results: realism sensitivity done ($total runs)" >&2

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
generated=$(mktemp)
{
  echo "<!-- generated by toolchains/run_results.sh: everything from here to the end marker -->"
  echo "Produced by \`toolchains/run_results.sh $seeds\` ($(date -u +%Y-%m-%d), $total runs of"
  echo "\`build/host/bin/lcv_eval\` on the constraint-level simulator, docs/guided_sampling.md):"
  echo "every setting of the paper, newest-first and exhaustive, K = 1, 2, 5, 10, seeds 1..$seeds;"
  echo "mean ± standard deviation over the seeds. recall@P=1 is the recall at 100 % precision, AUC the"
  echo "area under the precision-recall curve (TH swept from 8). Exhaustive verifies every candidate"
  echo "(N_t = 50 per frame) whatever K. The simulator runs with its realism switches on (the"
  echo "default; docs/guided_sampling.md \"Realism switches\") and the frame-store horizon of 4000 frames."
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
    echo
    echo "At K = 5 (exhaustive: every candidate), mean over the seeds: recall and precision at TH = 8,"
    echo "recall at precision >= 0.95, verifications and their ratio to exhaustive's, detection latency"
    echo "p50 / p90 (frames), TS fallback rate (report fields: above)."
    echo
    echo "| K = 5 | recall TH=8 | precision TH=8 | recall P>=0.95 | verifications (ratio) | latency p50 / p90 | TS fallback |"
    echo "|---|---|---|---|---|---|---|"
    for setting in "${settings[@]}"; do
      f=("$work/$route-s$setting-k5-seed"*.json)
      echo "| $setting | $(mean recall_at_th8 "${f[@]}") | $(mean precision_at_th8 "${f[@]}") | $(mean recall_at_precision_095 "${f[@]}") | $(mean verifications "${f[@]}" | awk '{printf "%.0f", $1}') ($(mean verifications_ratio_to_exhaustive "${f[@]}" | awk '{printf "%.3f", $1}')) | $(mean detection_latency_frames_p50 "${f[@]}" | awk '{printf "%.0f", $1}') / $(mean detection_latency_frames_p90 "${f[@]}" | awk '{printf "%.0f", $1}') | $(mean ts_fallback_rate "${f[@]}" | awk '{printf "%.3f", $1}') |"
    done
    # Combined precision-recall plot, K = 5, seed 1.
    items=()
    for setting in "${settings[@]}"; do items+=("$setting=$work/$route-s$setting-k5-seed1/pr_curve.csv"); done
    "$eval_bin" --combine-pr "docs/results/pr_${route}_k5.svg" "${items[@]}"
    cp "$work/$route-s11-k5-seed1/trajectory.svg" "docs/results/trajectory_${route}_s11_k5.svg"
    # Fig. P(b): uniform hypothesis choice (setting 3) against BF (setting 7); setting 1 draws
    # constraints uniformly and never samples a hypothesis (its bars are all 0).
    cp "$work/$route-s3-k5-seed1/hypothesis_samples.svg" "docs/results/hypothesis_samples_${route}_uniform.svg"
    cp "$work/$route-s7-k5-seed1/hypothesis_samples.svg" "docs/results/hypothesis_samples_${route}_bf.svg"
    # Fig. P(c)/(d) per rule (uniform, NS, TS) and window, for two settings that mix the rules.
    for setting in 8 13; do
      cp "$work/$route-s$setting-k5-seed1/window_matched.svg" "docs/results/window_matched_${route}_s$setting.svg"
      cp "$work/$route-s$setting-k5-seed1/window_correct.svg" "docs/results/window_correct_${route}_s$setting.svg"
    done
    # Fig. T(a): TS-guided success by the guiding hypothesis' trajectory error, for the three
    # hypothesis rules with TS alone (settings 3, 7, 11), against setting 1's success ratio
    # (uniform sampling only); Fig. T(b): every setting's success ratio.
    "$eval_bin" --combine-fig-t "docs/results/fig_t_${route}.svg" \
      "setting 1 (uniform)=$work/$route-s1-k5-seed1/fig_t.csv" \
      "setting 3 (uniform hyp., TS)=$work/$route-s3-k5-seed1/fig_t.csv" \
      "setting 7 (BF, TS)=$work/$route-s7-k5-seed1/fig_t.csv" \
      "setting 11 (DF, TS)=$work/$route-s11-k5-seed1/fig_t.csv"
    items=()
    for setting in 1 2 3 4 5 6 7 8 9 10 11 12 13; do items+=("$setting=$work/$route-s$setting-k5-seed1/fig_t.csv"); done
    "$eval_bin" --combine-fig-tb "docs/results/fig_tb_${route}.svg" "${items[@]}"
    echo
    echo "Plots (K = 5, seed 1): [precision-recall of every setting](results/pr_${route}_k5.svg),"
    echo "[trajectory with verified loops, setting 11](results/trajectory_${route}_s11_k5.svg),"
    echo "(b) times sampled per hypothesis: [uniform choice, setting 3](results/hypothesis_samples_${route}_uniform.svg) vs"
    echo "[BF, setting 7](results/hypothesis_samples_${route}_bf.svg); per rule and window of W frames, (c) matched / verified"
    echo "and (d) matched and correct / verified: setting 8 [(c)](results/window_matched_${route}_s8.svg) [(d)](results/window_correct_${route}_s8.svg),"
    echo "setting 13 [(c)](results/window_matched_${route}_s13.svg) [(d)](results/window_correct_${route}_s13.svg);"
    echo "[Fig. T(a), TS-guided success against the hypothesis' trajectory error, settings 3, 7, 11 vs setting 1](results/fig_t_${route}.svg),"
    echo "[Fig. T(b), success ratio of every setting](results/fig_tb_${route}.svg)."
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

  echo
  echo "## Choosing the default: the worst case over routes and K"
  echo
  echo "Per setting, AUC over exhaustive's AUC (means over the seeds) on every route at K = 2, 5 and"
  echo "10, and the worst of them. The guided setting with the best worst case is marked **, the"
  echo "shipped default (\`kDefaultSettingName\`) *."
  echo
  default_setting=$(sed -n 's/.*kDefaultSettingName = "\([^"]*\)".*/\1/p' lib/guided_sampling/include/lcv/guided_sampling/*.hpp | head -1)
  head_row="| setting"; rule="|---"
  for route in "${routes[@]}"; do for k in 2 5 10; do head_row="$head_row | $route K=$k"; rule="$rule|---"; done; done
  echo "$head_row | worst |"; echo "$rule|---|"
  best_worst=""; best_worst_value=-1
  choice_settings=(1 2 3 4 5 6 7 8 9 10 11 12 13 newest)
  choice_cells=()  # per setting: " | ratio ... | worst", its row once the best is known
  for setting in "${choice_settings[@]}"; do
    row=""; worst=10
    for route in "${routes[@]}"; do
      ex=$(mean auc "$work/$route-sexhaustive-k5-seed"*.json)
      for k in 2 5 10; do
        r=$(awk -v a="$(mean auc "$work/$route-s$setting-k$k-seed"*.json)" -v b="$ex" 'BEGIN {printf "%.3f", a / b}')
        row="$row | $r"
        worst=$(awk -v a="$r" -v w="$worst" 'BEGIN {print (a < w ? a : w)}')
      done
    done
    if [ "$setting" != newest ] && awk -v a="$worst" -v b="$best_worst_value" 'BEGIN {exit !(a > b)}'; then
      best_worst=$setting; best_worst_value=$worst
    fi
    choice_cells+=("$row | $worst |")
  done
  for i in "${!choice_settings[@]}"; do
    setting=${choice_settings[$i]}
    mark=""; [ "$setting" = "$default_setting" ] && mark=" *"
    [ "$setting" = "$best_worst" ] && mark="$mark **"
    echo "| $setting$mark${choice_cells[$i]}"
  done
  echo
  echo "Best worst case: setting $best_worst ($best_worst_value of exhaustive's AUC); shipped default: $default_setting."

  echo
  echo "## Sensitivity to the simulator's realism switches (K = 5)"
  echo
  echo "recall@P=1 / AUC, mean over seeds 1..$seeds, with the switches as the column says (all on is"
  echo "the default, the tables above; \"former\" is the simulator before the switches: all off and the"
  echo "assumed retrieval probability 0.6, tests/evaluation/former_simulator.yaml)."
  for route in "${routes[@]}"; do
    echo
    echo "$route:"
    echo
    echo "| setting | all on | correlated misses off | view direction off | measured false inliers off | all off | former |"
    echo "|---|---|---|---|---|---|---|"
    for setting in "${realism_settings[@]}"; do
      row="| $setting | $(mean recall_at_precision_1 "$work/$route-s$setting-k5-seed"*.json) / $(mean auc "$work/$route-s$setting-k5-seed"*.json)"
      for variant in "${realism_variants[@]}"; do
        f=("$work/realism-$variant-$route-s$setting-seed"*.json)
        row="$row | $(mean recall_at_precision_1 "${f[@]}") / $(mean auc "${f[@]}")"
      done
      echo "$row |"
    done
  done
  echo "<!-- end of generated -->"
} >"$generated"
# The generated part replaces what lies between the markers of docs/results.md; the text around it
# (the reading of the figures, the report fields) is kept.
python3 - "$out" "$generated" <<'EOF'
import os, sys
path, generated = sys.argv[1], open(sys.argv[2]).read()
begin = '<!-- generated by toolchains/run_results.sh'
end = '<!-- end of generated -->'
text = open(path).read() if os.path.exists(path) else '# Results: guided sampling against the baselines\n\n'
if begin in text and end in text:
    text = text[:text.index(begin)] + generated.rstrip('\n') + text[text.index(end) + len(end):]
else:
    text = text.rstrip('\n') + '\n\n' + generated
open(path + '.tmp', 'w').write(text)
os.replace(path + '.tmp', path)
EOF
rm -f "$generated"
echo "run_results: wrote $out and docs/results/ ($total runs)" >&2
