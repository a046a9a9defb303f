#!/usr/bin/env bash
# make reproduce-cpu: the whole DAG on profiles/cpu.yaml in a scratch copy (./cpu-run),
# timed; its reports/ (REPORT.md, tables, figures, animations) are then copied to
# docs/results/cpu/ with RUN.md: the commit, the machine and the measured wall time.
# Usage: tools/reproduce_cpu.sh [DEST]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
dest="${1:-$root/cpu-run}"
"$root/tools/scratch_copy.sh" "$dest" profiles/cpu.yaml
cd "$dest"
export MLFLOW_TRACKING_URI="sqlite:///$dest/mlflow.db"
export PYTHONPATH="$dest/src"  # the copy's code, not the editable install's checkout
start=$(date +%s)
dvc repro
wall=$(( $(date +%s) - start ))
out="$root/docs/results/cpu"
rm -rf "$out"
mkdir -p "$out"
cp -r reports/. "$out/"
rm -f "$out/.gitkeep"
for s in data/*/; do  # the training curves behind Figures 6.1-6.5
  s="$(basename "$s")"
  find "data/$s" -name curve.csv -printf '%P\n' | while read -r curve; do
    mkdir -p "$out/curves/$s/$(dirname "$curve")"
    cp "data/$s/$curve" "$out/curves/$s/$curve"
  done
done
cat > "$out/RUN.md" <<RUN
# How these results were made

- command: \`make reproduce-cpu\` (\`tools/reproduce_cpu.sh\`): \`dvc repro\` of the whole DAG
  on \`profiles/cpu.yaml\` merged onto \`params.yaml\`, seeds $(python -c 'import yaml; print(yaml.safe_load(open("params.yaml"))["seeds"])'),
  $(python -c 'import os, yaml; w = yaml.safe_load(open("params.yaml"))["parallel"]["workers"]; print(w or os.cpu_count())') at a time
- source commit: $(git log -1 --format='%H (%s)')
- finished: $(date -u '+%Y-%m-%d %H:%M UTC')
- machine: $(nproc) CPU cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)),
  $(free -g | awk '/^Mem:/ {print $2}') GiB memory, no GPU
- wall time: $(( wall / 60 )) min $(( wall % 60 )) s for \`dvc repro\`
  (the scratch copy and install not included)

Everything here is the pipeline's output, copied by the script, never edited by hand.
\`curves/\` holds the training curves (\`data/<scenario>/**/curve.csv\`).
RUN
echo "cpu reproduction finished in $dest (${wall} s); results in $out"
