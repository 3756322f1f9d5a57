#!/usr/bin/env bash
# Builds Solstice.Net.dll with mcs, the C reference client with gcc, and the C# tests, then runs the
# tests under mono against LIBRARY (through SOLSTICE_LIB, the binding's override).
# Usage: bindings/dotnet/run_tests.sh LIBRARY   (the path of libsolstice.so)
# Prints one closing line "dotnet: N passed, M failed"; exits non-zero on any failure.
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
fail() { echo "dotnet: $1" >&2; echo "dotnet: 0 passed, 1 failed"; exit 1; }

[ $# -eq 1 ] || fail "usage: $0 LIBRARY (the path of libsolstice.so)"
lib="$(cd "$(dirname "$1")" 2>/dev/null && pwd)/$(basename "$1")"
[ -f "$lib" ] || fail "no library at $1"
for tool in mcs mono gcc; do
  command -v "$tool" >/dev/null 2>&1 || fail "$tool not found (apt-get install mono-mcs mono-runtime gcc)"
done

out="$repo/target/dotnet"
mkdir -p "$out"
"$here/build.sh" "$out" >/dev/null || fail "build.sh failed"
gcc -std=c11 -O1 -Wall -Wextra -Werror -I"$repo/include" -o "$out/sensor_case" "$here/tests/sensor_case.c" \
    -L"$(dirname "$lib")" -l:"$(basename "$lib")" -Wl,-rpath,"$(dirname "$lib")" \
  || fail "cannot build tests/sensor_case.c"
gcc -shared -fPIC -o "$out/libfake_abi.so" "$here/tests/fake_abi.c" || fail "cannot build tests/fake_abi.c"
mcs -nologo -target:exe -optimize+ -warnaserror+ -langversion:7 -r:"$out/Solstice.Net.dll" -r:System.Core.dll \
    -out:"$out/SolsticeTests.exe" "$here"/tests/*.cs || fail "cannot build the C# tests"

cli="${SOLSTICE_CLI:-$repo/target/release/solstice}"
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
# Mono loads the assembly from beside the test program; the library comes from SOLSTICE_LIB.
SOLSTICE_LIB="$lib" timeout 110 mono --debug "$out/SolsticeTests.exe" --repo "$repo" \
    --sensor-case "$out/sensor_case" --fake-abi "$out/libfake_abi.so" --cli "$cli" 2>&1 | tee "$log"
status=${PIPESTATUS[0]}
if ! grep -q '^dotnet: [0-9]* passed, [0-9]* failed$' "$log"; then
  # Crashed or timed out before the summary: count what ran, plus the crash.
  echo "dotnet: $(grep -c '^ok: ' "$log") passed, $(( $(grep -c '^FAILED: ' "$log") + 1 )) failed (mono exited $status)"
  exit 1
fi
exit "$status"
