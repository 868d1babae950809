# Sourced by the batch tests: SIGKILLs a running batch in the middle of a
# poses file (needs `fail` and the global `pid` of the caller's EXIT trap).
lines() { [[ -f $1 ]] && wc -l < "$1" || echo 0; }
# kill_midway PID POSES LOG: waits (at most 60 s) until POSES holds 2 lines,
# then kills PID with SIGKILL; fails (with LOG) when PID ended on its own first.
kill_midway() {
  local p=$1 poses=$2 log=$3
  for _ in $(seq 1200); do
    [[ $(lines "$poses") -ge 2 ]] && break
    kill -0 "$p" 2>/dev/null || break
    sleep 0.05
  done
  kill -9 "$p" 2>/dev/null || fail "the batch ended before it could be killed: $(cat "$log")"
  wait "$p" 2>/dev/null || true
  pid=
}
