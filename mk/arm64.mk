# Linux arm64, run here through qemu-user in a Debian trixie arm64 chroot
# (tools/realblender/make_chroot.sh with RANK1_CHROOT_ARCH=arm64, cached
# outside the clone): the core's tests under the chroot's python3 (3.13) with
# the arm64 core wheel, then the linux_arm64 zip installed into Debian's arm64
# Blender 4.3 and every operator run headless (tests/arm64/).
ARM64_CHROOT := /var/cache/rank1-lattice/trixie-arm64
ARM64_RUN := RANK1_ARM64_CHROOT=$(ARM64_CHROOT) $(CURDIR)/tools/arm64/run
# The two files under test, from `make wheels` and `make extension` (mk/cross.mk, mk/extension.mk).
ARM64_CORE_WHEEL = $(CORE_WHEEL_linux-arm64)
ARM64_EXT_ZIP = $(EXT_ZIP_linux-arm64)
ARM64_SITE := build/arm64/site
# This fragment is read before mk/extension.mk: its prerequisites name that
# file's variables with $$ so that they are expanded when the rules run.
.SECONDEXPANSION:
# The core's tests, a few of each kind: the oracle comparisons, the batch API
# with 1 against 2 threads, the exact search on 1, 2, 3 and 8 threads, cancel,
# lattice and sequence points, sequences and bad input, and the dart throw
# against numpy bit for bit (arm64 has fused multiply-adds that the build
# must not use there).  Python runs about 20
# times slower emulated (and this machine is shared), so the rest of these
# files runs natively only (docs/platforms.md, "Linux arm64").
ARM64_CORE_TESTS ?= $(addprefix tests/test_core_search_many.py::test_,small_n_equal_the_oracle \
	  threads_do_not_change_the_batch cancel_stops_the_batch_and_progress_counts_items bad_n_is_named_by_its_index) \
	tests/test_core_speed_paths.py::test_threads_do_not_change_the_answer \
	$(addprefix tests/test_threads.py::test_,cancel_stops_a_search_that_would_take_years cancelled_control_stops_before_work) \
	tests/test_core_control.py \
	$(addprefix tests/test_core_points.py::test_,lattice_points_are_the_exactly_rounded_fractions \
	  sequence_points_beyond_2_53_are_correctly_rounded bad_sequence_point_parameters) \
	$(addprefix tests/test_core_sequences.py::test_,table_1_first_approach table_1_second_approach bad_sequence_parameters) \
	$(addprefix tests/test_core_hard_cases.py::test_,tiny_n_every_method_equals_oracle exact_search_at_2_31_minus_1 \
	  n_outside_the_signed_64_bit_range_is_a_parameter_error bad_search_parameters_are_rejected) \
	tests/test_core_searches.py::test_exact_equals_oracle_exhaustive_for_random_n_up_to_4000 \
	tests/test_core_darts.py::test_c_dart_throw_equals_the_numpy_reference \
	tests/test_core_uv_locate.py \
	tests/test_core_placement.py \
	tests/test_core_tiles.py

.PHONY: arm64-chroot arm64-remove test-arm64 test-arm64-core test-arm64-blender
arm64-chroot:
	@RANK1_CHROOT_ARCH=arm64 RANK1_CHROOT=$(ARM64_CHROOT) tools/realblender/make_chroot.sh

# Unmounts the bind mounts before deleting: never `rm -rf` the chroot by hand.
arm64-remove:
	RANK1_CHROOT_ARCH=arm64 RANK1_CHROOT=$(ARM64_CHROOT) tools/realblender/make_chroot.sh --remove

$(ARM64_SITE)/.stamp: $$(ARM64_CORE_WHEEL)
	rm -rf $(@D) && mkdir -p $(@D)
	$(PY53) -m zipfile -e $(ARM64_CORE_WHEEL) $(@D)
	touch $@

test-arm64: test-arm64-core test-arm64-blender

test-arm64-core: $(ARM64_SITE)/.stamp arm64-chroot
	$(ARM64_RUN) env PYTHONPATH=$(CURDIR):$(CURDIR)/tests:$(CURDIR)/$(ARM64_SITE) /usr/bin/python3 -m pytest -q $(ARM64_CORE_TESTS)

test-arm64-blender: $(VENV53)/.ready $$(ARM64_EXT_ZIP) arm64-chroot
	RANK1_BLENDER=$(CURDIR)/tools/arm64/blender RANK1_EXTENSION_ZIP=$(CURDIR)/$(ARM64_EXT_ZIP) \
	  $(PY53) -m pytest -q tests/arm64/test_arm64_blender.py

TEST_STEPS += test-arm64
