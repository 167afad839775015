# Entry points for users and CI. Everything heavy is in CMake; this file only
# sequences: install missing packages, configure, build, run.
BUILD      ?= build
FUZZ_BUILD ?= build-fuzz
JOBS       ?= $(shell nproc)
GENERATOR  := $(shell command -v ninja >/dev/null 2>&1 && echo "-G Ninja")
CMAKE_ARGS ?=

.PHONY: all deps configure build demo test unit-test fuzz-test fuzz bench install clean

all: build

deps:
	@scripts/install-deps

$(BUILD)/CMakeCache.txt: | deps
	cmake -S . -B $(BUILD) $(GENERATOR) -DCMAKE_BUILD_TYPE=RelWithDebInfo $(CMAKE_ARGS)

configure: $(BUILD)/CMakeCache.txt

build: deps configure
	cmake --build $(BUILD) -j $(JOBS)

demo: build
	@scripts/install-deps --demo
	scripts/demo $(BUILD)

unit-test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

$(FUZZ_BUILD)/CMakeCache.txt: | deps
	CC=clang CXX=clang++ cmake -S . -B $(FUZZ_BUILD) $(GENERATOR) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSHL_FUZZ=ON

fuzz-test: deps $(FUZZ_BUILD)/CMakeCache.txt
	cmake --build $(FUZZ_BUILD) -j $(JOBS)
	cd $(FUZZ_BUILD) && ctest --output-on-failure -j $(JOBS) --no-tests=ignore

# Exploratory fuzzing: a fresh random seed and FUZZ_SECONDS (default 300) per
# target; crashing inputs are left in build-fuzz/tests/fuzz/*/*_corpus/.
FUZZ_SECONDS ?= 300
fuzz: deps $(FUZZ_BUILD)/CMakeCache.txt
	cmake --build $(FUZZ_BUILD) -j $(JOBS)
	@for exe in $(FUZZ_BUILD)/tests/fuzz/*/fuzz_*; do \
	  [ -x "$$exe" ] && [ -f "$$exe" ] || continue; \
	  name=$$(basename $$exe); dir=$$(basename $$(dirname $$exe)); \
	  echo "== $$name: $(FUZZ_SECONDS) s, random seed"; \
	  SHL_FUZZ_SEED=0 SHL_FUZZ_RUNS=-1 SHL_FUZZ_SECONDS=$(FUZZ_SECONDS) \
	    cmake -DEXE=$$exe -DWORK=$${exe}_corpus -DSEED=tests/fuzz/$$dir/corpus \
	          -DSECONDS=$(FUZZ_SECONDS) -DRUNS=-1 -P cmake/run-fuzzer.cmake || exit 1; \
	done

# The whole suite: unit tests, regressions and fuzz-harness replays in the
# normal build, then every libFuzzer target for a bounded time and the
# shading-language unit tests under ASan/UBSan in the fuzz build.
test: unit-test fuzz-test

bench: build
	scripts/bench $(BUILD)

install: build
	cmake --install $(BUILD)

clean:
	rm -rf $(BUILD) $(FUZZ_BUILD)
