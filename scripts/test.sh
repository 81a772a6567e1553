#!/usr/bin/env bash
# Installs what is missing, builds with warnings as errors, runs every test; then builds the
# loader tests under AddressSanitizer + UndefinedBehaviorSanitizer and runs them.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
jobs="$(nproc)"

"$root/scripts/setup.sh" "$root/build" -DPERSONA_WERROR=ON
ctest --test-dir "$root/build" --output-on-failure --parallel "$jobs" --timeout 900

echo "persona: sanitizer build (ASan + UBSan) of the tests labelled 'sanitize'"
cmake -S "$root" -B "$root/build-sanitize" -G Ninja -DCMAKE_BUILD_TYPE=Debug \
  -DPERSONA_WERROR=ON -DPERSONA_SANITIZE=ON -DPERSONA_SANITIZE_ONLY=ON
cmake --build "$root/build-sanitize" --parallel "$jobs" --target persona_sanitize_tests
ctest --test-dir "$root/build-sanitize" --output-on-failure --parallel "$jobs" -L sanitize --timeout 900
