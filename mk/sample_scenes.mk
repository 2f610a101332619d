# The sample scenes are scripts (sample_scenes/build_*.py); each Blender builds
# its own .blend from them, in its own file format.  The demo and the benchmark
# use the bpy 5.3 build; tests build theirs on first use (tests/scenes.py),
# into the same folder, build/sample_scenes/<Blender>/.
$(CHECKERBOARD_SCENE): sample_scenes/build_checkerboard_scene.py $(VENV53)/.ready
	mkdir -p $(@D)
	$(PY53) sample_scenes/build_checkerboard_scene.py $@.partial.blend
	mv $@.partial.blend $@

.PHONY: sample-scenes
sample-scenes: $(CHECKERBOARD_SCENE)
