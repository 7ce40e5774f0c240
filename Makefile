# skymbd: `make demo` and `make test` work on a fresh Debian 12 machine.
BUILD ?= build
JOBS ?= $(shell nproc)

.PHONY: all deps build demo test sanitize bench paper paper-run clean

all: build

deps:
	@bash scripts/install-deps.sh

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD) -j $(JOBS)

demo: build
	@bash scripts/demo.sh $(BUILD)

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

# the tests again under AddressSanitizer and UBSan (the CLI runs against the references are left out)
sanitize: deps
	cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSKYMBD_SANITIZE=ON -DSKYMBD_BUILD_BENCH=OFF
	cmake --build build-asan -j $(JOBS)
	ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1 ctest --test-dir build-asan --output-on-failure -j $(JOBS) -E "Reference"

bench: build
	$(BUILD)/bin/skymbd_bench --benchmark_min_time=0.2

# the paper's figures and tables (docs/paper/README.md and PNGs): builds $(BUILD), the Simbody program in
# $(BUILD)/validation (its own CMake project, no NDEBUG), then runs paper/paper.py; prints the total time
paper:
	@start=$$(date +%s); PAPER_START=$$start $(MAKE) --no-print-directory paper-run && \
	  echo "make paper: total $$(( $$(date +%s) - start )) s ($$(nproc) cores)"

paper-run: build
	cmake -S validation -B $(BUILD)/validation
	cmake --build $(BUILD)/validation
	/usr/bin/python3 paper/paper.py --build $(BUILD) --out docs/paper

clean:
	rm -rf $(BUILD) build-asan
