# All set-up happens here, so a fresh machine with python3 and pip needs nothing else.
# Two stamps: `make run` installs what running needs (the package and its dependencies,
# RUN_STAMP); `make test` and the other targets add the dev tools (DEV_STAMP), so neither
# reinstalls after the other. Both run `sedmag warmup` (numba's kernels compiled once,
# into the cache beside the modules; about 1 s once they are).
VENV := .venv
PY := $(VENV)/bin/python
RUN_STAMP := $(VENV)/.installed-run
DEV_STAMP := $(VENV)/.installed-dev
STAMP := $(DEV_STAMP)

.PHONY: run test test-slow lint bench golden mutate clean warmup docs-results

$(RUN_STAMP): pyproject.toml
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e .
	touch $(RUN_STAMP)

$(DEV_STAMP): $(RUN_STAMP) pyproject.toml
	$(PY) -m pip install --quiet -e '.[dev,bench]'
	touch $(DEV_STAMP)

# The dev set-up under its older name (scripts and docs that make .venv/.installed).
$(VENV)/.installed: $(DEV_STAMP)
	touch $@

warmup: $(RUN_STAMP)
	$(VENV)/bin/sedmag warmup

run: warmup
	$(VENV)/bin/sedmag run --planner sedmag --seed 0 --plot mission.png --json mission.json

lint: $(STAMP)
	$(VENV)/bin/ruff check src tests benchmarks examples tools
	$(VENV)/bin/mypy

test: $(STAMP) lint warmup
	$(PY) -m pytest

test-slow: $(STAMP)
	$(PY) -m pytest -m slow

golden: $(STAMP)  # regenerate the golden metrics; explain the change in the commit
	SEDMAG_REGEN_GOLDEN=1 $(PY) -m pytest -q tests/test_golden.py

# Mutation testing (docs/mutation.md) of the core and issue-25 modules: a seeded sample of MUTATE_SAMPLE
# mutants per module (0: all), one worker; slow, so not part of `make test` or CI.
MUTATE_SAMPLE ?= 40
MUTATE_SEED ?= 8
MUTATE_ARGS ?=
mutate: $(STAMP)
	$(PY) tools/mutate.py --sample $(MUTATE_SAMPLE) --seed $(MUTATE_SEED) --max-children 1 $(MUTATE_ARGS)

# The results tables of the docs from their shipped studies (docs/studies.md): resumable
# (stores under .docs-results/); after a code change that moves results, add RESTART=1.
DOCS_WORKERS ?= 2
docs-results: $(STAMP)
	nice -n 10 $(VENV)/bin/sedmag reproduce --docs --workers $(DOCS_WORKERS) $(if $(RESTART),--restart,)

bench: $(STAMP)
	$(PY) benchmarks/bench_planning.py

clean:
	rm -rf $(VENV) build *.egg-info mutants
