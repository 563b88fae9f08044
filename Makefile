# The README's two commands.
#   make demo   set up, build, and run `loopfield demo` on the built-in plume
#   make test   set up, build, and run every test (C++ via ctest, Python via pytest)
# and, for CI and before a release:
#   make fuzz   the libFuzzer targets (Clang, ASan, UBSan): every kept input, then 60 s of fuzzing each
BUILD_DIR ?= build
export LOOPFIELD_BUILD_DIR := $(BUILD_DIR)

.PHONY: demo test build fuzz
build:
	scripts/setup.sh

demo: build
	$(BUILD_DIR)/samples/cli/loopfield demo --out loopfield-demo

test:
	scripts/setup.sh --python
	scripts/test.sh

fuzz:
	scripts/fuzz.sh
