#!/usr/bin/env bash
# Configures and builds into build/ at the repository root (warnings are errors).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/install_deps.sh"
cmake -S "$root" -B "$root/build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DIWANDER_BUILD_TESTS=ON -DIWANDER_WARNINGS_AS_ERRORS=ON
cmake --build "$root/build" --parallel "$(nproc)"
