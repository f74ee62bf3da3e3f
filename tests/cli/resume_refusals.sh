#!/bin/bash
# --resume refuses what it cannot continue, naming why, and leaves the run as it was (so it can be
# retried): a missing folder and a malformed progress.json (exit 2, input errors), a damaged or
# missing checkpoint (exit 1, as any run that cannot go on), options that would change the saved
# definition (exit 2). The undamaged run then resumes; a damaged specimen cache is dropped again.
# Usage: resume_refusals.sh WETBASE SCENE.json WORKDIR STOP_STEP
set -euo pipefail
source "$(dirname "$0")/lib.sh"
exe=$1 scene=$2 work=$3 stop=$4
rm -rf "$work" && mkdir -p "$work"
set +e
"$exe" lwd --scene "$scene" --cache-dir "$work/cache" --out "$work/run" --stop-at-step "$stop" \
  --json > /dev/null 2>&1
rc=$?
set -e
expect_eq "stopped run's exit status" "$rc" 130
# resumed WHAT DIR EXIT REGEX [OPTIONS...]: exit status, message, and the folder unchanged.
resumed() {
  local what=$1 dir=$2 want=$3 regex=$4
  shift 4
  local before="" out rc
  [ -d "$dir" ] && before=$(cd "$dir" && find . -type f -exec md5sum {} + | sort | md5sum)
  set +e
  out=$("$exe" lwd --resume "$dir" --cache-dir "$work/cache" --json "$@" 2>&1)
  rc=$?
  set -e
  echo "$what: exit $rc: $(echo "$out" | grep -m1 -E "$regex" || true)"
  expect_eq "$what: exit status" "$rc" "$want"
  echo "$out" | grep -qE "$regex" || fail "$what: no message matching /$regex/ in: $out"
  if [ -d "$dir" ]; then
    expect_eq "$what: the run's files unchanged" "$(cd "$dir" && find . -type f -exec md5sum {} + | sort | md5sum)" "$before"
  fi
}
copy() { rm -rf "$work/$1" && cp -r "$work/run" "$work/$1"; }
resumed "missing folder" "$work/no-such-run" 2 '"field":"\(file\)".*cannot read .*no-such-run/procedure.json'
copy bad-progress
printf '{"phases": [' > "$work/bad-progress/progress.json"
resumed "malformed progress.json" "$work/bad-progress" 2 '"field":"--resume".*parse error'
copy bad-checkpoint
ckpt=$(ls "$work/bad-checkpoint"/*.ckpt | head -n 1)
python3 -c 'import sys; p = sys.argv[1]; b = bytearray(open(p, "rb").read()); b[len(b) // 2] ^= 0x5a; open(p, "wb").write(b)' "$ckpt"
resumed "damaged checkpoint" "$work/bad-checkpoint" 1 'checksum mismatch \(corrupt file\)'
copy no-checkpoint
rm "$work/no-checkpoint"/*.ckpt
resumed "missing checkpoint" "$work/no-checkpoint" 1 'checkpoint .*: cannot open'
copy with-friction
resumed "--friction with --resume" "$work/with-friction" 2 '"field":"--resume".*drop the options that change it' --friction 0.3
# The run itself, untouched by all this, still resumes.
"$exe" lwd --resume "$work/run" --cache-dir "$work/cache" --json > "$work/resumed.json"
grep -q '"state_hash":"[0-9a-f]\{16\}"' "$work/resumed.json" || fail "the undamaged run did not resume"
# A damaged specimen cache is refused, said so, and the specimen dropped again: the same state as
# the resumed run's.
specimen=$(ls "$work/cache"/specimen-*.ckpt)
python3 -c 'import sys; p = sys.argv[1]; b = bytearray(open(p, "rb").read()); b[len(b) // 2] ^= 0x5a; open(p, "wb").write(b)' "$specimen"
"$exe" lwd --scene "$scene" --cache-dir "$work/cache" --json > "$work/redropped.json" 2> "$work/redropped.err"
grep -q 'cached specimen refused, dropping again: .*checksum mismatch' "$work/redropped.err" ||
  fail "the damaged specimen cache was not reported: $(cat "$work/redropped.err")"
grep -q '"specimen_from_cache":false' "$work/redropped.json" || fail "the damaged specimen was used"
hash() { sed -n 's/.*"state_hash":"\([0-9a-f]*\)".*/\1/p' "$1"; }
expect_value "resumed run's state_hash" "$(hash "$work/resumed.json")"
expect_eq "state_hash after dropping again vs the resumed run" "$(hash "$work/redropped.json")" "$(hash "$work/resumed.json")"
echo "refusals named, runs unchanged, the undamaged run resumed, a damaged specimen dropped again"
