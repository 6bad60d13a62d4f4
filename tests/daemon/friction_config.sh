#!/usr/bin/env bash
# estimators.friction: bad values are reported as file:line:col and refused (exit 2).
set -euo pipefail
tcestd=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
base=$src/config/examples/example_4wd.yaml
check() {  # check SED-EXPRESSION EXPECTED-MESSAGE
  sed -e "$1" -e "s|^dbc: *\\(.*\\)|dbc: $src/config/examples/\\1|" "$base" >"$work/v.yaml"
  if "$tcestd" check-config "$work/v.yaml" >"$work/out" 2>&1; then
    echo "accepted: $1"; exit 1
  fi
  grep -E "v.yaml:[0-9]+:[0-9]+: .*$2" "$work/out" >/dev/null || { cat "$work/out"; exit 1; }
}
check 's/nodes_rpm: \[0, 5, 10, 15\]/nodes_rpm: [0, 5, 5, 15]/' "strictly increasing"
check 's/nodes_rpm: \[0, 5, 10, 15\]/nodes_rpm: [3]/' "2 to 64"
check 's/forgetting: 0.999 /forgetting: 0 /' "forgetting"
check 's/outer_radius_m: 0.070/outer_radius_m: 0.050/' "inner_radius_m"
check 's/min_mu: 0.01 /min_mu: 0.6 /' "min_mu"
check 's/    fuse: true/    fuze: true/' "unknown key 'fuze'"
check 's/bias_time_constant_samples: 2000/bias_time_constant_samples: 0.5/' "at least 1"
check 's/initial_bias_sd_nm: 200/initial_bias_sd_nm: -1/' "initial_bias_sd_nm"
check 's/      min_bias_sd_nm: 5 /      min_bais_sd_nm: 5 /' "unknown key 'min_bais_sd_nm'"
sed -e "s|^dbc: *\\(.*\\)|dbc: $src/config/examples/\\1|" "$base" >"$work/v.yaml"
"$tcestd" check-config "$work/v.yaml" >/dev/null
echo "friction configuration: errors located and refused"
