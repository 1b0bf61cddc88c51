#!/usr/bin/env bash
# Set up everything (packages, build) and run the main job: the default demo case,
# headless, writing its results and the Catalyst pipelines' images to results/demo.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/scripts/setup.sh" "$here/build"
"$here/build/demvof" run "$here/cases/demo.toml" --out "$here/results/demo" --images "$@"
echo "demo: results in $here/results/demo (images in images/, open fields.xdmf in ParaView)"
