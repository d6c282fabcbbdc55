# seesaw_ros: `make demo` and `make test` each set up .venv on first use.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
# Localhost-only DDS discovery for everything make starts (README, "Network").
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST

.PHONY: demo test bench bags install clean schema lint test-jazzy

$(STAMP): pyproject.toml setup.py
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[ros,test,bench,colcon,dev]'
	$(BIN)/python -c "import seesaw_ros.model.integrator, seesaw_ros.model.simulator as s; s.Simulator(s.ModelParameters(), schedule=__import__('seesaw_ros.wind.schedule', fromlist=['x']).WindSchedule.constant(1.0)).advance(1)"
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(BIN)/seesaw-rig experiment restabilization --out out/restabilization --overwrite

# The pure core on both cores (pytest-xdist), then the live-rig tests one at a time (they
# time real processes against each other); both run, and either one failing fails the target.
# --dist loadscope: a module's tests share one worker, so its module fixtures run once (the
# figures run was made on both workers).
TEST_WORKERS ?= 2
test: $(STAMP)
	@status=0; \
	$(BIN)/python -m pytest -n $(TEST_WORKERS) --dist loadscope tests/core || status=$$?; \
	$(BIN)/python -m pytest tests/ros || status=$$?; \
	if [ $$status -eq 5 ]; then echo "make test: no tests were collected" >&2; fi; \
	exit $$status

# The wind command's JSON Schema and key tables in msgs_docs, from the key declarations.
schema: $(STAMP)
	$(BIN)/python -m seesaw_ros.wind.schema --write

# Code-health gates (the dev extra pins both): ruff's rules and plain mypy, as pyproject sets.
lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/mypy

# The live-rig tests against the Jazzy (LTS) wheels, in a venv of their own (not part of CI).
JAZZY_VENV  ?= .venv-jazzy
JAZZY_STAMP := $(JAZZY_VENV)/.installed
$(JAZZY_STAMP): pyproject.toml setup.py
	test -x $(JAZZY_VENV)/bin/python || $(PYTHON) -m venv $(JAZZY_VENV)
	$(JAZZY_VENV)/bin/python -m pip install --quiet --upgrade pip
	$(JAZZY_VENV)/bin/python -m pip install --quiet -e '.[jazzy,test]'
	touch $(JAZZY_STAMP)

test-jazzy: $(JAZZY_STAMP)
	$(JAZZY_VENV)/bin/python -m pytest tests/ros

bench: $(STAMP)
	$(BIN)/python bench/sim_core.py
	$(BIN)/python bench/pipeline.py
	$(BIN)/python bench/bags.py
	$(BIN)/python bench/identification.py
	$(BIN)/python bench/branches.py
	$(BIN)/python bench/stability_map.py
	$(BIN)/python bench/figures_map.py
	$(BIN)/python bench/split_rig.py
	$(BIN)/python bench/study_scaling.py

bags: $(STAMP)
	$(BIN)/seesaw-rig bag make-examples --out bags

clean:
	rm -rf $(VENV) $(JAZZY_VENV) .pytest_cache .ruff_cache .mypy_cache
