# Two entry points for a fresh Debian machine: `make reproduce` and `make test`.
BUILD_DIR ?= build
ASAN_BUILD_DIR ?= build-asan
JOBS ?= $(shell nproc)
# ON in CI (.ci/run): a compiler warning fails the release build.
WERROR ?= OFF

.PHONY: deps configure build test reproduce asan-build asan-test bench format format-check tidy clean

deps:
	scripts/install-deps

configure: deps
	cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=Release -DARMCTL_WERROR=$(WERROR)

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

reproduce: build
	$(BUILD_DIR)/bin/armctl reproduce

# AddressSanitizer + UndefinedBehaviorSanitizer build of the library and its tests (-O1, line
# tables, assertions kept: CMakeLists.txt).
asan-build: deps
	cmake -S . -B $(ASAN_BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DARMCTL_SANITIZE=ON -DARMCTL_BUILD_BENCHMARKS=OFF
	cmake --build $(ASAN_BUILD_DIR) -j $(JOBS)

asan-test: asan-build
	ctest --test-dir $(ASAN_BUILD_DIR) --output-on-failure -j $(JOBS)

bench: build
	$(BUILD_DIR)/bin/armctl_bench --benchmark_repetitions=9 --benchmark_report_aggregates_only=true

format:
	git ls-files '*.cpp' '*.hpp' '*.h' | xargs clang-format -i

# Fails when a tracked C++ file is not formatted as .clang-format says (CI runs it).
format-check: deps
	git ls-files '*.cpp' '*.hpp' '*.h' | xargs clang-format --dry-run --Werror

# clang-tidy (.clang-tidy) on every source of src/ and apps/, over the build's own translation
# units and compile commands (scripts/tidy: a unit unchanged since a clean run is skipped); any
# finding fails.
tidy: build
	scripts/tidy $(BUILD_DIR) --jobs $(JOBS)

clean:
	rm -rf $(BUILD_DIR) $(ASAN_BUILD_DIR)
