# Sourced by the bench scripts: `best CMD...` prints the best wall time in ns of $runs runs
# of CMD (its output discarded).
best() {
  local b=0
  for _ in $(seq "$runs"); do
    local t0 t1
    t0=$(date +%s%N)
    "$@" >/dev/null 2>&1
    t1=$(date +%s%N)
    local d=$((t1 - t0))
    if [ $b -eq 0 ] || [ $d -lt $b ]; then b=$d; fi
  done
  echo $b
}
