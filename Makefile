# hexapod-gym: every command sets itself up from a fresh clone (Rust toolchain only, for now).
.DEFAULT_GOAL := all
.PHONY: all train test lint format bench walk

CARGO ?= cargo

all: format lint test

# The main job. Until PPO training lands (issue "Baselines"), it reproduces the
# paper's walking plan with the analytic gait: Table 2 phases 1 and 2.
train: walk

# The paper's straight (24 s) and turning (12 s) phases, printed once per simulated second.
walk:
	$(CARGO) run --release -p env-core --example walk -- --gait straight --seconds 24
	$(CARGO) run --release -p env-core --example walk -- --gait turn --seconds 12

# All tests: Rust unit tests beside the equations, and the walking reproduction tests.
test:
	$(CARGO) test --workspace --all-targets

# Formatting and lints must stay clean.
lint:
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings

# Rewrites the code in place with rustfmt.
format:
	$(CARGO) fmt --all

# Criterion benches (results in target/criterion; figures in docs/BENCHMARKS.md).
bench:
	$(CARGO) bench -p env-core --bench physics
