# Checks for the CLI test scripts (source it after `set -euo pipefail`). Each check prints what it
# compared and exits the script with status 1 and a message when it does not hold: unlike
# `[ a = b ] && [ c ]`, whose first failing test set -e ignores (it is not the last command of
# the && list), and unlike `! cmd`, whose status set -e ignores.

fail() {
  echo "FAIL: $*" >&2
  exit 1
}

# expect_eq WHAT GOT WANT
expect_eq() {
  [ "$2" = "$3" ] || fail "$1: got '$2', expected '$3'"
  echo "ok: $1 = '$2'"
}

# expect_ne WHAT GOT UNWANTED
expect_ne() {
  [ "$2" != "$3" ] || fail "$1: got '$2', which must differ from '$3'"
  echo "ok: $1 '$2' != '$3'"
}

# expect_value WHAT GOT: not empty and not Python's None (a field missing from a JSON file)
expect_value() {
  [ -n "$2" ] && [ "$2" != None ] || fail "$1: missing (got '$2')"
}

# expect_int_ge WHAT GOT BOUND, expect_int_gt WHAT GOT BOUND
expect_int_ge() {
  [ "$2" -ge "$3" ] || fail "$1: got $2, expected >= $3"
  echo "ok: $1 = $2 >= $3"
}
expect_int_gt() {
  [ "$2" -gt "$3" ] || fail "$1: got $2, expected > $3"
  echo "ok: $1 = $2 > $3"
}

# expect_same_file WHAT A B: byte-identical files
expect_same_file() {
  cmp "$2" "$3" >&2 || fail "$1: $2 and $3 differ"
  echo "ok: $1 identical"
}
