# skymbd: `make demo` and `make test` work on a fresh Debian 12 machine.
BUILD ?= build
JOBS ?= $(shell nproc)

.PHONY: all deps build demo test sanitize fuzz bench paper paper-run clean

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

# the tests again under AddressSanitizer and UBSan, built at -O1 -g1 (line tables: the reports'
# stacks keep file:line; -O2 -g took 2.3 x as long to compile, 58 of CI's 75 min in session 13)
# (the CLI runs against the references are left
# out, and the hostile-input campaign: about 25 min under the sanitizers, run by hand as
# docs/robustness.md says; the fuzzers run the reader under ASan and UBSan in `make fuzz`)
sanitize: deps
	cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" \
	  -DSKYMBD_SANITIZE=ON -DSKYMBD_BUILD_BENCH=OFF
	cmake --build build-asan -j $(JOBS)
	ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1 ctest --test-dir build-asan --output-on-failure -j $(JOBS) -E "Reference|hostile_inputs"

# libFuzzer (clang-14, ASan, UBSan; fuzz/README.md): the model reader and the option parser,
# FUZZ_TIME s each on a copy of the seed corpus in $(FUZZ_BUILD)/corpus (fuzz/corpus is only
# read); fails when either finds anything (crash, sanitizer report, leak, timeout, out of memory).
# The inputs at fault land in $(FUZZ_BUILD)/artifacts, the logs in $(FUZZ_BUILD)/logs.
FUZZ_BUILD ?= build-fuzz
FUZZ_TIME ?= 60
FUZZ_FLAGS ?= -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
fuzz: deps
	CC=clang-14 CXX=clang++-14 cmake -S . -B $(FUZZ_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g" -DSKYMBD_FUZZ=ON -DSKYMBD_BUILD_TESTS=OFF -DSKYMBD_BUILD_BENCH=OFF
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target model_reader_fuzz cli_options_fuzz
	@status=0; for t in model_reader cli_options; do \
	  rm -rf $(FUZZ_BUILD)/corpus/$$t $(FUZZ_BUILD)/artifacts/$$t; \
	  mkdir -p $(FUZZ_BUILD)/corpus/$$t $(FUZZ_BUILD)/artifacts/$$t $(FUZZ_BUILD)/logs; \
	  cp fuzz/corpus/$$t/* $(FUZZ_BUILD)/corpus/$$t/; \
	  dict=""; [ $$t = model_reader ] && dict="-dict=fuzz/model.dict"; \
	  echo "fuzz: $${t}_fuzz for $(FUZZ_TIME) s (log $(FUZZ_BUILD)/logs/$$t.log)"; \
	  if UBSAN_OPTIONS=print_stacktrace=1 $(FUZZ_BUILD)/bin/$${t}_fuzz -max_total_time=$(FUZZ_TIME) $(FUZZ_FLAGS) $$dict \
	       -artifact_prefix=$(FUZZ_BUILD)/artifacts/$$t/ $(FUZZ_BUILD)/corpus/$$t >$(FUZZ_BUILD)/logs/$$t.log 2>&1; then \
	    grep -E "^#[0-9]+[[:space:]]+DONE|^stat::(number_of_executed_units|average_exec_per_sec)" $(FUZZ_BUILD)/logs/$$t.log; \
	  else \
	    status=1; tail -n 60 $(FUZZ_BUILD)/logs/$$t.log; \
	    echo "fuzz: $${t}_fuzz FAILED, input(s): $$(ls $(FUZZ_BUILD)/artifacts/$$t)"; \
	  fi; \
	done; exit $$status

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
