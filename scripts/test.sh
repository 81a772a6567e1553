#!/usr/bin/env bash
# Installs what is missing, builds with warnings as errors, runs every test; then builds the
# loader tests under AddressSanitizer + UndefinedBehaviorSanitizer and the runtime's thread tests under
# ThreadSanitizer, and runs them. Ends by saying how
# many tests were skipped and why (only a missing ../shared/data may skip; a missing package fails).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
jobs="$(nproc)"

if [[ -n "${PERSONA_BLESS:-}" ]]; then
  echo "persona: PERSONA_BLESS is set; a blessing run passes by construction, so the test script refuses it" \
       "(bless with ctest as tests/engine/gpu/README.md says)" >&2
  exit 2
fi

# The skipped tests of one CTest run and the reason each gave (gtest's message after "Skipped").
skipped_tests() {
  awk '/^[0-9]+\/[0-9]+ Test: / { name = $3; reason = "" }
       /: Skipped$/ { getline reason }
       /^Skip regular expression found in output/ { print "  " name ": " reason }' \
    "$1/Testing/Temporary/LastTest.log" 2>/dev/null || true
}

status=0
"$root/scripts/setup.sh" "$root/build" -DPERSONA_WERROR=ON
ctest --test-dir "$root/build" --output-on-failure --parallel "$jobs" --timeout 900 || status=$?
skips="$(skipped_tests "$root/build")"

echo "persona: sanitizer build (ASan + UBSan) of the tests labelled 'sanitize'"
# The sanitizer builds exist for their reports, which need line tables only (-g1: a quicker build).
cmake -S "$root" -B "$root/build-sanitize" -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-g1" \
  -DPERSONA_WERROR=ON -DPERSONA_SANITIZE=ON -DPERSONA_SANITIZE_ONLY=ON
cmake --build "$root/build-sanitize" --parallel "$jobs" --target persona_sanitize_tests
ctest --test-dir "$root/build-sanitize" --output-on-failure --parallel "$jobs" -L sanitize --timeout 900 || status=$?
sanitize_skips="$(skipped_tests "$root/build-sanitize")"

echo "persona: ThreadSanitizer build of the tests labelled 'tsan' (the runtime's threads)"
cmake -S "$root" -B "$root/build-tsan" -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-g1" \
  -DPERSONA_WERROR=ON -DPERSONA_TSAN=ON -DPERSONA_SANITIZE_ONLY=ON
cmake --build "$root/build-tsan" --parallel "$jobs" --target persona_tsan_tests
# The runtime's data: the head and face model the main build generated, and the matrix M.
mkdir -p "$root/build-tsan/data"
ln -sf "$root/build/assets/reference_head.glb" "$root/build/assets/face_model.bin" \
  "$root/assets/phoneme_map/phone_to_units.json" "$root/build-tsan/data/"
PERSONA_DATA_DIR="$root/build-tsan/data" \
  TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$root/tests/runtime/tsan.supp" \
  ctest --test-dir "$root/build-tsan" --output-on-failure --parallel "$jobs" -L tsan --timeout 900 || status=$?
tsan_skips="$(skipped_tests "$root/build-tsan")"

count() { if [[ -z "$1" ]]; then echo 0; else printf '%s\n' "$1" | wc -l; fi; }
echo "persona: $(count "$skips") tests skipped${skips:+:}"
[[ -z "$skips" ]] || printf '%s\n' "$skips"
echo "persona: $(count "$sanitize_skips") sanitizer tests skipped${sanitize_skips:+:}"
[[ -z "$sanitize_skips" ]] || printf '%s\n' "$sanitize_skips"
echo "persona: $(count "$tsan_skips") ThreadSanitizer tests skipped${tsan_skips:+:}"
[[ -z "$tsan_skips" ]] || printf '%s\n' "$tsan_skips"
exit "$status"
