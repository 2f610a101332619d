# Rank-1 scatter (issue 12): quality and speed against Blender's Distribute
# Points on Faces (Random, Poisson Disk), and the rendered comparison
# (bench/results/scatter.md + .json + .png).
.PHONY: bench-scatter
BENCH_STEPS += bench-scatter

bench-scatter: $(SETUP)
	mkdir -p $(BENCH_OUT)
	$(PY53) bench/scatter_bench.py --out $(BENCH_OUT)
