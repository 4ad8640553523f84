#!/usr/bin/env bash
# make test's two passes, each given the same pytest arguments ("$@"):
# 1. on both cores with pytest-xdist, a file to a worker: the in-process tests (codec, core,
#    analyzer, replay, layers, lint: no process, port or clock of their own), and the files
#    that start processes but whose assertions hold on a loaded host (refusals, reachability,
#    a lockstep loop, a rendered viewer: nothing timed, nothing tracked in real time);
# 2. the tests that start daemons, twins and routers in real time, one at a time, as their
#    real-time figures need.
# Both passes run whatever the first gives. A pass that selects no test (a -k that matches only
# in the other) is not a failure; both selecting none is (pytest's exit 5), as is any other
# non-zero exit of either.
set -uo pipefail
PY=${PY:-.venv/bin/python}
PARALLEL=(tests/protocol tests/core tests/ident tests/replay tests/layers tests/lint
            tests/deploy/test_netns_exposure.py tests/deploy/test_netns_hosts.py
            tests/deploy/test_tls.py tests/deploy/test_auth_acl.py tests/deploy/test_refusal_ca.py
            tests/deploy/test_shipped_router.py tests/deploy/test_adversarial.py
            tests/clients/test_monitor_web.py tests/clients/test_operator_text.py
            tests/compose/test_compare_viewer.py)
ignores=()
for d in "${PARALLEL[@]}"; do ignores+=("--ignore=$d"); done

"$PY" -m pytest -n 2 --dist loadfile "${PARALLEL[@]}" "$@"; first=$?
"$PY" -m pytest --durations=15 "${ignores[@]}" "$@"; second=$?   # the slowest named: the suite's time

if [ "$first" -eq 5 ] && [ "$second" -eq 5 ]; then exit 5; fi
for rc in "$first" "$second"; do
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 5 ]; then exit "$rc"; fi
done
exit 0
