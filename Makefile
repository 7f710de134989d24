# Everything a fresh clone needs: `make demo` and `make test` each do all the set-up.
SHELL := /bin/bash
VENV := $(CURDIR)/.venv
PY := $(VENV)/bin/python
BUILD := $(CURDIR)/build
EXTRAS ?= dev,ray,env,pymoo

export VIRTUAL_ENV := $(VENV)
export PATH := $(VENV)/bin:$(PATH)
export MPLCONFIGDIR := $(BUILD)/mpl
export MPLBACKEND := Agg
export RAY_AUTH_MODE := disabled

.PHONY: demo test build bench peer rust-test py-test clean

$(PY):
	python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q "maturin>=1.16,<2"

# The release build of the extension, installed into .venv with the Python
# dependencies of pyproject.toml (maturin installs them, with the extras).
build: $(PY)
	@mkdir -p $(BUILD)/mpl
	$(VENV)/bin/maturin develop --release -q --extras $(EXTRAS)

demo: build
	$(VENV)/bin/uavsearch demo --out $(CURDIR)/out/demo

rust-test:
	cargo test --release --workspace -q

py-test: build
	$(PY) -m pytest tests --basetemp=$(BUILD)/pytest

test: build rust-test py-test

# The peer env that `uavsearch bench` times beside ours: drone-swarm-search
# (dsse 1.1.9 pins its own matplotlib, so it gets a venv of its own).
peer:
	test -x $(BUILD)/peer/bin/python || (python3 -m venv $(BUILD)/peer && $(BUILD)/peer/bin/pip install -q "dsse==1.1.9")

bench: build peer
	$(VENV)/bin/uavsearch bench --peer-python $(BUILD)/peer/bin/python

clean:
	rm -rf $(BUILD) out target $(VENV)
