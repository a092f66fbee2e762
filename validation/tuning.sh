#!/usr/bin/env bash
# The tuning log's commands (validation/TUNING.md): each writes validation/results/tuning/NAME.md
# (the table and the CSV of every run) and NAME.txt (what explore printed). About 25 min on 2
# cores. Needs a build in build/ (scripts/setup).
set -u
cd "$(dirname "$0")/../build"
E=./validation/explore
run() { name=$1; shift; echo "== $name $(date +%T)"; "$E" "$@" --quiet --out ../validation/results/tuning/$name.md > ../validation/results/tuning/$name.txt 2>&1; echo "rc=$? $(date +%T)"; }
run A-crossover --problems circle,lemniscate --seeds 15 --set preset=kinetune --set max_evaluations=44000 \
  --variant "kinetune" --variant "annealed cfa.crossover_schedule=annealed"
run C-gbest --problems circle,lemniscate --seeds 15 --set preset=kinetune --set max_evaluations=44000 \
  --variant "kinetune" --variant "gbest0.5 abc.gbest_weight=0.5" --variant "gbest1.5 abc.gbest_weight=1.5"
run D-rank --problems circle,lemniscate --seeds 15 --set preset=kinetune --set max_evaluations=44000 \
  --variant "kinetune" --variant "roulette-fitness abc.onlooker_rule=roulette" --variant "roulette-rank abc.onlooker_rule=roulette abc.onlooker_weights=rank"
run B-step --problems circle,lemniscate --seeds 15 --set preset=kinetune --set max_evaluations=44000 \
  --variant "kinetune" --variant "partner-step abc.step_rule=partner" --variant "partner-step-all-handed-over abc.step_rule=partner handover=0" \
  --stage-stats
run E-share --problems circle,lemniscate --seeds 15 --set preset=kinetune --set max_evaluations=44000 \
  --variant "share0.1 cfa_share=0.1" --variant "share0.25 cfa_share=0.25" --variant "share0.5 cfa_share=0.5" --variant "share0.75 cfa_share=0.75"
run E-share-trace --problems circle,lemniscate --seeds 15 --set preset=kinetune --set max_evaluations=44000 \
  --variant "share0.25 cfa_share=0.25" --variant "share0.75 cfa_share=0.75" --trace 2000,5000,11000,22000,33000,44000
run F-alpha --problems lemniscate --seeds 60 --set solver=cfa --set preset=kinetune --set max_evaluations=11000 --set max_iterations=0 \
  --variant "alpha0.2-to-1e-4 alpha=0.2 alpha_final=1e-4" --variant "alpha0.4-to-0.01 alpha=0.4 alpha_final=0.01" --fail-above 0.01
run G-keep-best --problems sphere-10 --seeds 15 --set preset=kinetune --set max_evaluations=20000 \
  --variant "keep-best" --variant "abandon-best abc.keep_best_source=false"
run H-fill --problems circle,lemniscate --seeds 15 --set preset=kinetune --set max_evaluations=44000 \
  --variant "kinetune" --variant "fill-around-best handover_fill=around_best"
