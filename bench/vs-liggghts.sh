#!/usr/bin/env bash
# wetbase against LIGGGHTS 3.8 (Debian package) on the identical settled dense bed.
# wetbase settles (or loads from its cache) the bed, exports positions, radii and velocities,
# and bench/liggghts/make_input.py writes the same scene for LIGGGHTS. Then both codes run
# alternately (wetbase, LIGGGHTS, wetbase, ...) PAIRS times at 1 and 2 threads / MPI ranks,
# each timing STEPS steps after 200 warm-up steps. Writes bench/results/vs-liggghts.csv and
# prints each code's median particle-steps/s and the ratio.
# Usage: bench/vs-liggghts.sh [PAIRS=3] [STEPS=5000]
#   env PARTICLES=14662, CACHE=DIR, SCENE=dense-bed|dilute-fall, OUT=CSV
#   INTERLEAVE=1: instead of alternating whole runs, PAIRS rounds in which both codes take turns
#   on the same core(s) every 50 ms, each timed per CPU second (bench/liggghts/interleaved.py;
#   writes bench/results/vs-liggghts-interleaved.csv).
#   Both codes run with glibc's huge-page tunables, the ones wetbase starts itself with
#   (service/main.cpp; docs/decisions.md#huge-pages), so that neither has a page size the
#   other lacks;
#   a GLIBC_TUNABLES already set is used for both as it is.
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/common.sh
export GLIBC_TUNABLES=${GLIBC_TUNABLES:-glibc.malloc.hugetlb=1:glibc.malloc.mmap_threshold=33554432}
pairs=${1:-3}
steps=${2:-5000}
particles=${PARTICLES:-14662}
scene=${SCENE:-dense-bed}
warmup=200
exe=${WETBASE_EXE:-build/service/wetbase}
cache_args=()
[[ -n "${CACHE:-}" ]] && cache_args=(--cache-dir "$CACHE")
out=${OUT:-bench/results/vs-liggghts$([[ $scene == dense-bed ]] || echo "-$scene").csv}

if ! command -v liggghts >/dev/null || ! command -v mpirun >/dev/null; then
  echo "installing liggghts and openmpi-bin from Debian" >&2
  sudo_cmd=""
  [[ $(id -u) -ne 0 ]] && sudo_cmd="sudo"
  $sudo_cmd apt-get install -y --no-install-recommends liggghts openmpi-bin >&2
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$exe" bench --scene "$scene" --particles "$particles" --steps 10 "${cache_args[@]}" \
  --export-bed "$work/bed.csv" >/dev/null
python3 bench/liggghts/make_input.py "$work/bed.csv" "$work" "$warmup" "$steps"

if [[ "${INTERLEAVE:-0}" == 1 ]]; then
  out=${OUT:-bench/results/vs-liggghts-interleaved$([[ $scene == dense-bed ]] || echo "-$scene").csv}
  {
    echo "# machine: $(machine_description)"
    echo "# command: INTERLEAVE=1 bench/vs-liggghts.sh $pairs $steps (SCENE=$scene PARTICLES=$particles GLIBC_TUNABLES=$GLIBC_TUNABLES; $(git rev-parse --short HEAD 2>/dev/null || echo unknown)); $(cd "$work" && liggghts -h -log none 2>/dev/null | head -1)"
  } >"$out"
  for t in 1 2; do
    python3 bench/liggghts/interleaved.py "$work/bed.csv" "$exe" "$steps" "$t" "$pairs" \
      --bench-args "--scene $scene --particles $particles ${cache_args[*]}" | tee "$work/rows.$t" >&2
    grep -v '^#' "$work/rows.$t" | { [[ $t == 1 ]] && cat || tail -n +2; } >>"$out"
    grep '^#' "$work/rows.$t"
  done
  echo "written $out"
  exit 0
fi

run_liggghts() {  # run_liggghts RANKS -> particle-steps/s of the timed run
  local ranks=$1 log
  log="$work/log.$ranks"
  (cd "$work" && if [[ $ranks -eq 1 ]]; then liggghts -in in.bench -log none; else
    mpirun --allow-run-as-root --oversubscribe -np "$ranks" liggghts -in in.bench -log none
  fi) >"$log" 2>&1 || { tail -20 "$log" >&2; return 1; }
  grep 'Loop time of' "$log" | tail -1 |
    awk '{for (i = 1; i <= NF; ++i) { if ($i == "of") t = $(i + 1); if ($i == "steps") s = $(i - 1); if ($i == "atoms,") n = $(i - 1) }
          printf "%.6g %.6g\n", t, n * s / t}'
}

{
  echo "# machine: $(machine_description)"
  echo "# command: bench/vs-liggghts.sh $pairs $steps (SCENE=$scene PARTICLES=$particles GLIBC_TUNABLES=$GLIBC_TUNABLES; $(git rev-parse --short HEAD 2>/dev/null || echo unknown)); $(cd "$work" && liggghts -h -log none 2>/dev/null | head -1)"
  echo "pair,code,threads,particles,steps,wall_s,particle_steps_per_s"
} >"$out"
for p in $(seq 1 "$pairs"); do
  for t in 1 2; do
    j=$("$exe" bench --scene "$scene" --particles "$particles" --steps "$steps" --threads "$t" \
      "${cache_args[@]}" --json 2>/dev/null)
    w=$(echo "$j" | json_number wall_s)
    r=$(echo "$j" | json_number particle_steps_per_s)
    echo "$p,wetbase,$t,$particles,$steps,$w,$r" >>"$out"
    read -r lw lr < <(run_liggghts "$t")
    echo "$p,liggghts,$t,$particles,$steps,$lw,$lr" >>"$out"
    echo "pair $p, $t thread(s): wetbase $r, LIGGGHTS $lr particle-steps/s" >&2
  done
done
for t in 1 2; do
  wm=$(awk -F, -v t="$t" '!/^#/ && $2 == "wetbase" && $3 == t {print $7}' "$out" | median)
  lm=$(awk -F, -v t="$t" '!/^#/ && $2 == "liggghts" && $3 == t {print $7}' "$out" | median)
  printf "threads/ranks %d: wetbase median %.4g, LIGGGHTS median %.4g particle-steps/s, ratio %.2f\n" \
    "$t" "$wm" "$lm" "$(awk -v a="$wm" -v b="$lm" 'BEGIN {print a / b}')"
done
w1=$(awk -F, '!/^#/ && $2 == "wetbase" && $3 == 1 {print $7}' "$out" | median)
w2=$(awk -F, '!/^#/ && $2 == "wetbase" && $3 == 2 {print $7}' "$out" | median)
printf "wetbase 2 threads / 1 thread: %.2f\n" "$(awk -v a="$w2" -v b="$w1" 'BEGIN {print a / b}')"
echo "written $out"
