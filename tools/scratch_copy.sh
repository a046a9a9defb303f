#!/usr/bin/env bash
# Copy this checkout (tracked and untracked-but-not-ignored files: what a clean clone plus
# local edits has) to DEST as a fresh git repo and apply PROFILE onto its params.yaml, so
# runs there leave this checkout's results untouched. Usage: tools/scratch_copy.sh DEST PROFILE
set -euo pipefail
src="$(cd "$(dirname "$0")/.." && pwd)"
dest="$1"
profile="$2"
mkdir -p "$dest"
(cd "$src" && git ls-files -z --cached --others --exclude-standard --deduplicate) \
  | while IFS= read -r -d '' file; do
      [ -f "$src/$file" ] && (cd "$src" && cp --parents "$file" "$dest")
    done
cd "$dest"
git init -q && git add -A && git -c user.name=scratch -c user.email=scratch@localhost commit -qm scratch
python stages/apply_profile.py "$profile"
