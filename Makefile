# Everything a fresh clone needs: `make demo` and `make test` each do all the set-up.
SHELL := /bin/bash
VENV := $(CURDIR)/.venv
PY := $(VENV)/bin/python
BUILD := $(CURDIR)/build
# The extras `make test` adds (pyproject.toml); `make demo` needs none of them.
EXTRAS ?= dev,ray,study,env,pymoo,geo

export VIRTUAL_ENV := $(VENV)
export PATH := $(VENV)/bin:$(PATH)
export MPLCONFIGDIR := $(BUILD)/mpl
export MPLBACKEND := Agg
export RAY_AUTH_MODE := disabled
# Python caches the bytecode it compiles (`__pycache__`, ignored by git) even
# where the environment says not to (PYTHONDONTWRITEBYTECODE, set on this
# machine): uv installs the sources only, so otherwise every Python process
# (each pytest worker, each command-line test, each Ray or sweep worker)
# compiled again every module it imported. Measured here (Dec 2026):
# collecting the tests took 12.6-13.5 s a process without the cache and
# 4.0-4.2 s with it; `uavsearch --version` 0.77 s and 0.47 s.
export PYTHONDONTWRITEBYTECODE :=

.PHONY: demo test build test-deps rl-deps bench peer rust-test py-test system-deps clean

# Debian packages for the viewer's browser tests (headless chromium and its
# driver) and for MP4 replays (ffmpeg), installed with apt when missing. If
# that is impossible, the tests that need them skip with one line saying why.
SYSTEM_DEPS := chromium:chromium chromedriver:chromium-driver ffmpeg:ffmpeg

# The venv with pip, maturin and uv, which installs everything else (the test
# extras took 82 s with pip in a fresh clone, user CPU 33 s; see the commit log).
# A venv made before uv was part of it gets uv from the second rule.
UV := $(VENV)/bin/uv
$(PY):
	python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip "maturin>=1.16,<2" "uv>=0.5"

$(UV): | $(PY)
	test -x $@ || $(PY) -m pip install -q "uv>=0.5"

# The release build of the extension, installed (editable) into .venv with the
# package's own dependencies only: all that `make demo` needs. It runs again
# only when a Rust source, a manifest or pyproject.toml changed (the stamp).
CORE_SRC := $(shell find crates -name '*.rs' -o -name Cargo.toml) Cargo.toml Cargo.lock pyproject.toml
$(BUILD)/.built: $(PY) $(CORE_SRC) | $(UV)
	@mkdir -p $(BUILD)/mpl
	$(VENV)/bin/maturin develop --release -q --uv
	@touch $@

build: $(BUILD)/.built

# What the tests add: the extras $(EXTRAS) of pyproject.toml, read from it.
# It needs only the venv, so `make test` runs it while the extension compiles
# (uv locks the venv, so two installs never interleave).
$(BUILD)/.test-deps-$(EXTRAS): $(PY) pyproject.toml | $(UV)
	@mkdir -p $(BUILD)
	$(PY) -c "import sys, tomllib; x = tomllib.load(open('pyproject.toml', 'rb'))['project']['optional-dependencies']; \
	print('\n'.join(r for e in sys.argv[1].split(',') for r in x[e]))" $(EXTRAS) > $(BUILD)/test-requirements.txt
	$(UV) pip install -q --python $(PY) -r $(BUILD)/test-requirements.txt
	@touch $@

test-deps: $(BUILD)/.test-deps-$(EXTRAS)

# The `rl` extra (Stable-Baselines3, sb3-contrib, SuperSuit, and torch under
# them), installed with uv: PyPI's torch is the CUDA build (its CPU index is
# not reachable here), and uv keeps one unpacked copy in its cache that every
# venv hard-links. triton (1 GB, torch.compile's GPU compiler, which nothing
# here uses) is left out. Measured on this machine (2 cores, shared; Dec 2026,
# torch 2.15.0): pip, cold cache, triton in: 16 min 26 s and 5.4 GB (while
# other installs shared the network); uv without triton, cold cache: 56 s and
# 4.3 GB (in uv's cache, hard-linked into .venv); this step in a fresh clone
# with uv's cache warm: 21 s (uv itself, now installed with the venv, included), torch's 4.1 GB shared
# with the cache (the clone's whole .venv adds 1.2 GB, the other extras).
RL_OVERRIDES := $(BUILD)/rl-overrides.txt
$(BUILD)/.rl-deps: $(BUILD)/.test-deps-$(EXTRAS) pyproject.toml
	$(PY) -c "import tomllib; x = tomllib.load(open('pyproject.toml', 'rb'))['project']['optional-dependencies']; \
	print('\n'.join(r for r in x['rl'] if not r.startswith('uavsearch[')))" > $(BUILD)/rl-requirements.txt
	printf 'triton; sys_platform == "never"\n' > $(RL_OVERRIDES)
	$(UV) pip install -q --python $(PY) --override $(RL_OVERRIDES) -r $(BUILD)/rl-requirements.txt
	@touch $@

rl-deps: $(BUILD)/.rl-deps

demo: build
	$(VENV)/bin/uavsearch demo --out $(CURDIR)/out/demo

# The core's tests (the binding crate has none: it is tested from Python, and
# compiling its empty test harness built PyO3 and numpy a second time).
# MAKEFLAGS is cleared: make passes its jobserver's descriptors only to recipes
# it runs as sub-makes, so rustdoc (the doc tests) warned in every `make test`
# that it could not open them ("the build environment is likely misconfigured").
rust-test:
	MAKEFLAGS= cargo test --profile test-release -p uavsearch-core -q

system-deps:
	@mkdir -p $(BUILD)
	@missing=""; for dep in $(SYSTEM_DEPS); do command -v $${dep%%:*} >/dev/null 2>&1 || missing="$$missing $${dep#*:}"; done; \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = 0 ]; then apt=""; elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then apt="sudo -n"; else apt=none; fi; \
	  if [ "$$apt" != none ] && { $$apt apt-get update -q && DEBIAN_FRONTEND=noninteractive $$apt apt-get install -y -q$$missing; } >$(BUILD)/apt.log 2>&1; \
	  then echo "installed with apt:$$missing"; \
	  else echo "could not install$$missing with apt (see $(BUILD)/apt.log): the tests that need them will be skipped"; fi; \
	fi

# The tests run on every core (pytest-xdist); PYTEST_WORKERS=0 runs them in one process.
# --dist loadgroup: the tests are handed out one by one to whichever worker is free
# (the slow ones first, tests/conftest.py), except the modules marked with an
# xdist_group, which one worker runs whole so their module fixtures are made once.
PYTEST_WORKERS ?= auto
py-test: build test-deps rl-deps system-deps
	$(PY) -m pytest -rs tests --basetemp=$(BUILD)/pytest -n $(PYTEST_WORKERS) --dist loadgroup --durations=15

# `make test` runs its steps in parallel where their prerequisites allow (the
# installs fetch from the network while Rust compiles; the Rust tests run beside
# pytest), whatever -j it was called with; each line of output stays whole.
TEST_JOBS ?= 4
test:
	@$(MAKE) --no-print-directory -j$(TEST_JOBS) --output-sync=line rust-test py-test

# The peer env that `uavsearch bench` times beside ours: drone-swarm-search
# (dsse 1.1.9 pins its own matplotlib, so it gets a venv of its own).
peer:
	test -x $(BUILD)/peer/bin/python || (python3 -m venv $(BUILD)/peer && $(BUILD)/peer/bin/pip install -q "dsse==1.1.9")

bench: build test-deps peer
	$(VENV)/bin/uavsearch bench --peer-python $(BUILD)/peer/bin/python

clean:
	rm -rf $(BUILD) out target $(VENV)
