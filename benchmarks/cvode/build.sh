#!/usr/bin/env bash
# Builds the CVODE reference harness to benchmarks/cvode/build/harness and prints its path.
# Installs Debian's SUNDIALS (6.x, SUNContext API) when missing; quiet when up to date.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
src="$here/harness.c"
bin="$here/build/harness"

if [[ -x "$bin" && "$bin" -nt "$src" && "$bin" -nt "${BASH_SOURCE[0]}" ]]; then
    echo "$bin"
    exit 0
fi

if [[ ! -f /usr/include/cvode/cvode.h ]]; then
    echo "build.sh: installing libsundials-dev" >&2
    export DEBIAN_FRONTEND=noninteractive
    { apt-get update -qq && apt-get install -y -qq libsundials-dev; } >&2
fi

# Debian 12 (SUNDIALS 6.4.1) names; its libsundials_cvode also carries SUNContext and the
# serial vector, so the others are dropped by --as-needed but kept for other layouts.
libs=(-lsundials_cvode -lsundials_nvecserial -lsundials_sunmatrixdense -lsundials_sunlinsoldense -lm)

mkdir -p "$here/build"
cflags=(-O3 -std=c11 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -Wall -Wextra)
# -march=native is not accepted by every compiler/CPU pairing; retry without it.
if ! gcc "${cflags[@]}" -march=native -o "$bin" "$src" "${libs[@]}" 2>/dev/null; then
    gcc "${cflags[@]}" -o "$bin" "$src" "${libs[@]}"
fi
echo "$bin"
