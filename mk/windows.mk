# Windows x64 under wine (tools/windows/, docs/platforms.md "Windows"): the
# core's tests in the MSVC build of CPython 3.13, and the Windows zip
# installed in the Windows bpy 5.3.0 module with every operator run.
# tools/windows/setup.sh makes wine's Python once, cached outside the clone.
# The two files under test, from `make wheels` and `make extension`.
WIN_CORE_WHEEL = $(CORE_WHEEL_windows-x64)
WIN_EXT_ZIP = $(EXT_ZIP_windows-x64)
WIN_PYTHON := tools/windows/python
# The Windows core wheel, unzipped: what the core tests import.
WIN_CORE_SITE := build/windows/core-site
# The core's own test files; none imports bpy.  Left out: test_core_progress.py
# (POSIX pseudo-terminals and signals) and the Blender and CLI-timing tests.
WIN_CORE_TESTS := $(addprefix tests/,test_core_oracle.py test_core_searches.py test_core_search_many.py \
	test_core_points.py test_core_sequences.py test_core_control.py test_core_hard_cases.py \
	test_core_mindist.py test_core_invariants.py test_core_anisotropic.py test_core_darts.py test_core_uv_locate.py test_core_placement.py test_core_tiles.py test_threads.py \
	test_pointset.py)

.PHONY: windows-setup test-windows test-windows-core test-windows-zip
windows-setup:
	tools/windows/setup.sh

$(WIN_CORE_SITE)/.stamp: $(WIN_CORE_WHEEL)
	rm -rf $(@D) && mkdir -p $(@D)
	python3 -m zipfile -e $< $(@D)
	touch $@

test-windows: test-windows-core test-windows-zip

test-windows-core: windows-setup $(WIN_CORE_SITE)/.stamp
	RANK1_WINDOWS_PATH=$(WIN_CORE_SITE) $(WIN_PYTHON) -m pytest -q $(WIN_CORE_TESTS)

# Driven from Linux: each behaviour one pytest test, the checks in wine.
test-windows-zip: windows-setup $(VENV53)/.ready $(WIN_EXT_ZIP)
	RANK1_WINDOWS_ZIP=$(CURDIR)/$(WIN_EXT_ZIP) $(PY53) -m pytest -q tests/windows

TEST_STEPS += test-windows
