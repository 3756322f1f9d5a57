"""Build hook of the solstice package: builds the native library with cargo and ships it inside
the package, in a wheel tagged for the platform (``py3-none-<platform>``: the library is loaded
with ctypes, so any CPython 3 on that platform can use it).

Why a small hook and not setuptools-rust or maturin: both are made for Python extension modules
(PyO3/cffi); libsolstice is a plain C-ABI cdylib that the package loads with ctypes, so all the
build needs is one ``cargo build`` and a copy. The hook adds no build dependency beyond
setuptools, and the same library serves C, C# and Python hosts.

Environment:
- ``SOLSTICE_CARGO`` (default ``cargo``): the cargo to run.
- ``SOLSTICE_PREBUILT_LIB``: ship this already built libsolstice instead of running cargo (for
  packagers who built it themselves; its ABI is checked when the package is imported).
- ``CARGO_TARGET_DIR`` and the other cargo variables work as usual.
"""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Distribution, setup
from setuptools.command.build_py import build_py

try:
    from setuptools.command.bdist_wheel import bdist_wheel
except ImportError:  # setuptools < 70.1
    from wheel.bdist_wheel import bdist_wheel

HERE = Path(__file__).resolve().parent
# bindings/python -> the repository root, where Cargo.toml lives.
MANIFEST = HERE.parent.parent / "Cargo.toml"


def _cargo_build() -> Path:
    """Run ``cargo build --release --lib`` and return the cdylib it produced (read from cargo's
    own JSON messages, so that CARGO_TARGET_DIR and the platform's file name are respected)."""
    if not MANIFEST.is_file():
        raise SystemExit(
            f"solstice: {MANIFEST} not found: the package builds its native library from the "
            "Solstice source tree (install from a checkout, `pip install ./bindings/python`), or set "
            "SOLSTICE_PREBUILT_LIB to a built libsolstice"
        )
    cargo = os.environ.get("SOLSTICE_CARGO", "cargo")
    cmd = [cargo, "build", "--release", "--lib", "--manifest-path", str(MANIFEST), "--message-format=json-render-diagnostics"]
    print("solstice: " + " ".join(cmd), file=sys.stderr, flush=True)
    try:
        proc = subprocess.run(cmd, stdout=subprocess.PIPE, check=False)
    except FileNotFoundError as e:
        raise SystemExit(f"solstice: cannot run '{cargo}' ({e}): install Rust (https://rustup.rs) or set SOLSTICE_CARGO") from e
    if proc.returncode != 0:
        raise SystemExit(f"solstice: cargo build failed (exit {proc.returncode}); its messages are above")
    found = None
    for line in proc.stdout.decode("utf-8", "replace").splitlines():
        try:
            msg = json.loads(line)
        except ValueError:
            continue
        target = msg.get("target", {})
        if msg.get("reason") == "compiler-artifact" and target.get("name") == "solstice" and "cdylib" in target.get("kind", []):
            for f in msg.get("filenames", []):
                if f.endswith((".so", ".dylib", ".dll")):
                    found = Path(f)
    if found is None or not found.is_file():
        raise SystemExit("solstice: cargo reported no cdylib for the solstice library")
    return found


class build_py_with_library(build_py):
    """build_py, then the native library copied into the built package."""

    def run(self):
        super().run()
        prebuilt = os.environ.get("SOLSTICE_PREBUILT_LIB")
        lib = Path(prebuilt) if prebuilt else _cargo_build()
        if not lib.is_file():
            raise SystemExit(f"solstice: SOLSTICE_PREBUILT_LIB={prebuilt} is not a file")
        dest = Path(self.build_lib) / "solstice" / lib.name
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(lib, dest)
        print(f"solstice: shipping {lib} as {dest}", file=sys.stderr, flush=True)


class platform_wheel(bdist_wheel):
    """A wheel for this platform that any Python 3 can use (the library is not an extension
    module, so the Python and ABI tags are py3 and none)."""

    def finalize_options(self):
        super().finalize_options()
        self.root_is_pure = False

    def get_tag(self):
        _, _, plat = super().get_tag()
        return "py3", "none", plat


class library_distribution(Distribution):
    """Says the package holds platform code, so that it installs into platlib."""

    def has_ext_modules(self):
        return True


setup(distclass=library_distribution, cmdclass={"build_py": build_py_with_library, "bdist_wheel": platform_wheel})
