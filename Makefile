# One entry point. Every target bootstraps .venv itself from constraints.txt.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
PIP    := $(PY) -m pip --disable-pip-version-check
STAMP  := $(VENV)/.arcdrive-installed
PKGS   := protocol twin service clients
PYTEST_ARGS ?=
DURATION ?= 120
MODULES ?=
MUT_STAMP := $(VENV)/.arcdrive-mutation

.PHONY: install demo test bench bench-loop bench-tls bench-flood bench-routed soak mutation clean

$(STAMP): Makefile constraints.txt $(foreach p,$(PKGS),$(p)/pyproject.toml)
	$(PYTHON) -m venv $(VENV)
	$(PIP) install -q -c constraints.txt setuptools wheel
	$(PIP) install -q -c constraints.txt --no-build-isolation $(foreach p,$(PKGS),-e ./$(p))
	$(PIP) install -q -c constraints.txt pytest hypothesis pytest-timeout pytest-xdist cantools canopen python-can psutil \
	  import-linter ruff mypy
	touch $(STAMP)

install: $(STAMP)
	@echo "arcdrive installed: $(VENV)/bin/arcdrive"

demo: $(STAMP)
	$(VENV)/bin/arcdrive demo

test: $(STAMP)
	tests/system_packages.sh
	PY=$(PY) tests/run_suite.sh $(PYTEST_ARGS)

bench: $(STAMP)
	$(VENV)/bin/arcdrive bench

# The baseline of what Python and zenoh allow here: the measuring tool shipped beside the
# project (../shared/tools), run in the same invocation when it is there.
bench-loop: $(STAMP)
	@if [ -f ../shared/tools/sync_prototype.py ]; then echo "baseline (shared/tools/sync_prototype.py, 20 s):"; \
	  $(PY) ../shared/tools/sync_prototype.py 20 18461; fi
	$(PY) -m arcdrive.clients.compose.bench_loop 60 zenoh --config deploy/axis-x.toml
	$(PY) -m arcdrive.clients.compose.bench_loop 60 can --config deploy/axis-x.toml

bench-tls: $(STAMP)
	$(PY) -m arcdrive.clients.compose.bench_tls

bench-flood: $(STAMP)
	$(PY) -m arcdrive.clients.compose.bench_flood 100

bench-routed: $(STAMP)
	$(PY) -m arcdrive.clients.compose.bench_routed 20 2

soak: $(STAMP)
	$(VENV)/bin/arcdrive soak --duration-s $(DURATION)

# Mutation testing of the sans-IO core (tests/mutation/modules.toml), one worker, a time bound
# per module; writes out/mutation/report.md. Its own target: minutes per module, not make test.
$(MUT_STAMP): $(STAMP)
	$(PIP) install -q -c constraints.txt mutmut
	touch $(MUT_STAMP)

mutation: $(MUT_STAMP)
	$(PY) tests/mutation/run.py $(MODULES)

clean:
	rm -rf $(VENV) .pytest_cache .hypothesis .mypy_cache
