#!/usr/bin/env bash
# io's scene headers include plain spec headers only: no solver, no protocol runner, no model
# store (docs/architecture.md, "Targets"). Lists the headers io/scene.hpp pulls in, through the
# compiler, and fails on any that is not a plain spec.
# Usage: check_plain_headers.sh CXX SOURCE_DIR EIGEN_INCLUDE_DIR
set -euo pipefail
cxx=$1
src=$2
eigen=$3
cd "$src"
deps=$(echo '#include "io/scene.hpp"' | "$cxx" -std=c++20 -I"$src" -I"$eigen" -x c++ -M - |
  tr ' \\' '\n\n' | grep -E '(engine|io)/' | sed "s|^$src/||" | sort -u)
echo "$deps"
bad=$(echo "$deps" | grep -E 'engine/solver/(solver|creep|corrosion|contact_search)\.hpp|engine/protocols/(protocol|ucs|brazilian|creep)\.hpp|engine/model/model\.hpp' || true)
if [ -n "$bad" ]; then
  echo "io/scene.hpp pulls in: $bad" >&2
  exit 1
fi
