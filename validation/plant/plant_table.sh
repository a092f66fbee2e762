#!/usr/bin/env bash
# validation/results/plant.md's table: every shipped design (examples/designs/*.json), and
# Kanayama's law tuned on each paper path, designed with `kinetune design`, then each
# controller's J on the paper's Euler model, on the exact arc (exact_zoh), and on the MuJoCo
# plant at realistic (mujoco) and stiff (mujoco-stiff) settings.
#   validation/plant/plant_table.sh [OUT_DIR [DESIGN.json...]]
# (default out/plant-validation, and every design above; run from anywhere)
# Prints the Markdown table rows on stdout; the designs' folders stay in OUT_DIR.
set -euo pipefail
cd "$(dirname "$0")/../.."
kt=build/kinetune
out="${1:-out/plant-validation}"
mkdir -p "$out"
shift || true

# Kanayama's law tuned on each paper path by CFA-ABC at the paper's preset, seed 1.
for path in circle lemniscate; do
  cat > "$out/paper-$path-kanayama.json" <<JSON
{"name": "paper-$path-kanayama", "case": "$PWD/examples/cases/paper-$path-kanayama.json",
 "solver": {"name": "cfa_abc", "options": {"preset": "paper"}}, "seed": 1}
JSON
done

j() {  # J from `kinetune evaluate ...`'s JSON; "diverged" when it is null
  "$kt" evaluate "$@" | python3 -c 'import json,sys; v=json.load(sys.stdin)["J"]; print("diverged" if v is None else "%.6g" % v)'
}

echo "| design | J designed (its model) | J Euler | J exact arc | J plant (realistic) | J plant (stiff) |"
echo "|---|---:|---:|---:|---:|---:|"
designs=("$@")
[ ${#designs[@]} -gt 0 ] || designs=(examples/designs/*.json "$out"/paper-*-kanayama.json)
for design in "${designs[@]}"; do
  name=$(basename "$design" .json)
  "$kt" design "$design" -o "$out/$name" --force --quiet --no-figures --no-bound > /dev/null
  c="$out/$name/controller.json"
  designed=$(python3 -c 'import json,sys; print("%.6g" % json.load(open(sys.argv[1]))["J"])' "$c")
  echo "| $name | $designed | $(j --weights "$c" --integrator euler) | $(j --weights "$c" --integrator exact_zoh)" \
       "| $(j --weights "$c" --plant mujoco) | $(j --weights "$c" --plant mujoco-stiff) |"
done
