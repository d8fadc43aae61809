#!/usr/bin/env bash
# The demo of README.md: builds, then runs the core in closed loop (a user pushing the walker
# into a wall and into a corner while turning) and prints every step and a summary.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/build.sh"
"$root/build/cbmpc_demo_closed_loop" "$@"
