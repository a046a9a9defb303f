#!/usr/bin/env bash
# make reproduce-cpu: the whole DAG on profiles/cpu.yaml in a scratch copy (./cpu-run),
# timed; its reports/ (REPORT.md, tables, figures, animations) are then copied to
# docs/results/cpu/ with RUN.md: the commit, the machine and the measured wall time.
#
# A run that was killed (a machine shut down, a session that ended) goes on where it
# stopped: DVC skips finished stages, a stage skips finished seeds and training resumes
# from its last checkpoint, but only for the code that wrote them. --resume (make
# reproduce-cpu RESUME=1) goes on with the copy's own code instead of copying this
# checkout into it again. The wall time is summed over every sitting of `dvc repro` on
# the copy's current commit: each sitting records its start and, every 30 s, the time it
# was last seen alive (.dvc/tmp/reproduce-wall/), so a sitting that was killed counts up
# to its last heartbeat; the time between sittings does not count. Sittings of earlier
# code in the same copy (a run started again with new code: DVC keeps the stages the new
# code leaves unchanged) are summed apart and named in RUN.md.
# --status (make reproduce-cpu-status) says how far a run has got, without running it.
# Usage: tools/reproduce_cpu.sh [--resume | --status] [DEST]  (REPRODUCE_CPU_OUT: where results go)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
mode=run
case "${1:-}" in
  --resume | --status) mode="${1#--}"; shift ;;
esac
dest="${1:-$root/cpu-run}"
sittings=".dvc/tmp/reproduce-wall"
# "<seconds> <count> <last start> <last heartbeat>" of the sittings on commit $1, then
# "<seconds> <count> <short commits>" of those on other commits (earlier code in the same
# copy, whose finished stages DVC keeps where this code left them alone)
sittings_on() {
  local files=("$sittings"/*[0-9])
  [ -e "${files[0]}" ] || { echo 0 0 0 0 0 0 -; return; }
  awk -v c="$1" '$1 == c { s += $3 - $2; n++; if ($2 > start) { start = $2; seen = $3 } }
    $1 != c { es += $3 - $2; en++; if (!named[$1]++) l = l (l ? ", " : "") substr($1, 1, 7) }
    END { print s + 0, n + 0, start + 0, seen + 0, es + 0, en + 0, (l ? l : "-") }' "${files[@]}"
}
if [ "$mode" != run ] && [ ! -d "$dest/.git" ]; then
  echo "reproduce-cpu --$mode: $dest holds no run$([ "$mode" = resume ] && echo " to resume")" >&2
  exit 2
fi
if [ "$mode" = status ]; then
  cd "$dest"
  read -r wall count start seen _ < <(sittings_on "$(git rev-parse HEAD)")
  if [ "$count" -eq 0 ]; then
    echo "$dest: commit $(git log -1 --format='%h'): no sitting yet"
    exit 0
  fi
  state=stopped
  [ $(( $(date +%s) - seen )) -le 60 ] && state=running
  echo "$dest: commit $(git log -1 --format='%h (%s)')"
  echo "$count sitting(s) so far, $(( wall / 3600 )) h $(( wall % 3600 / 60 )) min of dvc repro; $state (last seen $(date -u -d "@$seen" '+%Y-%m-%d %H:%M UTC'))"
  echo "training curves written since the last sitting began (last iteration of the schedule's):"
  # data/<scenario>/<coop | adv/<type> | adv/adaptive_<defence> | ensemble>/...: its count, the scenario's own if any
  find data -name curve.csv -newermt "@$start" | sort | python -c 'import sys, yaml
params = yaml.safe_load(open("params.yaml"))
for curve in sys.stdin.read().split():
    parts = curve.split("/")
    count = {"coop": "cooperative", "ensemble": "ensemble"}.get(parts[2], "adversary")
    count = "omniscient" if parts[2:4] == ["adv", "omniscient"] else count
    count = "adaptive" if parts[2] == "adv" and parts[3].startswith("adaptive_") else count
    own = params.get("scenarios", {}).get(parts[1], {}).get("schedule", {})
    key = f"{count}_iterations"
    of = own.get(key) or params.get("schedule", {}).get(key, "?")  # null: the schedule count
    last = open(curve).read().split()[-1].split(",")[0]
    print(f"  {curve}: {last} of {of}")'
  exit 0
fi
if [ "$mode" = run ]; then
  "$root/tools/scratch_copy.sh" "$dest" profiles/cpu.yaml
fi
cd "$dest"
export MLFLOW_TRACKING_URI="sqlite:///$dest/mlflow.db"
export PYTHONPATH="$dest/src"  # the copy's code, not the editable install's checkout
commit="$(git rev-parse HEAD)"
mkdir -p "$sittings"
start=$(date +%s)
sitting="$sittings/$start"
heartbeat() { echo "$commit $start $(date +%s)" > "$sitting.tmp" && mv "$sitting.tmp" "$sitting"; }
heartbeat
(while sleep 30; do heartbeat; done) > /dev/null 2>&1 &
beating=$!
trap 'kill "$beating" 2>/dev/null || true' EXIT
dvc repro
kill "$beating"
heartbeat
read -r wall count _ _ earlier_wall earlier_count earlier_commits < <(sittings_on "$commit")
earlier=""
if [ "$earlier_count" -gt 0 ]; then
  earlier="- before this code, in the same copy: $(( earlier_wall / 60 )) min $(( earlier_wall % 60 )) s of \`dvc repro\`
  in $earlier_count sitting(s) on commit(s) $earlier_commits; DVC kept their stages that this
  commit's code and params left unchanged, so the run cost more than the wall time above,
  and at most the two together
"
fi
out="${REPRODUCE_CPU_OUT:-$root/docs/results/cpu}"  # tests send it elsewhere
rm -rf "$out"
mkdir -p "$out"
cp -r reports/. "$out/"
rm -f "$out/.gitkeep"
find "$out" -name '*.done' -delete  # the per-seed stamps of stages that write to reports/
for s in data/*/; do  # the training curves behind Figures 6.1-6.5
  s="$(basename "$s")"
  find "data/$s" -name curve.csv -printf '%P\n' | while read -r curve; do
    mkdir -p "$out/curves/$s/$(dirname "$curve")"
    cp "data/$s/$curve" "$out/curves/$s/$curve"
  done
done
git diff HEAD -- . ':(exclude)dvc.lock' > "$out/copy.diff"
cat > "$out/RUN.md" <<RUN
# How these results were made

- command: \`make reproduce-cpu\` (\`tools/reproduce_cpu.sh\`): \`dvc repro\` of the whole DAG
  on \`profiles/cpu.yaml\` merged onto \`params.yaml\`, seeds $(python -c 'import yaml; print(yaml.safe_load(open("params.yaml"))["seeds"])'),
  $(python -c 'import os, yaml; w = yaml.safe_load(open("params.yaml"))["parallel"]["workers"]; print(w or os.cpu_count())') at a time
- source commit: $(git log -1 --format='%H (%s)')
- changed in the copy since that commit: $(git status --porcelain --untracked-files=no | awk '$2 != "dvc.lock" { printf "%s`%s`", n++ ? ", " : "", $2 } END { if (!n) printf "nothing" }')
  (\`copy.diff\`: the profile merged onto \`params.yaml\`, and any edit made during the run)
- finished: $(date -u '+%Y-%m-%d %H:%M UTC')
- machine: $(nproc) CPU cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)),
  $(free -g | awk '/^Mem:/ {print $2}') GiB memory, no GPU
- wall time: $(( wall / 60 )) min $(( wall % 60 )) s for \`dvc repro\` in $count sitting(s)
  (a run that is killed goes on where it stopped; the time between sittings, the scratch
  copy and the install are not included)
${earlier}
Everything here is the pipeline's output, copied by the script, never edited by hand.
\`curves/\` holds the training curves (\`data/<scenario>/**/curve.csv\`).
RUN
if [ -z "${REPRODUCE_CPU_OUT:-}" ]; then  # the committed results: the README quotes them
  PYTHONPATH="$root/src" python "$root/tools/readme_results.py" --results "$out" --readme "$root/README.md" ||
    echo "reproduce-cpu: the README's summary was not updated; run python tools/readme_results.py" >&2
fi
echo "cpu reproduction finished in $dest (${wall} s in $count sitting(s)); results in $out"
