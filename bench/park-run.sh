#!/usr/bin/env bash
# Park an unfinished `wetbase lwd|dcp --out DIR` run in the repository, so that a later session
# (which may start on a new machine without DIR) can resume it. Stop the run first (SIGINT
# writes a checkpoint), then: bench/park-run.sh DIR. It copies the definition, the progress,
# the history and the checkpoint the progress names, each gzipped, to bench/results/parked/NAME/.
# Resume: bench/park-run.sh --unpark NAME DIR, then wetbase lwd|dcp --resume DIR.
set -euo pipefail
cd "$(dirname "$0")/.."
parked=bench/results/parked
run_files=(procedure.json progress.json history.csv)
checkpoint_of() {  # checkpoint_of PROGRESS.json -> the checkpoint file it names
  python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['checkpoint_file'])" "$1"
}
if [[ ${1:-} == --unpark ]]; then
  name=${2:?usage: bench/park-run.sh --unpark NAME DIR} dir=${3:?usage: bench/park-run.sh --unpark NAME DIR}
  mkdir -p "$dir"
  for f in "${run_files[@]}"; do gunzip -c "$parked/$name/$f.gz" >"$dir/$f"; done
  ckpt=$(checkpoint_of "$dir/progress.json")
  gunzip -c "$parked/$name/$ckpt.gz" >"$dir/$ckpt"
  echo "unparked $name into $dir; continue with: wetbase lwd|dcp --resume $dir"
  exit 0
fi
dir=${1:?usage: bench/park-run.sh DIR | --unpark NAME DIR}
name=$(basename "$dir")
ckpt=$(checkpoint_of "$dir/progress.json")
mkdir -p "$parked/$name"
rm -f "$parked/$name"/*.ckpt.gz  # a checkpoint parked earlier that the progress no longer names
for f in "${run_files[@]}" "$ckpt"; do gzip -9 -c "$dir/$f" >"$parked/$name/$f.gz"; done
du -sh "$parked/$name"
