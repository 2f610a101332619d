# Exact core benchmark: bench/results/core.md and core.json (speed against error, speed targets).
.PHONY: bench-core
BENCH_STEPS += bench-core
bench-core: $(SETUP)
	$(PY53) bench/core_bench.py --out $(BENCH_OUT)
