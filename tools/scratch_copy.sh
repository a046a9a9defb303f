#!/usr/bin/env bash
# Clone this checkout to DEST, carry over its uncommitted edits (modified and untracked,
# not ignored, files) as one commit on top, and apply PROFILE onto the copy's params.yaml,
# so runs there leave this checkout's results untouched and record the commit they ran.
# Usage: tools/scratch_copy.sh DEST PROFILE
set -euo pipefail
src="$(cd "$(dirname "$0")/.." && pwd)"
dest="$1"
profile="$2"
if [ ! -d "$dest/.git" ]; then  # a re-used DEST (make demo again) keeps its repository
  git clone -q "$src" "$dest"
fi
(cd "$src" && git ls-files -z --cached --others --exclude-standard --deduplicate) \
  | while IFS= read -r -d '' file; do
      [ -f "$src/$file" ] && (cd "$src" && cp --parents "$file" "$dest")
    done
cd "$dest"
git add -A
if ! git diff --cached --quiet; then
  git -c user.name=scratch -c user.email=scratch@localhost commit -qm \
    "uncommitted changes of $(git -C "$src" rev-parse --short HEAD)"
fi
python stages/apply_profile.py "$profile"
