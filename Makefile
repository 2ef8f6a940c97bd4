# apparatus: the everyday commands. Everything goes through CMake presets (CMakePresets.json).
#   make demo        install dependencies, build, run the main job end to end
#   make test        install dependencies, build, run the whole test suite through CTest
#   make bench       build and run the benchmarks (they print figures with their baselines)
#   make test-asan   the test suite under AddressSanitizer + UndefinedBehaviorSanitizer
#   make test-tsan   the test suite under ThreadSanitizer (builds an instrumented oneTBB first)
#   make test-cluster  SLURM and munge installed, a local cluster runs a sharded generation
#   make fuzz        every libFuzzer target for FUZZ_SECONDS each (bench/fuzz; findings fail it)
#   make lint        cppcheck and clang-tidy over our code (scripts/lint; findings fail it)
#   make clean       remove build/ and out/
PRESET ?= release
BUILD := build/$(PRESET)
JOBS ?= $(shell nproc)
# Seconds per fuzz target for `make fuzz` (docs/reliability.md quotes longer runs).
FUZZ_SECONDS ?= 30

.PHONY: all deps build demo test bench test-asan test-tsan test-cluster fuzz lint clean

all: build

deps:
	@scripts/install-deps

$(BUILD)/build.ninja:
	cmake --preset $(PRESET)

build: deps $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS)

# The demo needs only the program: no test or benchmark executables.
demo: deps $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS) --target apparatus
	@scripts/demo $(BUILD)

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS) --timeout 1200

bench:
	@scripts/install-deps --bench
	@$(MAKE) --no-print-directory build
	@scripts/run-bench $(BUILD)

test-asan:
	@$(MAKE) --no-print-directory test PRESET=asan

test-tsan: deps
	@scripts/build-tsan-tbb
	@$(MAKE) --no-print-directory test PRESET=tsan

test-cluster:
	@scripts/install-deps --cluster
	@$(MAKE) --no-print-directory build
	tests/cluster/slurm-test $(BUILD)/apparatus

fuzz:
	@scripts/install-deps --fuzz
	@bench/fuzz $(FUZZ_SECONDS)

lint:
	@scripts/install-deps --lint
	@$(MAKE) --no-print-directory $(BUILD)/build.ninja
	@scripts/lint $(BUILD)

clean:
	rm -rf build out
