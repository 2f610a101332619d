# Checkerboard anti-aliasing: demo comparison at 16 spp on the sample scene, the
# renderer benchmark (bench/results/checkerboard.md + .json) and the samplers on
# generated held-out scenes (bench/results/checkerboard_heldout.md + .json).
CHECKERBOARD_DEMO := $(DEMO_OUT)/checkerboard

.PHONY: demo-checkerboard bench-checkerboard
DEMO_STEPS += demo-checkerboard
BENCH_STEPS += bench-checkerboard

demo-checkerboard: $(SETUP) $(CHECKERBOARD_SCENE)
	rm -rf $(CHECKERBOARD_DEMO)
	$(PY53) -m rank1_lattice checkerboard $(CHECKERBOARD_SCENE) --out $(CHECKERBOARD_DEMO) --spp 16 --json

bench-checkerboard: $(SETUP) $(CHECKERBOARD_SCENE)
	RANK1_CHECKERBOARD_SCENE=$(CHECKERBOARD_SCENE) $(PY53) bench/checkerboard_bench.py --out $(BENCH_OUT)

# The full comparison of paper Figure 12 (all samplers, N = 4..256, Cycles too) that
# docs/checkerboard-results.md quotes: bench/results/checkerboard_comparison/ (the reference is cached;
# --no-exr: the committed folder holds only the pictures and the numbers).
.PHONY: bench-checkerboard-comparison
BENCH_STEPS += bench-checkerboard-comparison
bench-checkerboard-comparison: $(SETUP) $(CHECKERBOARD_SCENE)
	rm -rf $(BENCH_OUT)/checkerboard_comparison
	$(PY53) -m rank1_lattice checkerboard $(CHECKERBOARD_SCENE) --out $(BENCH_OUT)/checkerboard_comparison --no-exr --json
