# The two commands users need: `make run` (flagship example) and `make test`.
SHELL := /bin/bash
JOBS ?= $(shell nproc)

.PHONY: setup run test test-asan fuzz bench validate build-release build-ci format clean

setup:
	@bash scripts/setup

build-release: setup
	@cmake --preset release >/dev/null
	@cmake --build --preset release -j $(JOBS)
	@bash scripts/link_python

build-ci: setup
	@cmake --preset ci >/dev/null
	@cmake --build --preset ci -j $(JOBS)
	@bash scripts/link_python

run: build-release
	@bash scripts/flagship build/release

test: build-ci
	@ctest --preset ci

# The same suite built with AddressSanitizer + UBSan (the `asan` preset; CI runs it after
# `make test`). Tests that cannot run under the sanitizers are not registered in that build:
# grep LIQUEFY_SANITIZE tests/ for each one and its reason.
test-asan: setup
	@cmake --preset asan >/dev/null
	@cmake --build --preset asan -j $(JOBS)
	@ctest --preset asan

# The case-file reader fuzzer: RUNS inputs (default 10^6, as in `make validate`; CI runs a
# short fixed number, see .ci/run).
RUNS ?= 1000000
fuzz: setup
	@bash scripts/fuzz $(RUNS)

bench: build-release
	@bash scripts/bench build/release

validate: build-release
	@bash scripts/validate build/release
	@bash scripts/fuzz 1000000

format:
	@clang-format -i $$(git ls-files '*.cpp' '*.hpp')

clean:
	rm -rf build
