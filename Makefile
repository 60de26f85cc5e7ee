# The two commands of the README: `make demo` and `make test`. Everything else is a helper.
# Each installs the Debian packages it needs (listed once, in .ci/debian-packages.txt), configures,
# builds and runs. Re-running is fast: packages are only installed when missing, builds are incremental.

SHELL := /bin/bash
JOBS ?= $(shell nproc)
BUILD ?= build
FUZZ_SECONDS ?= 60
CMAKE_COMMON := -G Ninja
PACKAGES_FILE := .ci/debian-packages.txt

.PHONY: demo test deps build release fuzz bench bench-session bench-chain bench-repeat bench-external format format-check clean

## demo: build the release binaries and run one whole simulated session (station run on config/demo.yaml).
demo: release
	@tools/demo.sh $(BUILD)/release

## test: build with AddressSanitizer + UBSan and run the whole ctest suite.
test: deps
	@[ -f $(BUILD)/asan/build.ninja ] || cmake -S . -B $(BUILD)/asan $(CMAKE_COMMON) -DSTATION_WERROR=ON \
	    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSTATION_SANITIZE=ON -DSTATION_BENCH=ON
	cmake --build $(BUILD)/asan -j$(JOBS)
	cd $(BUILD)/asan && ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1 \
	    ctest --output-on-failure -j$(JOBS) --timeout 600

## deps: install whatever Debian package of the list is missing (root or sudo needed then), and the npm
## packages of the viewer checks (tests/viewers, pinned by its package-lock.json).
deps:
	@tools/install-deps.sh $(PACKAGES_FILE)
	@command -v npm >/dev/null || tools/install-deps.sh <(printf 'nodejs\nnpm\n')
	@tools/install-viewers.sh

## release: optimised build used by the demo and the benchmarks. Warnings are errors in `make test`, not here:
## GCC 12 at -O3 raises false maybe-uninitialized/restrict warnings inside Eigen and libstdc++.
release: deps
	@[ -f $(BUILD)/release/build.ninja ] || cmake -S . -B $(BUILD)/release $(CMAKE_COMMON) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD)/release -j$(JOBS)

## fuzz: build the libFuzzer targets with clang and run each for FUZZ_SECONDS over its seed corpus.
fuzz: deps
	@[ -f $(BUILD)/fuzz/build.ninja ] || cmake -S . -B $(BUILD)/fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	    -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 -DSTATION_FUZZ=ON -DSTATION_TESTS=OFF -DSTATION_BENCH=OFF
	cmake --build $(BUILD)/fuzz -j$(JOBS) --target fuzzers
	@tools/run-fuzzers.sh $(BUILD)/fuzz $(FUZZ_SECONDS)

## bench: run the Google Benchmark binary (release build) and write $(BUILD)/bench.json.
bench: release
	$(BUILD)/release/tests/bench/station_bench --benchmark_out=$(BUILD)/bench.json --benchmark_out_format=json \
	    --benchmark_counters_tabular=true

## bench-session: whole simulated sessions stage by stage (tools/bench_session.py), $(BUILD)/session_bench.json.
bench-session: release
	tools/bench_session.py --station $(BUILD)/release/station/station --config config/demo.yaml --runs 3 \
	    --out $(BUILD)/session_bench.json

## bench-chain: whole sessions on the six MakeHuman bodies scored against the truth (tools/bench_chain.py),
## $(BUILD)/chain_bench.json; needs ../shared/data or STATION_DATA_DIR.
bench-chain: release
	tools/bench_chain.py --station $(BUILD)/release/station/station --config config/demo.yaml \
	    --out $(BUILD)/chain_bench.json

## bench-repeat: the six bodies again, turned by one degree either way and leaning one degree (tools/bench_repeat.py):
## how far each measurement and figure moves when a visitor stands a little differently, $(BUILD)/repeat_bench.json.
bench-repeat: release
	tools/bench_repeat.py --station $(BUILD)/release/station/station --config config/demo.yaml \
	    --out $(BUILD)/repeat_bench.json

## bench-external: scans not from the simulator (the five MakeHuman OBJs, Jin) fitted as a scanner's file alone
## (config/scan-only.yaml) and scored against the file (tools/bench_external.py), $(BUILD)/external_bench.json.
bench-external: release
	tools/bench_external.py --station $(BUILD)/release/station/station --config config/scan-only.yaml \
	    --out $(BUILD)/external_bench.json

## format: apply .clang-format to every C++ file; format-check: fail if any file is not formatted.
format:
	@git ls-files '*.h' '*.cpp' | xargs clang-format-14 -i
format-check:
	@git ls-files '*.h' '*.cpp' | xargs clang-format-14 --dry-run -Werror

clean:
	rm -rf $(BUILD)
