# hexapod-gym: every command sets itself up from a fresh clone (Rust toolchain and Python 3.11).
.DEFAULT_GOAL := all
# A pipe fails when any command in it does (the stub generator piped into ruff).
SHELL := /bin/bash
.SHELLFLAGS := -o pipefail -c
.PHONY: all install build-dev train train-stairs train-course test test-fast test-rust test-python test-wheel wheel lint stub format bench bench-python walk

CARGO ?= cargo
PYTHON ?= python3.11
VENV := .venv
VPY := $(VENV)/bin/python
# maturin finds the environment to install into through VIRTUAL_ENV.
MATURIN := VIRTUAL_ENV=$(CURDIR)/$(VENV) $(VENV)/bin/maturin
# pip keeps no second copy of the wheels it downloads: torch's CUDA wheels are gigabytes,
# which a fresh machine never reuses (the venv alone is ~5.8 GB). pip reads any value
# of this variable as "no cache", so it is set only when unset.
export PIP_NO_CACHE_DIR ?= 1

# Set-up stamps: the venv with the package's test extra (redone when pyproject.toml
# changes), and the extension module built from the current Rust sources.
VENV_STAMP := $(VENV)/.installed
EXT_STAMP := $(VENV)/.built
TRAIN_STAMP := $(VENV)/.train-installed
RUST_SOURCES := $(shell find env-core/src hexapod_gym/src configs -type f 2>/dev/null) \
	Cargo.toml Cargo.lock env-core/Cargo.toml hexapod_gym/Cargo.toml

all: format lint test

# The main job, about 13-17 minutes on 2 cores after the set-up: residual PPO on the hard
# stairs (configs/train/stairs_hard_finish_10ms.toml: 8 rises of 28 mm, where the paper's gait
# climbs none; the gait's modulation in the actions, start states along the plan and a
# terrain curriculum; 1.25 M steps, the last 0.5 M at a 10 ms physics step so that the climb
# holds at finer steps, 8-11 minutes of training), its best evaluated policy against the
# gait on 100 held-out seeds (runs/train/evaluate.md: success first, then return, joint
# speeds, feet down, energy, and a video), then the gait on the paper's whole walking plan,
# Table 2 and Figures 5, 7-10 redrawn (runs/eval_gait/report.md). SEED picks the training
# seed (its environments are disjoint from every other seed's; the held-out seeds stay
# 10000-10099), TRAIN_NAME the run's folder, TRAIN_CONFIG the recipe.
SEED ?= 0
TRAIN_NAME ?= train
TRAIN_RUN := runs/$(TRAIN_NAME)
TRAIN_CONFIG ?= configs/train/stairs_hard_finish_10ms.toml
train: train-stairs
	$(VPY) -m baselines.evaluate.gait --name eval_gait
	@echo "reports: $(TRAIN_RUN)/evaluate.md (policy vs gait), $(TRAIN_RUN)/curve.png, runs/eval_gait/report.md (Table 2)"

# The main job's training and evaluation alone: `make train-stairs SEED=1 TRAIN_NAME=train_s1`.
train-stairs: $(TRAIN_STAMP)
	$(VPY) -m baselines.train.ppo --config $(TRAIN_CONFIG) --name $(TRAIN_NAME) \
		--seed $(SEED) --no-progress-bar
	$(VPY) -m baselines.evaluate.policy --config $(TRAIN_CONFIG) --name $(TRAIN_NAME) \
		--episodes 100 --video \
		--model $(TRAIN_RUN)/best_model.zip

# PPO alone on the randomised course (configs/train/course_random.toml: start states along
# the plan, no clone, no scripted reference), then its best policy against the gait on 100
# held-out seeds: `make train-course SEED=1 COURSE_NAME=course_s1`.
COURSE_NAME ?= course
COURSE_RUN := runs/$(COURSE_NAME)
train-course: $(TRAIN_STAMP)
	$(VPY) -m baselines.train.ppo --config configs/train/course_random.toml --name $(COURSE_NAME) \
		--seed $(SEED) --no-progress-bar
	$(VPY) -m baselines.evaluate.policy --config configs/train/course_random.toml --name $(COURSE_NAME) \
		--episodes 100 --video \
		--model $(COURSE_RUN)/best_model.zip

# The paper's straight (24 s) and turning (12 s) phases, printed once per simulated second.
walk:
	$(CARGO) run --release -p env-core --example walk -- --gait straight --seconds 24
	$(CARGO) run --release -p env-core --example walk -- --gait turn --seconds 12

# Set-up: .venv with the package (release build, editable), the test and viewer extras,
# and Debian's chromium for the viewer's browser tests (where apt-get runs as root).
install: $(EXT_STAMP)

# The requirements of the package and of its extra $(1), as pyproject.toml lists them (pip -r).
REQUIREMENTS = $(VPY) -c "import tomllib; p = tomllib.load(open('pyproject.toml', 'rb'))['project']; \
	print('\n'.join(p['dependencies'] + p['optional-dependencies']['$(1)']))"

# pip fetches the test extra (torch's CUDA wheels and Ray: gigabytes, mostly waiting on the
# network) while cargo builds the release module (whose last crates, rapier3d, env-core and the
# module's LTO, compile one at a time and leave a core free); then maturin installs the package
# over both (its build fresh, its requirements met). One after the other, the two took the
# sum of their times.
$(VENV_STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(VPY) -m pip install --quiet --upgrade pip
	$(VPY) -m pip install --quiet "maturin>=1.9,<2"
	$(VPY) -m pip install --quiet -r <($(call REQUIREMENTS,test); $(call REQUIREMENTS,viewer)) & pip=$$!; \
		$(MATURIN) develop --release --skip-install; built=$$?; \
		wait $$pip && exit $$built
	$(MATURIN) develop --release --extras test,viewer
	@# tests/test_viewer.py drives Debian's chromium; installed where apt is there and we are root.
	-@if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null && ! command -v chromium >/dev/null; then \
		apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium \
		|| echo "chromium not installed: tests/test_viewer.py will be skipped"; fi
	touch $@

$(EXT_STAMP): $(VENV_STAMP) $(RUST_SOURCES)
	@# A module built before the stable ABI would shadow _core.abi3.so (CPython prefers its own tag).
	rm -f hexapod_gym/python/hexapod_gym/_core.cpython-*.so
	$(MATURIN) develop --release --skip-install
	touch $@

# The train extra (PPO, plots) on top of the test set-up.
$(TRAIN_STAMP): $(EXT_STAMP)
	$(MATURIN) develop --release --extras test,viewer,train
	touch $@

# Rebuilds the extension module in place (release: the physics is ~100x slower unoptimised).
build-dev: $(VENV_STAMP)
	$(MATURIN) develop --release --skip-install
	touch $(EXT_STAMP)

# All tests: Rust (unit tests beside the equations, walking reproduction), pytest, then
# the built wheel installed into a fresh venv per CPython (no Rust, no source tree).
# test-rust and test-python run side by side once the module is built: pytest keeps about
# one core busy (one Python process, its subprocess trainings one at a time), cargo's build
# and libtest take what is left. Each one's output is printed whole when it ends.
test: $(EXT_STAMP)
	$(MAKE) --no-print-directory -j2 --output-sync=target test-rust test-python
	$(MAKE) --no-print-directory test-wheel

# pytest's servers (the viewer, render_mode="human", Ray's cluster) bind 127.0.0.1 alone, as
# tests assert. Where the machine allows a private network namespace (util-linux's unshare,
# as root or through a user namespace, and iproute2 to bring its loopback up), pytest runs
# in one with loopback alone, so that nothing can leave the machine whatever the code does;
# elsewhere it runs as it is (the first line of its output says which).
NETNS_OK := $(shell unshare --net --map-root-user sh -c 'ip link set lo up' 2>/dev/null && echo yes)
ifeq ($(NETNS_OK),yes)
IN_NETNS := @echo "pytest in a private network namespace (loopback only)" && \
	unshare --net --map-root-user sh -c 'ip link set lo up && exec "$$@"' sh
else
IN_NETNS := @echo "pytest on the machine's network (no private namespace here)" &&
endif

# What a contributor runs after a change, in a few minutes after the set-up: the Rust unit
# tests and the fast integration tests, then pytest without the `heavy` tests (subprocess
# trainings, the Ray cluster) and without the wheels. `make test` is still the whole suite.
RUST_FAST_TESTS := --lib --test module_graph --test curriculum --test credibility --test vec_env \
	--test walking --test tasks --test physics_step
test-fast: $(EXT_STAMP)
	$(CARGO) test -p env-core $(RUST_FAST_TESTS)
	$(IN_NETNS) $(VPY) -m pytest -m "not heavy"

# Rust tests of the whole workspace. The binding is tested from Python (tests/): its lib
# is an rlib too (for the stub generator), and a test harness of it would need
# libpython, which an extension module does not link.
test-rust:
	$(CARGO) test --workspace --all-targets --exclude hexapod_gym

# The Python package: Gymnasium/SB3 conformance, trajectories, bad input. The 25 slowest
# tests are listed at the end: where CI's time goes.
test-python: $(EXT_STAMP)
	$(IN_NETNS) $(VPY) -m pytest --durations=25

# The abi3 wheel (one for CPython >= 3.11; maturin checks its manylinux tag and fails
# rather than vendor a library) and the sdist, into dist/.
WHEEL_STAMP := dist/.built
wheel: $(WHEEL_STAMP)

$(WHEEL_STAMP): $(VENV_STAMP) $(RUST_SOURCES) $(shell find hexapod_gym/python -name '*.py*') pyproject.toml README.md
	rm -rf dist
	start=$$(date +%s.%N) && \
	$(MATURIN) build --release --out dist --auditwheel check && \
	$(MATURIN) sdist --out dist && \
	echo "$$(date +%s.%N) - $$start" | bc > dist/.build_s
	touch $@

# The wheel as a user gets it: a fresh venv per CPython (3.11 and every newer one found),
# `pip install dist/*.whl`, the smoke suite in tests/wheel/smoke.py; then the sdist
# rebuilt into the same wheel. Summary: runs/wheel/report.md.
test-wheel: $(WHEEL_STAMP)
	$(VPY) tests/wheel/check.py --markdown runs/wheel/report.md

# The extension module's stub, generated from the binding's #[gen_stub_*] attributes by
# pyo3-stub-gen (hexapod_gym/src/bin/stub_gen.rs), then put in the repo's style by ruff's
# fixes and formatter. The generator embeds Python, so it is built without
# extension-module and finds libpython in the interpreter's LIBDIR, in the unoptimised
# `stub-gen` profile of Cargo.toml (nothing of the generator needs optimising).
STUB := hexapod_gym/python/hexapod_gym/_core.pyi
PY_LIBDIR = $(shell $(PYTHON) -c "import sysconfig; print(sysconfig.get_config_var('LIBDIR'))")
STUB_TEXT = LD_LIBRARY_PATH=$(PY_LIBDIR) $(CARGO) run --quiet --profile stub-gen -p hexapod_gym \
	--bin stub_gen --no-default-features --features stub-gen \
	| $(VENV)/bin/ruff check --fix-only --quiet --stdin-filename $(STUB) - \
	| $(VENV)/bin/ruff format --quiet --stdin-filename $(STUB) -
stub: $(VENV_STAMP)
	$(STUB_TEXT) > $(STUB).new && mv $(STUB).new $(STUB)

# Formatting and lints must stay clean: rustfmt, clippy, ruff, mypy, the stub current
# (what `make stub` would write) and true to the built module (stubtest).
lint: $(EXT_STAMP)
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings
	$(CARGO) clippy -p hexapod_gym --bin stub_gen --no-default-features --features stub-gen \
		-- -D warnings
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(STUB_TEXT) | diff -u $(STUB) - || { echo "$(STUB) is not current: make stub"; exit 1; }
	$(VPY) -m mypy hexapod_gym/python/hexapod_gym
	$(VPY) -m mypy baselines
	$(VPY) -m mypy.stubtest hexapod_gym._core

# Rewrites the code in place with rustfmt and ruff.
format: $(VENV_STAMP)
	$(CARGO) fmt --all
	$(VENV)/bin/ruff check --fix-only --quiet .
	$(VENV)/bin/ruff format --quiet .

# Criterion benches (results in target/criterion; figures in docs/BENCHMARKS.md), then Python.
bench: bench-python
	$(CARGO) bench -p env-core --bench physics

# env-steps/s of the Python SB3 VecEnv against the core alone (N = 64, 2 threads).
bench-python: $(EXT_STAMP)
	$(CARGO) build --release -p env-core --example bench_vec
	$(VPY) -m baselines.bench.faces

# The peers' extra (Gymnasium's MuJoCo Ant, envpool) on top of the test set-up.
BENCH_STAMP := $(VENV)/.bench-installed
$(BENCH_STAMP): $(EXT_STAMP)
	$(MATURIN) develop --release --extras test,viewer,bench
	touch $@

.PHONY: bench-peers
# Our core and SB3 VecEnv against Gymnasium Ant-v5 and envpool Ant-v4 (and PPO fps against
# a null VecEnv): runs/bench_peers.md; figures in docs/BENCHMARKS.md. Needs idle cores.
bench-peers: $(BENCH_STAMP)
	$(CARGO) build --release -p env-core --example bench_vec
	$(VPY) -m baselines.bench.peers --repeats 5 --markdown runs/bench_peers.md --ppo
