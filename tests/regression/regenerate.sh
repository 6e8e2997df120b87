#!/usr/bin/env bash
# Reruns the small example scenes and rewrites tests/regression/small_scenes.json from their
# summaries. Usage: bash tests/regression/regenerate.sh [path/to/gbm]  (default build/release/apps/gbm)
set -euo pipefail
cd "$(dirname "$0")/../.."
gbm="${1:-build/release/apps/gbm}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
for scene in ucs-small brazilian-small; do
  "$gbm" run "apps/scenes/$scene.toml" --out "$work/$scene" --quiet > /dev/null
done
/usr/bin/python3 - "$work" <<'PY'
import json, sys
work = sys.argv[1]
keys = {
    "ucs-small": ["ucs_MPa", "E_GPa", "poisson", "strain_at_peak", "cracks_tensile_pre_peak",
                  "cracks_shear_pre_peak", "cracks_tensile", "cracks_shear"],
    "brazilian-small": ["bts_MPa", "closure_at_peak_mm", "cracks_tensile", "cracks_shear"],
}
path = "tests/regression/small_scenes.json"
old = json.load(open(path))
out = {"about": old["about"]}
for scene, names in keys.items():
    summary = json.load(open(f"{work}/{scene}/summary.json"))
    out[scene] = {k: summary[k] for k in names}
json.dump(out, open(path, "w"), indent=2)
open(path, "a").write("\n")
print(f"wrote {path}")
PY
