#!/usr/bin/env bash
# Runs Solstice's whole test suite on a fresh machine: installs what the tests need, then runs them.
# Usage: ./test.sh
set -euo pipefail
cd "$(dirname "$0")"

# System packages: a C compiler for the C ABI test (present on the Rust image, installed if not).
if ! command -v gcc >/dev/null 2>&1; then
  apt-get update && apt-get install -y --no-install-recommends gcc libc6-dev
fi

# The hosts the wrappers are tested in (Debian's Blender 3.4 and FreeCAD 0.20, Xvfb for their GUIs;
# both embed the system Python 3.11, which also installs the wheel in bindings/python/install_test.sh;
# mono for the .NET binding that Rhino and Grasshopper plug-ins use).
need=()
command -v blender >/dev/null 2>&1 || need+=(blender)
command -v freecadcmd >/dev/null 2>&1 || need+=(freecad)
command -v xvfb-run >/dev/null 2>&1 || need+=(xvfb xauth)
command -v mcs >/dev/null 2>&1 || need+=(mono-mcs)
command -v mono >/dev/null 2>&1 || need+=(mono-runtime)
[ -x /usr/bin/python3 ] && /usr/bin/python3 -m pip --version >/dev/null 2>&1 || need+=(python3-pip)
# lavapipe (Mesa's Vulkan on the CPU): the GPU engine's tests (tests/gpu.rs) run on it.
[ -e /usr/share/vulkan/icd.d/lvp_icd.x86_64.json ] || ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1 \
  || need+=(mesa-vulkan-drivers)
if [ ${#need[@]} -gt 0 ]; then
  apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${need[@]}"
fi

# RADIANCE 6.0a (pyradiance 1.3.1) for the tests that read Solstice's pictures with RADIANCE's own
# tools (tests/radiance_interop.rs). Once installed, those tests must pass, not skip.
if [ ! -x .venv/lib/python3.11/site-packages/pyradiance/bin/getinfo ]; then
  { python3 -m venv .venv && .venv/bin/pip install --quiet pyradiance==1.3.1; } \
    || echo "test.sh: warning: could not install pyradiance; RADIANCE interop tests will skip"
fi
# honeybee-radiance for the check that tests/data/honeybee/model is what Honeybee writes
# (tests/honeybee.rs; the other Honeybee folder tests read the committed folder).
if [ -x .venv/bin/python ] && ! .venv/bin/python -c 'import honeybee_radiance' 2>/dev/null; then
  .venv/bin/pip install --quiet honeybee-radiance==1.66.299 \
    || echo "test.sh: warning: could not install honeybee-radiance; the Honeybee translation check will skip"
fi
if [ -x .venv/bin/python ] && .venv/bin/python -c 'import honeybee_radiance' 2>/dev/null; then
  export SOLSTICE_HONEYBEE_PYTHON="$PWD/.venv/bin/python" SOLSTICE_REQUIRE_HONEYBEE=1
fi
RAD=$(ls -d .venv/lib/python3*/site-packages/pyradiance 2>/dev/null | head -1 || true)
if [ -n "$RAD" ] && [ -x "$RAD/bin/getinfo" ]; then
  export SOLSTICE_RADIANCE="$PWD/$RAD" SOLSTICE_REQUIRE_RADIANCE=1
fi
# With lavapipe installed, the GPU tests must run, not skip.
if ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1; then
  export SOLSTICE_REQUIRE_GPU=1
fi

# Code health, checked first and reported at the end: the tree formatted with rustfmt.toml.
health_failed=0
if ! cargo fmt --check >/dev/null; then
  echo "test.sh: cargo fmt --check failed: the tree is not formatted (run cargo fmt)"
  health_failed=1
fi

# Rust tests: unit tests, integration tests (stored RADIANCE references, analytic cases, the C ABI
# header check and a C client compiled with gcc against the built library).
log=$(mktemp)
trap 'rm -f "$log"' EXIT
cargo test --release -- --test-threads=2 2>&1 | tee "$log"
# Python binding (ctypes) tests against the library that cargo test just built (installs pytest and
# numpy into .venv). It lies in deps/: the test build unifies the dev-dependencies' features, so it
# is not the same unit as `cargo build --release --lib`, and building that too cost minutes.
bindings/python/run_tests.sh target/release/deps/libsolstice.so 2>&1 | tee -a "$log"
# The package as users install it (a fresh venv, `pip install ./bindings/python` building the
# library with cargo, a platform wheel), then installed by the hosts' own Python into a site folder
# that the Blender and FreeCAD tests import it from.
site="$PWD/target/host-site"
# Each host runs even when another failed; the script fails at the end.
hosts_failed=0
bindings/python/install_test.sh "$site" 2>&1 | tee -a "$log" || hosts_failed=1
export SOLSTICE_CLI="$PWD/target/release/solstice"
for host in blender freecad rhino; do
  "bindings/$host/run_tests.sh" "$site" 2>&1 | tee -a "$log" || hosts_failed=1
done
bindings/dotnet/run_tests.sh "$site/solstice/libsolstice.so" 2>&1 | tee -a "$log" || hosts_failed=1
# One closing line over all test binaries (the last binary cargo runs is the empty doc-test one).
awk '/^test result:/ || /^[0-9]+ (passed|failed)/ || /^[a-z-]+: [0-9]+ passed/ { for (i = 1; i <= NF; i++) { if ($(i+1) ~ /^passed/) p += $i; if ($(i+1) ~ /^failed/) f += $i } }
     END { printf "test.sh: %d passed, %d failed\n", p, f }' "$log"
# Clippy's lints as errors, on every target (after the tests, so a lint never hides a failure).
cargo clippy --release --all-targets -- -D warnings || health_failed=1
[ "$health_failed" = 0 ] || echo "test.sh: code health checks failed (cargo fmt --check / clippy -D warnings)"
[ "$hosts_failed" = 0 ] && [ "$health_failed" = 0 ]
