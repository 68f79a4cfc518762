# fpcell — `make demo` runs the pipeline on the default reference cell, `make test` the test suite.
# Both set up .venv on a fresh machine first.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
LOCK   := requirements.lock
# pip takes every version from the lock; fpcell itself builds with the venv's locked setuptools
PIP_INSTALL := $(PY) -m pip install --quiet --constraint $(LOCK)
BUILD  := build
DEMO_CELL := kr210-liner
CELLS  := $(notdir $(patsubst %/cell.yaml,%,$(wildcard cells/*/cell.yaml)))

.PHONY: install lock check-lock demo test bench cells clean
.SECONDARY:  # keep every intermediate artefact (path, graph) for inspection and reruns

install: $(STAMP)

$(STAMP): pyproject.toml $(LOCK)
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PIP_INSTALL) pip setuptools wheel
	$(PIP_INSTALL) --no-build-isolation -e '.[test,plot]'
	$(PY) scripts/warm_cache.py
	touch $@

# pyproject.toml's ranges resolved afresh in a new venv, every extra included → requirements.lock
lock:
	rm -rf $(BUILD)/lock-venv
	$(PYTHON) -m venv $(BUILD)/lock-venv
	$(BUILD)/lock-venv/bin/python -m pip install --quiet --upgrade pip setuptools wheel
	$(BUILD)/lock-venv/bin/python -m pip install --quiet '.[test,plot,bench,step]'
	$(BUILD)/lock-venv/bin/python scripts/lock.py
	rm -rf $(BUILD)/lock-venv

check-lock: $(STAMP)
	$(PY) -m pytest tests/test_lock.py

# the courses each reference cell plans in `make demo` / `make cells`: the demo lays the whole
# helix+45 ply of the liner (27 courses joined by transits; lazy collision checking in the graph)
COURSES_kr210-liner  := [helix+45/*]
GRAPH_SET_kr210-liner := --set graph.collision=lazy
COURSES_irb6700-mold := [ply_0/007]
COURSES_planar-2r    := []
# the program each cell's controller runs (planar-2r is not a controller's robot: it stops at traj.mcap)
DIALECT_kr210-liner  := krl
DIALECT_irb6700-mold := rapid

demo: $(STAMP) $(BUILD)/$(DEMO_CELL)/post.txt
	@cat $(BUILD)/$(DEMO_CELL)/cell.txt
	@for f in path.npz graph.npz plan.mcap traj.mcap; do $(BIN)/fp-info $(BUILD)/$(DEMO_CELL)/$$f | head -n 12; done
	@cat $(BUILD)/$(DEMO_CELL)/post.txt

# the suite on both cores (pytest-xdist), each test file in one worker (module fixtures run once)
TEST_WORKERS ?= 2
test: $(STAMP)
	$(PY) -m pytest -n $(TEST_WORKERS) --dist loadfile

bench: $(STAMP)
	$(PIP_INSTALL) --no-build-isolation -e '.[bench]'
	@for s in scripts/bench_*.py; do echo "== $$s"; $(PY) $$s || exit 1; done

cells: $(foreach c,$(CELLS),$(BUILD)/$(c)/$(if $(DIALECT_$(c)),post.txt,traj.mcap))

# Per-cell pipeline, as far as the stages exist: load, check and summarise the cell (a failing check stops).
.SECONDEXPANSION:
$(BUILD)/%/cell.txt: $(STAMP) $$(wildcard cells/$$*/*)
	@mkdir -p $(@D)
	$(BIN)/fp-info cells/$* --check > $@.tmp
	mv $@.tmp $@

$(BUILD)/%/path.npz: $(STAMP) $(BUILD)/%/cell.txt configs/default.yaml
	$(BIN)/fp-path --cell cells/$* -o $@ --plot $(@D)/path.png

$(BUILD)/%/graph.npz: $(BUILD)/%/path.npz
	$(BIN)/fp-graph $< --cell cells/$* -o $@ --set 'graph.courses=$(COURSES_$*)' $(GRAPH_SET_$*) --jobs 2 --plot $(@D)/graph.png

$(BUILD)/%/plan.mcap: $(BUILD)/%/graph.npz
	$(BIN)/fp-plan $< -o $@ --jobs 2 --plot $(@D)/plan.png

$(BUILD)/%/traj.mcap: $(BUILD)/%/plan.mcap
	$(BIN)/fp-smooth $< -o $@ --jobs 2 --plot $(@D)/traj.png

$(BUILD)/%/post.txt: $(BUILD)/%/traj.mcap
	$(BIN)/fp-post $< --dialect $(DIALECT_$*) -o $(@D)/program > $@.tmp && mv $@.tmp $@

clean:
	rm -rf $(BUILD)
