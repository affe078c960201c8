# Two entry points for a fresh Debian machine: `make reproduce` and `make test`.
BUILD_DIR ?= build
ASAN_BUILD_DIR ?= build-asan
JOBS ?= $(shell nproc)

.PHONY: deps configure build test reproduce asan-test bench format format-check clean

deps:
	scripts/install-deps

configure: deps
	cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=Release

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

reproduce: build
	$(BUILD_DIR)/bin/armctl reproduce

# AddressSanitizer + UndefinedBehaviorSanitizer build of the library and its tests.
asan-test: deps
	cmake -S . -B $(ASAN_BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DARMCTL_SANITIZE=ON -DARMCTL_BUILD_BENCHMARKS=OFF
	cmake --build $(ASAN_BUILD_DIR) -j $(JOBS)
	ctest --test-dir $(ASAN_BUILD_DIR) --output-on-failure -j $(JOBS)

bench: build
	$(BUILD_DIR)/bin/armctl_bench --benchmark_repetitions=9 --benchmark_report_aggregates_only=true

format:
	git ls-files '*.cpp' '*.hpp' | xargs clang-format -i

# Fails when a tracked C++ file is not formatted as .clang-format says (CI runs it).
format-check: deps
	git ls-files '*.cpp' '*.hpp' '*.h' | xargs clang-format --dry-run --Werror

clean:
	rm -rf $(BUILD_DIR) $(ASAN_BUILD_DIR)
