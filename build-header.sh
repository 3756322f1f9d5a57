#!/usr/bin/env bash
# Regenerates include/solstice.h from src/ffi with the pinned cbindgen library (a dev-dependency;
# no cbindgen binary needed) and include/cbindgen.toml. tests/header.rs checks it is up to date.
set -euo pipefail
cd "$(dirname "$0")"
SOLSTICE_BLESS=1 cargo test --release --test integration header:: -- --nocapture "$@"
