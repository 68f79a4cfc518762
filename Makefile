# fpcell — `make demo` runs the pipeline on the default reference cell, `make test` the test suite.
# Both set up .venv on a fresh machine first.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
BUILD  := build
DEMO_CELL := kr210-liner
CELLS  := $(notdir $(patsubst %/cell.yaml,%,$(wildcard cells/*/cell.yaml)))

.PHONY: install demo test bench cells clean

install: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test,plot]'
	touch $@

demo: $(STAMP) $(BUILD)/$(DEMO_CELL)/cell.txt $(BUILD)/$(DEMO_CELL)/path.npz
	@cat $(BUILD)/$(DEMO_CELL)/cell.txt
	@$(BIN)/fp-info $(BUILD)/$(DEMO_CELL)/path.npz | head -n 8

test: $(STAMP)
	$(PY) -m pytest

bench: $(STAMP)
	@for s in scripts/bench_*.py; do echo "== $$s"; $(PY) $$s || exit 1; done

cells: $(foreach c,$(CELLS),$(BUILD)/$(c)/cell.txt $(BUILD)/$(c)/path.npz)

# Per-cell pipeline, as far as the stages exist: load, check and summarise the cell.
.SECONDEXPANSION:
$(BUILD)/%/cell.txt: $(STAMP) $$(wildcard cells/$$*/*)
	@mkdir -p $(@D)
	$(BIN)/fp-info cells/$* --check > $@.tmp && mv $@.tmp $@

$(BUILD)/%/path.npz: $(STAMP) $(BUILD)/%/cell.txt configs/default.yaml
	$(BIN)/fp-path --cell cells/$* -o $@ --plot $(@D)/path.png

clean:
	rm -rf $(BUILD)
