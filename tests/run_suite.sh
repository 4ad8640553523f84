#!/usr/bin/env bash
# make test's two passes, each given the same pytest arguments ("$@"):
# 1. the in-process tests (codec, core, analyzer, replay, layers, lint: no process, port or
#    clock of their own) on both cores with pytest-xdist;
# 2. the tests that start daemons, twins, routers and viewers, one at a time, as their
#    real-time figures need.
# Both passes run whatever the first gives. A pass that selects no test (a -k that matches only
# in the other) is not a failure; both selecting none is (pytest's exit 5), as is any other
# non-zero exit of either.
set -uo pipefail
PY=${PY:-.venv/bin/python}
IN_PROCESS=(tests/protocol tests/core tests/ident tests/replay tests/layers tests/lint)
ignores=()
for d in "${IN_PROCESS[@]}"; do ignores+=("--ignore=$d"); done

"$PY" -m pytest -n 2 "${IN_PROCESS[@]}" "$@"; first=$?
"$PY" -m pytest --durations=15 "${ignores[@]}" "$@"; second=$?   # the slowest named: the suite's time

if [ "$first" -eq 5 ] && [ "$second" -eq 5 ]; then exit 5; fi
for rc in "$first" "$second"; do
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 5 ]; then exit "$rc"; fi
done
exit 0
