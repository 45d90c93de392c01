# ThermoMap: the two commands a new user runs are `make demo` and `make test`. Both are idempotent.
BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)
DEMO_DIR ?= demo-data/campus-loop
CMAKE_FLAGS ?=
# ccache keys on paths relative to the folder that holds the checkout, so a fresh clone beside it (CI's, a
# second worktree) reuses the compilations of an earlier build on the same machine.
export CCACHE_BASEDIR ?= $(abspath $(CURDIR)/..)
# Debian's ROS 1 CMake configs and python3-rosbag need the system Python, not a user-installed one.
export PATH := /usr/bin:/bin:$(PATH)
# GUI tests need an X server; use a virtual one when none is given.
XRUN := $(if $(DISPLAY),,xvfb-run -a -s "-screen 0 1600x1000x24")

.PHONY: all deps configure build test demo bench package clean
all: build

deps:
	@packaging/install-deps.sh

$(BUILD_DIR)/build.ninja: CMakeLists.txt
	cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) $(CMAKE_FLAGS)

configure: deps $(BUILD_DIR)/build.ninja

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	cd $(BUILD_DIR) && $(XRUN) ctest --output-on-failure -j $(JOBS) --timeout 900

# The Debian package: build/package/thermomap_<version>_amd64.deb (docs/packaging.md).
package: build
	cd $(BUILD_DIR) && cpack -G DEB

bench: build
	@scripts/run-benchmarks.sh $(BUILD_DIR)

# The demo builds only the two programs it runs (the tests and benchmarks are more than half of a cold
# build's compile time); `make build` / `make test` build the rest.
demo: configure
	cmake --build $(BUILD_DIR) -j $(JOBS) --target thermomap thermomap-cli
	@scripts/demo.sh $(BUILD_DIR) $(DEMO_DIR)

clean:
	rm -rf $(BUILD_DIR)
