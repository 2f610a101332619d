# Exact core benchmark: bench/results/core.md and core.json (speed against error, speed targets);
# speed.md and speed.json (start-up, batch calls, the exact search at 2^61, fpylll).
.PHONY: bench-core
BENCH_STEPS += bench-core
bench-core: $(SETUP)
	$(PY53) bench/core_bench.py --out $(BENCH_OUT)
	$(PY53) bench/speed_bench.py --out $(BENCH_OUT)
