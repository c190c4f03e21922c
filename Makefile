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
# `make test`). The Python module and its tests are not built there (an ASan-instrumented
# extension needs libasan preloaded into the interpreter; CMakeLists.txt, LIQUEFY_SANITIZE).
# The two tests that interrupt a run through `timeout -s INT` after a fixed time
# (*CtrlCThroughTimeout*) are left out: an instrumented liquefy is still starting when the signal
# comes, so they would test the start-up time; the ci build runs them. The preset sets
# ASAN_OPTIONS alloc_dealloc_mismatch=0: built by GCC 12, libstdc++'s std::stable_sort releases
# its temporary buffer (operator new(nothrow), stl_tempbuf.h) where ASan sees a free, and reports
# "operator new vs free" in every caller of stable_sort; no allocation of ours is involved.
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
