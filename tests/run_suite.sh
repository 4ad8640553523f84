#!/usr/bin/env bash
# make test's three passes, each given the same pytest arguments ("$@"):
# 1. in the background, at the lowest CPU priority (nice 19) on both cores, the in-process
#    tests (codec, core, analyzer, replay, layers, lint: no process, port or clock of their
#    own): they take only the CPU the other passes leave idle, so they time nothing;
# 2. on both cores, a file to a worker, the files that start processes but whose assertions
#    hold on a loaded host (refusals, reachability, lockstep loops, rendered viewers: nothing
#    timed, nothing tracked in real time);
# 3. then the tests that start daemons, twins and routers in real time, one at a time, as
#    their real-time figures need.
# Pass 1 writes to its own log and temporary folder, printed once it ends. Every pass runs
# whatever the others give. A pass that selects no test (a -k that matches only in another) is
# not a failure; all selecting none is (pytest's exit 5), as is any other non-zero exit.
set -uo pipefail
PY=${PY:-.venv/bin/python}
IN_PROCESS=(tests/protocol tests/core tests/ident tests/replay tests/layers tests/lint)
TIMED_IN_PROCESS=(tests/protocol/test_stop_signals.py)    # trials bounded by a watchdog's 5 s
UNTIMED=(tests/deploy/test_netns_exposure.py tests/deploy/test_netns_hosts.py
         tests/deploy/test_tls.py tests/deploy/test_auth_acl.py tests/deploy/test_refusal_ca.py
         tests/deploy/test_shipped_router.py tests/deploy/test_adversarial.py
         tests/deploy/test_estop_stalled_daemon.py
         tests/clients/test_monitor_web.py tests/clients/test_operator_text.py
         tests/compose/test_compare_viewer.py tests/compose/test_demo.py)
ignores=() real_time=()
for f in "${UNTIMED[@]}"; do ignores+=("--ignore=$f"); done
for d in tests/*/; do                    # every other folder of tests, and the timed file
  case " ${IN_PROCESS[*]} " in *" ${d%/} "*) ;; *) real_time+=("${d%/}") ;; esac
done
real_time+=("${TIMED_IN_PROCESS[@]}")
log=$(mktemp "${TMPDIR:-/tmp}/arcdrive-in-process.XXXXXX")

# its own process group (setsid), so that an early exit ends its workers with it
setsid -w nice -n 19 "$PY" -m pytest -n 2 --basetemp=.pytest-tmp-in-process \
  --ignore="${TIMED_IN_PROCESS[0]}" "${IN_PROCESS[@]}" "$@" >"$log" 2>&1 &
background=$!
trap 'kill -- -"$background" 2>/dev/null; rm -f "$log"' EXIT
trap 'exit 143' TERM INT                 # Ctrl-C or a stop: through the EXIT trap, which ends pass 1 too

"$PY" -m pytest -n 2 --dist loadfile "${UNTIMED[@]}" "$@"; second=$?
"$PY" -m pytest --durations=15 "${ignores[@]}" "${real_time[@]}" "$@"; third=$?

wait "$background"; first=$?
echo "---- in-process tests (pass 1, in the background) ----"
cat "$log"

if [ "$first" -eq 5 ] && [ "$second" -eq 5 ] && [ "$third" -eq 5 ]; then exit 5; fi
for rc in "$first" "$second" "$third"; do
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 5 ]; then exit "$rc"; fi
done
exit 0
