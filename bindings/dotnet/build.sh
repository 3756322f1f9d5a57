#!/usr/bin/env bash
# Builds Solstice.Net.dll (netstandard2.0-compatible sources) with Debian's Mono C# compiler.
# Usage: bindings/dotnet/build.sh [OUT_DIR]   (default: target/dotnet/ in the repository)
# With the .NET SDK, `dotnet build bindings/dotnet/Solstice.Net` builds the same sources instead.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
out="${1:-$repo/target/dotnet}"
mkdir -p "$out"
command -v mcs >/dev/null 2>&1 || { echo "build.sh: mcs not found (apt-get install mono-mcs)" >&2; exit 1; }
# -sdk:4.5 is Mono's .NET Framework 4.x profile; the code itself uses only netstandard2.0 APIs.
mcs -nologo -target:library -unsafe -optimize+ -debug- -warnaserror+ -nowarn:1591,1573 -langversion:7 \
    -out:"$out/Solstice.Net.dll" -doc:"$out/Solstice.Net.xml" \
    "$here"/Solstice.Net/*.cs
echo "build.sh: $out/Solstice.Net.dll"
