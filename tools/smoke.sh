#!/usr/bin/env bash
# Run the whole DAG on the smoke profile in a throw-away copy of this checkout, so the
# thesis-profile results here stay untouched. Usage: tools/smoke.sh [DEST] [PROFILE]
set -euo pipefail
dest="${1:-$(mktemp -d -t advcomm-smoke-XXXX)}"
"$(dirname "$0")/scratch_copy.sh" "$dest" "${2:-profiles/smoke.yaml}"
cd "$dest"
export MLFLOW_TRACKING_URI="sqlite:///$dest/mlflow.db"
export PYTHONPATH="$dest/src"  # the copy's code, not the editable install's checkout
dvc repro
echo "smoke pipeline finished in $dest"
