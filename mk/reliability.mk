# Reliability (issue 6): the C core under AddressSanitizer + UndefinedBehavior
# Sanitizer (the whole core test suite against an instrumented module), and a
# libFuzzer harness over every entry point of the C library (fuzz/fuzz_core.c).
# `make test` runs `sanitize` and `fuzz-short` (30 s, one worker); `make fuzz`
# is the long run: 30 minutes, one worker per core sharing one corpus (13.9
# million executions, 0 failures, on the 2-core machine: docs/results.md).
CLANG ?= clang
FUZZ_SECONDS ?= 1800
FUZZ_WORKERS ?= 2
FUZZ_SHORT_SECONDS ?= 30
FUZZ_DIR := build/fuzz
FUZZ_BIN := $(FUZZ_DIR)/fuzz_core
FUZZ_CORPUS := $(FUZZ_DIR)/corpus
FUZZ_SEEDS := fuzz/seeds
CORE_LIBRARY := $(filter-out core_c/src/module.c,$(wildcard core_c/src/*.c))
SANITIZERS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
ASAN_SITE := build/asan-site
# Python's own allocations at exit are not ours: leak checking stays off for
# the interpreter (the fuzzer, pure C, keeps it on).
SANITIZE_ENV = ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:halt_on_error=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 LD_PRELOAD=$$($(CLANG) -print-file-name=libclang_rt.asan-x86_64.so)

.PHONY: sanitize fuzz fuzz-short clang-toolchain
TEST_STEPS += sanitize fuzz-short

# clang from Debian when it is missing (a fresh machine).
clang-toolchain:
	@command -v $(CLANG) >/dev/null || { apt-get update -qq && apt-get install -y -qq clang >/dev/null; }

$(FUZZ_BIN): fuzz/fuzz_core.c $(CORE_LIBRARY) core_c/src/r1.h | clang-toolchain
	mkdir -p $(FUZZ_DIR)
	$(CLANG) -g -O1 -ffp-contract=off -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -Wall -Wextra \
	  -Icore_c/src fuzz/fuzz_core.c $(CORE_LIBRARY) -lm -o $@

# Runs the seeds, then mutates for the given time ($(1) seconds, $(2)
# workers that share the corpus folder and pick up each other's finds); any
# crash, sanitizer report, violated invariant, timeout (10 s per input) or
# 2 GiB of memory fails.  The last line sums the workers' executions.
define run_fuzz
	mkdir -p $(FUZZ_CORPUS)
	status=0; pids=; trap 'kill $$pids 2>/dev/null' INT TERM; \
	for w in $$(seq 1 $(2)); do \
	  $(FUZZ_BIN) -max_total_time=$(1) -max_len=128 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
	    -artifact_prefix=$(FUZZ_DIR)/ $(FUZZ_CORPUS) $(FUZZ_SEEDS) > $(FUZZ_DIR)/fuzz-$(1)s-$$w.log 2>&1 & pids="$$pids $$!"; \
	done; \
	for p in $$pids; do wait $$p || status=$$?; done; \
	grep -aE '^(stat::|#[0-9]+ +DONE|==[0-9]+==|SUMMARY|fuzz_core:|Test unit written)' $(FUZZ_DIR)/fuzz-$(1)s-*.log || true; \
	awk '/^stat::number_of_executed_units/ {n += $$2} END {printf "fuzz: %d executions in $(1) s by $(2) worker(s)\n", n}' \
	  $(FUZZ_DIR)/fuzz-$(1)s-*.log; \
	exit $$status
endef

fuzz: $(FUZZ_BIN)
	$(call run_fuzz,$(FUZZ_SECONDS),$(FUZZ_WORKERS))

fuzz-short: $(FUZZ_BIN)
	$(call run_fuzz,$(FUZZ_SHORT_SECONDS),1)

# The module built with ASan + UBSan into its own folder (the installed wheel
# is untouched), then the core tests run against it.
$(ASAN_SITE)/.built: $(CORE_SOURCES) | clang-toolchain $(VENV53)/.ready
	rm -rf $(ASAN_SITE) build/asan-build && mkdir -p $(ASAN_SITE)
	cp -r core_c build/asan-build && rm -rf build/asan-build/build build/asan-build/src/*.egg-info
	CC=$(CLANG) RANK1_CFLAGS="$(SANITIZERS) -g" $(PY53) -m pip install -q --no-deps --no-build-isolation \
	  --target $(ASAN_SITE) ./build/asan-build
	touch $@

# The core tests in two processes (two cores).  test_core_reproduce.py replays
# the paper's statistics (10^4 searches, ~6000 Korobov searches to 131072):
# the same C entry points as test_core_searches.py, but ~4 minutes under
# UBSan's overflow checks, so it runs only with SANITIZE_ALL=1.
SANITIZE_ALL ?=
SANITIZE_TESTS := $(sort $(if $(SANITIZE_ALL),$(wildcard tests/test_core_*.py),$(filter-out tests/test_core_reproduce.py,$(wildcard tests/test_core_*.py)))) \
  tests/test_threads.py tests/test_module_edges.py
SANITIZE_PYTEST = $(SANITIZE_ENV) PYTHONPATH=$(ASAN_SITE):. $(PY53) -m pytest -q -p no:cacheprovider

sanitize: $(ASAN_SITE)/.built
	$(SANITIZE_ENV) PYTHONPATH=$(ASAN_SITE):. $(PY53) -c "import rank1_lattice_core as c; assert c.__file__.startswith('$(abspath $(ASAN_SITE))'), c.__file__"
	status=0; \
	$(SANITIZE_PYTEST) $(wordlist 1,5,$(SANITIZE_TESTS)) > build/sanitize-1.log 2>&1 & first=$$!; \
	$(SANITIZE_PYTEST) $(wordlist 6,99,$(SANITIZE_TESTS)) > build/sanitize-2.log 2>&1 || status=1; \
	wait $$first || status=1; \
	tail -n 1 build/sanitize-1.log build/sanitize-2.log; \
	if grep -E 'ERROR: AddressSanitizer|runtime error:|LeakSanitizer|Sanitizer' build/sanitize-*.log; then status=1; fi; \
	exit $$status
