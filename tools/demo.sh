#!/usr/bin/env bash
# One command from a fresh machine: install what is missing, build, run the demo silo.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install_deps.sh
tools/build.sh -DSILODEM_ENABLE_TESTS=OFF -DSILODEM_ENABLE_BENCHMARKS=OFF
"${BUILD_DIR:-build}/silodem" run configs/demo.toml "$@"
