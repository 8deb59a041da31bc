# unfurl top-level build. `make check` builds and runs every test, `make demo` runs the main job,
# `make bench` runs the benchmarks. Every target that needs Debian packages runs tools/bootstrap
# first (quiet when everything is installed). `make check SAN=1` builds with ASan+UBSan into
# build-san/.

SHELL := /bin/bash
.DEFAULT_GOAL := all

SAN ?= 0
ifeq ($(SAN),1)
  BUILD ?= build-san
  SANFLAGS := -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
  OPTFLAGS := -O1 -g
  HOTFLAGS :=
else
  BUILD ?= build
  SANFLAGS :=
  # Eigen's bounds assertions cost ~2x in the solver's small fixed-size kernels; the sanitizer
  # build keeps them. Our own assert()s stay on in both.
  OPTFLAGS := -O2 -g -DEIGEN_NO_DEBUG
  # The solver's inner loops: at -O3 g++ inlines Eigen's 2×2 and 3×2 products there, ~15% more
  # simulations per second on sim_bench's problems (an A/B run, 2026-12-21); the rest of the
  # tree compiles faster at -O2.
  HOTFLAGS := -O3
endif

# AVX2/FMA (x86-64-v3). Not -march=native: with AVX-512, g++ 12 raises -Werror=uninitialized
# inside its own avx512fintrin.h when compiling Eigen (GCC bug 105593). Code that wants AVX-512
# enables it per function.
ARCHFLAGS ?= -march=x86-64-v3 -mtune=native
JOBS ?= 2

CXX := g++
PKG_CFLAGS = $(patsubst -I%,-isystem %,$(shell pkg-config --cflags eigen3 opencv4 yaml-cpp 2>/dev/null))
PKG_LIBS = -lopencv_imgcodecs -lopencv_imgproc -lopencv_core $(shell pkg-config --libs yaml-cpp 2>/dev/null)
# libsdpa-dev ships only a static library; its link line is in the make.inc of the sdpa package.
SDPA_LIBS = $(shell sed -n 's/^SDPA_LIBS *= *//p' /usr/share/sdpa/make.inc 2>/dev/null)

CPPFLAGS := -Iinclude -isystem /usr/include/suitesparse -MMD -MP
CXXFLAGS := -std=c++20 $(OPTFLAGS) $(ARCHFLAGS) -fno-math-errno -Wall -Wextra -Werror -pthread \
            $(SANFLAGS)
LDFLAGS := -pthread $(SANFLAGS)
LDLIBS = $(PKG_LIBS) -lmujoco -lccd -lcholmod -lamd -lcolamd -lsuitesparseconfig $(SDPA_LIBS) -lgmp -lmpfr -lsystemd

# Modules in dependency order (a module may use only those before it); see docs/ARCHITECTURE.md.
MODULES := core garment sim vision align estimate robot plan hw world eval daemon

module_srcs = $(wildcard src/$(1)/*.cpp)
module_objs = $(patsubst src/%.cpp,$(BUILD)/obj/%.o,$(call module_srcs,$(1)))
LIBS := $(foreach m,$(MODULES),$(BUILD)/lib/libunfurl_$(m).a)
LINK_LIBS = -Wl,--start-group $(LIBS) -Wl,--end-group

TOOL_SRCS := $(wildcard tools/*.cpp)
TOOLS := $(patsubst tools/%.cpp,$(BUILD)/bin/%,$(TOOL_SRCS))
TEST_MODULES := $(patsubst tests/%/,%,$(wildcard tests/*/))
TEST_MODULES := $(filter-out data support,$(TEST_MODULES))
TESTS := $(foreach m,$(TEST_MODULES),$(BUILD)/tests/$(m)_test)
BENCH_SRCS := $(wildcard bench/*.cpp)
BENCHES := $(patsubst bench/%.cpp,$(BUILD)/bench/%,$(BENCH_SRCS))

.PHONY: all bootstrap check demo bench format format-check clean install
# Keep object files that only chained rules produce (tools, benchmarks).
.SECONDARY:
all: $(TOOLS)

bootstrap:
	@tools/bootstrap

# Objects depend on the compiler flags: changing them (SAN, ARCHFLAGS) rebuilds everything, so
# objects built with different ABIs (e.g. Eigen's alignment under AVX-512) never mix.
FLAGS_STAMP := $(BUILD)/.flags
CURRENT_FLAGS := $(CXX) $(CPPFLAGS) $(CXXFLAGS)
$(shell mkdir -p $(BUILD); [ "$$(cat $(FLAGS_STAMP) 2>/dev/null)" = "$(CURRENT_FLAGS)" ] || echo "$(CURRENT_FLAGS)" > $(FLAGS_STAMP))

# Everything compiled needs the packages; order-only so the stamp never forces a rebuild.
$(BUILD)/obj/%.o: src/%.cpp $(FLAGS_STAMP) | bootstrap
	@mkdir -p $(dir $@)
	$(CXX) $(CPPFLAGS) $(PKG_CFLAGS) $(CXXFLAGS) -c $< -o $@

$(BUILD)/obj/tools/%.o: tools/%.cpp $(FLAGS_STAMP) | bootstrap
	@mkdir -p $(dir $@)
	$(CXX) $(CPPFLAGS) $(PKG_CFLAGS) $(CXXFLAGS) -c $< -o $@

$(BUILD)/obj/tests/%.o: tests/%.cpp $(FLAGS_STAMP) | bootstrap
	@mkdir -p $(dir $@)
	$(CXX) $(CPPFLAGS) $(PKG_CFLAGS) $(CXXFLAGS) -c $< -o $@

$(BUILD)/obj/bench/%.o: bench/%.cpp $(FLAGS_STAMP) | bootstrap
	@mkdir -p $(dir $@)
	$(CXX) $(CPPFLAGS) $(PKG_CFLAGS) $(CXXFLAGS) -c $< -o $@

HOT_OBJS := $(BUILD)/obj/sim/ipm_solver.o $(BUILD)/obj/sim/block_cholesky.o
HOT_FLAGS_STAMP := $(BUILD)/.hotflags
$(shell [ -f $(HOT_FLAGS_STAMP) ] && [ "$$(cat $(HOT_FLAGS_STAMP))" = "$(HOTFLAGS)" ] || echo "$(HOTFLAGS)" > $(HOT_FLAGS_STAMP))
$(HOT_OBJS): CXXFLAGS += $(HOTFLAGS)
$(HOT_OBJS): $(HOT_FLAGS_STAMP)

define module_lib
$(BUILD)/lib/libunfurl_$(1).a: $(call module_objs,$(1))
	@mkdir -p $$(dir $$@)
	@rm -f $$@
	ar rcs $$@ $$^
endef
$(foreach m,$(MODULES),$(eval $(call module_lib,$(m))))

$(BUILD)/bin/%: $(BUILD)/obj/tools/%.o $(LIBS)
	@mkdir -p $(dir $@)
	$(CXX) $(LDFLAGS) $< $(LINK_LIBS) $(LDLIBS) -o $@

define test_bin
$(BUILD)/tests/$(1)_test: $(patsubst tests/%.cpp,$(BUILD)/obj/tests/%.o,$(wildcard tests/$(1)/*.cpp)) $(LIBS)
	@mkdir -p $$(dir $$@)
	$(CXX) $(LDFLAGS) $$(filter %.o,$$^) $(LINK_LIBS) $(LDLIBS) -lgmock -lgtest_main -lgtest -o $$@
endef
$(foreach m,$(TEST_MODULES),$(eval $(call test_bin,$(m))))

$(BUILD)/bench/%: $(BUILD)/obj/bench/%.o $(LIBS)
	@mkdir -p $(dir $@)
	$(CXX) $(LDFLAGS) $< $(LINK_LIBS) $(LDLIBS) -lbenchmark -o $@

# Tests see the tools they drive through UNFURL_BIN.
check: bootstrap
	@$(MAKE) --no-print-directory -j$(JOBS) $(TESTS) $(TOOLS)
	@UNFURL_SOURCE_DIR=$(CURDIR) UNFURL_BIN=$(abspath $(BUILD)/bin) OPENBLAS_NUM_THREADS=1 \
	  tools/run-tests $(TESTS)

demo: bootstrap
	@$(MAKE) --no-print-directory -j$(JOBS) $(TOOLS)
	@OPENBLAS_NUM_THREADS=1 $(BUILD)/bin/unfurl-demo --out out/demo

bench: bootstrap
	@$(MAKE) --no-print-directory -j$(JOBS) $(BENCHES) $(TOOLS)
	@UNFURL_BIN=$(abspath $(BUILD)/bin) OPENBLAS_NUM_THREADS=1 tools/run-bench $(BENCHES)

FORMAT_FILES = $(shell git ls-files '*.cpp' '*.hpp')
format:
	clang-format -i $(FORMAT_FILES)
format-check:
	clang-format --dry-run -Werror $(FORMAT_FILES)

PREFIX ?= /usr/local
SYSTEMD_UNIT_DIR ?= $(PREFIX)/lib/systemd/system
install: all
	install -d $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/share/unfurl/garments \
	  $(DESTDIR)$(PREFIX)/share/unfurl/firmware-config $(DESTDIR)$(PREFIX)/share/doc/unfurl \
	  $(DESTDIR)$(SYSTEMD_UNIT_DIR)
	install -m 0755 $(TOOLS) $(DESTDIR)$(PREFIX)/bin/
	cp -r garments/. $(DESTDIR)$(PREFIX)/share/unfurl/garments/
	install -m 0644 firmware-config/*.yaml firmware-config/*.md \
	  $(DESTDIR)$(PREFIX)/share/unfurl/firmware-config/
	install -m 0644 docs/control-protocol.md $(DESTDIR)$(PREFIX)/share/doc/unfurl/
	for unit in unfurld.service unfurld.socket; do \
	  sed 's|@PREFIX@|$(PREFIX)|g' service/$$unit > $(DESTDIR)$(SYSTEMD_UNIT_DIR)/$$unit; \
	  chmod 0644 $(DESTDIR)$(SYSTEMD_UNIT_DIR)/$$unit; \
	done

clean:
	rm -rf build build-san

-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)
