#!/usr/bin/env bash
# Acceptance test of the package's installation (issue 14, part 1), and the host site for the
# Blender and FreeCAD tests.
# Usage: bindings/python/install_test.sh SITE_DIR
#  1. a fresh venv outside the checkout (under a folder with a space and an umlaut):
#     `pip install ./bindings/python` builds libsolstice with cargo and ships it; `import solstice`
#     then works from another folder with no SOLSTICE_LIB, and loads the library from the venv;
#  2. `pip wheel` makes a platform wheel (py3-none-<platform>, not py3-none-any);
#  3. the hosts' Python (Debian's /usr/bin/python3, which Blender and FreeCAD embed) installs that
#     wheel with its own `python -m pip install --target SITE_DIR`, and imports it from there.
# Prints `python-package: N passed, M failed`; exits non-zero on a failure.
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
site="${1:?usage: install_test.sh SITE_DIR}"
case "$site" in /*) ;; *) site="$PWD/$site" ;; esac
host_python="${SOLSTICE_HOST_PYTHON:-/usr/bin/python3}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/Prüf raum" "$work/elsewhere"
passed=0 failed=0
check() {  # check NAME COMMAND...: run it, count it
  local name="$1"; shift
  if "$@"; then passed=$((passed + 1)); echo "ok: $name"; else failed=$((failed + 1)); echo "FAILED: $name"; fi
}

# 1. venv install from the checkout, import from elsewhere with a clean environment.
venv="$work/Prüf raum/venv"
install_into_venv() {
  python3 -m venv "$venv" && "$venv/bin/pip" install --quiet "$here"
}
check "pip install ./bindings/python into a fresh venv" install_into_venv
import_from_elsewhere() {
  local out
  out=$(cd "$work/elsewhere" && env -u SOLSTICE_LIB -u PYTHONPATH "$venv/bin/python" -c \
    'import solstice; s = solstice.Scene(); print(solstice.library_path()); print(solstice.version(), solstice.abi_version())') || return 1
  echo "$out"
  # The library must be the venv's own copy, not the checkout's target/.
  case "$(echo "$out" | head -1)" in "$venv"/*/solstice/libsolstice.*) return 0 ;; *) echo "loaded from outside the venv" >&2; return 1 ;; esac
}
check "import solstice; solstice.Scene() from another folder, no SOLSTICE_LIB" import_from_elsewhere

# 2. A platform wheel.
make_wheel() {
  "$venv/bin/pip" wheel --quiet --no-deps -w "$work/wheels" "$here" || return 1
  local w
  w=$(ls "$work/wheels"/solstice-*.whl) || return 1
  echo "$(basename "$w")"
  case "$(basename "$w")" in *-py3-none-any.whl) echo "wheel is not platform-tagged" >&2; return 1 ;; *-py3-none-*.whl) ;; *) return 1 ;; esac
  # Listed first, then searched: `grep -q` ending a pipe early would break the lister's pipe.
  local listing
  listing=$("$venv/bin/python" -m zipfile -l "$w") || return 1
  grep -q 'solstice/libsolstice\.' <<<"$listing" || { echo "wheel has no library" >&2; return 1; }
}
check "pip wheel gives a py3-none-<platform> wheel with the library" make_wheel

# 3. The hosts' own Python installs it with pip.
host_install() {
  [ -x "$host_python" ] || { echo "$host_python not found" >&2; return 1; }
  rm -rf "$site" && mkdir -p "$site" || return 1
  "$host_python" -m pip install --quiet --no-deps --no-index --target "$site" "$work"/wheels/solstice-*.whl || return 1
  (cd "$work/elsewhere" && env -u SOLSTICE_LIB PYTHONPATH="$site" "$host_python" -c \
    'import solstice, sys; solstice.Scene(); assert solstice.library_path().startswith(sys.argv[1]), solstice.library_path(); print(solstice.library_path())' "$site")
}
check "the hosts' python -m pip install --target SITE, then import" host_install

echo "python-package: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
