#!/usr/bin/env bash
# The main job on the bundled default: installs what is missing, builds, runs `persona demo`.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh" "$root/build"
exec "$root/build/samples/cli/persona" demo "$@"
