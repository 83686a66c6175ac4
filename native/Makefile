# Build liggghts-dust: the dust contact model (pair_gran_dust.cpp) and a driver, compiled
# against Debian's libliggghts-dev headers and linked with -lliggghts (no patched LIGGGHTS);
# and libdustgraph.so, the contact graph that dustcampaign.engine.contact_graph loads (plain C ABI).
# `make` rebuilds whenever a source or header here changes; `make clean` removes the build.
# OUT=DIR builds into DIR instead of here (`campaign engine build` does, from an installed package).

CXX ?= mpicxx
ifeq ($(origin CXX),default)
CXX := mpicxx
endif
LIGGGHTS_INC ?= /usr/include/liggghts
# optimisation flags may be overridden (make CXXFLAGS=...); the engine is built where it runs
CXXFLAGS ?= -O3 -march=native -fno-math-errno
# -ffp-contract=off: no fused multiply-adds, so that every compiled variant of the contact loop rounds
# the same (energy channels on or off give bit-identical forces: tests/test_force_regression.py)
DUST_FLAGS := -std=c++11 -fopenmp-simd -Wall -Wno-unused-parameter -ffp-contract=off -I$(LIGGGHTS_INC) -I.
LDLIBS := -lliggghts

OUT ?= .
SOURCES := main.cpp pair_gran_dust.cpp fix_dust_history.cpp fix_dust_nve_sphere.cpp compute_dust_fragments.cpp contact_graph.cpp
HEADERS := pair_gran_dust.h fix_dust_history.h fix_dust_nve_sphere.h dust_contact.h dust_submodels.h dust_channels.h compute_dust_fragments.h contact_graph.h
BUILD := $(OUT)/build
OBJECTS := $(SOURCES:%.cpp=$(BUILD)/%.o)
# the engine version string: a digest of the sources that make up the contact model
DUST_VERSION := $(shell cat $(SOURCES) $(HEADERS) Makefile | sha256sum | cut -c1-12)

all: $(OUT)/liggghts-dust $(OUT)/libdustgraph.so

$(OUT)/libdustgraph.so: contact_graph.cpp Makefile
	$(CXX) $(CXXFLAGS) -std=c++11 -Wall -fPIC -shared -o $@ contact_graph.cpp

$(OUT)/liggghts-dust: $(OBJECTS)
	$(CXX) $(CXXFLAGS) $(DUST_FLAGS) -o $@ $(OBJECTS) $(LDLIBS)

$(BUILD)/%.o: %.cpp $(HEADERS) Makefile | $(BUILD)
	$(CXX) $(CXXFLAGS) $(DUST_FLAGS) -DDUST_VERSION='"$(DUST_VERSION)"' -c $< -o $@

$(BUILD):
	mkdir -p $(BUILD)

clean:
	rm -rf $(BUILD) $(OUT)/liggghts-dust $(OUT)/libdustgraph.so

.PHONY: all clean
