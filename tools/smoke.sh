#!/usr/bin/env bash
# Run the whole DAG on the smoke profile in a throw-away copy of this checkout, so the
# thesis-profile results here stay untouched. Usage: tools/smoke.sh [DEST] [PROFILE]
set -euo pipefail
src="$(cd "$(dirname "$0")/.." && pwd)"
dest="${1:-$(mktemp -d -t advcomm-smoke-XXXX)}"
profile="${2:-profiles/smoke.yaml}"
mkdir -p "$dest"
# tracked and untracked-but-not-ignored files: what a clean clone plus local edits has
(cd "$src" && git ls-files -z --cached --others --exclude-standard --deduplicate) \
  | while IFS= read -r -d '' file; do
      [ -f "$src/$file" ] && (cd "$src" && cp --parents "$file" "$dest")
    done
cd "$dest"
git init -q && git add -A && git -c user.name=smoke -c user.email=smoke@localhost commit -qm smoke
python stages/apply_profile.py "$profile"
export MLFLOW_TRACKING_URI="sqlite:///$dest/mlflow.db"
dvc repro
echo "smoke pipeline finished in $dest"
