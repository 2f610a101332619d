# Lattice textures (issue 4): demo bakes of the wood grain at 16384 points in
# every mode with the comparison picture and MSE table; the Figure 13/14
# benchmark (bench/results/texture.md + .json, plots, crop sheets, speed).
TEXTURE_DEMO := $(DEMO_OUT)/texture
TEXTURE_SOURCE := sample_scenes/wood/wood.png
TEXTURE_MODES := paper tensor fit

.PHONY: demo-texture bench-texture sample-wood
DEMO_STEPS += demo-texture
BENCH_STEPS += bench-texture

demo-texture: $(SETUP)
	rm -rf $(TEXTURE_DEMO) && mkdir -p $(TEXTURE_DEMO)
	for mode in $(TEXTURE_MODES); do \
	  $(PY53) -m rank1_lattice bake $(TEXTURE_SOURCE) --n 16384 --mode $$mode \
	    --out $(TEXTURE_DEMO)/wood_$$mode.exr --reconstruct $(TEXTURE_DEMO)/wood_$${mode}_reconstruction.exr \
	    --json > $(TEXTURE_DEMO)/wood_$$mode.json; \
	done
	$(PY53) -c "import sys; from rank1_lattice.texture.compare import demo; print(demo(sys.argv[1]))" $(TEXTURE_DEMO)

bench-texture: $(SETUP)
	mkdir -p $(BENCH_OUT)
	$(PY53) bench/texture_bench.py --out $(BENCH_OUT)

# Re-bake the wood-grain sample with Cycles (bpy 5.3); the committed wood.png came from this.
sample-wood: $(VENV53)/.ready
	$(PY53) sample_scenes/wood/make_wood.py sample_scenes/wood/wood.png
