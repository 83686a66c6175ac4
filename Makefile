# dustcampaign: every command a user or CI needs. `make help` lists them.
SHELL := /bin/bash
PYTHON ?= python3
PIP ?= $(PYTHON) -m pip
APT_PACKAGES := liggghts libliggghts-dev libopenmpi-dev openmpi-bin g++ make
# for OVITO (the [snapshot] extra: `campaign snapshot` renders spheres headless with its Tachyon renderer);
# best effort: without them, or without OVITO, `campaign snapshot` draws with matplotlib
SNAPSHOT_APT_PACKAGES := libvulkan1 mesa-vulkan-drivers libegl1 libgl1 libopengl0 libfontconfig1 libxkbcommon0 libglib2.0-0
SETUP_STAMP := .setup.stamp
STORE ?= store
PYTEST_ARGS ?=
# the readings scored by `make identify` (benchmarks/identification_plan.py); IDENTIFY_ARGS=--dry-run prints
# the runs and core-hours of each, --only STATEMENTS runs a part (the table shows what is done)
IDENTIFY_CANDIDATES ?= default,kinetic,cdt-static,cdt-kinetic,static-sliding-kinetic-torques,history,critical,stiffness-identified,history-stiffness-identified,cdt-static-sliding-identified
IDENTIFY_ARGS ?=

.PHONY: help setup native test test-fast smoke figures report bench identify paper reduced scaling clean

help:
	@echo "make smoke    set up, build the engine, run a tiny campaign end to end"
	@echo "make test     set up, build the engine, run the whole test suite"
	@echo "make setup    install Debian packages (when missing) and the Python package"
	@echo "make native   build native/liggghts-dust and libdustgraph.so (campaign engine build)"
	@echo "make figures  regenerate every figure and table of every campaign in the store (figures/)"
	@echo "make report   regenerate results/REPORT.md and results/report/ from the run records in results/ (no store, no engine)"
	@echo "make scaling  run campaigns/scaling.yaml (160 small runs, under an hour on 2 cores), then make figures"
	@echo "make bench    run the benchmarks (prints ratios)"
	@echo "make identify score each reading of the paper's model against every statement of the paper, in \$$(STORE), resumable (about 70 core-hours; IDENTIFY_ARGS=--dry-run: the estimate)"
	@echo "make reduced  run the reduced campaign (N = 400/800/1200, under an hour on 2 cores), then make figures"
	@echo "make paper    run the paper's full campaign (450 runs; see campaign run --dry-run)"

$(SETUP_STAMP): pyproject.toml
	@missing=""; for p in $(APT_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  SUDO=""; [ "$$(id -u)" -ne 0 ] && SUDO=sudo; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing >/dev/null; \
	fi
	@missing=""; for p in $(SNAPSHOT_APT_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages for OVITO (optional):$$missing"; \
	  SUDO=""; [ "$$(id -u)" -ne 0 ] && SUDO=sudo; \
	  { $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing >/dev/null; } \
	    || echo "warning: could not install$$missing; campaign snapshot will draw with matplotlib"; \
	fi
	$(PIP) install -q -e '.[dev,dask,slurm]'
	@$(PIP) install -q -e '.[dev,dask,slurm,snapshot]' \
	  || echo "warning: OVITO (the [snapshot] extra) did not install; campaign snapshot will draw with matplotlib"
	@touch $@

setup: $(SETUP_STAMP)

# with this checkout's package (PYTHONPATH=src): builds into native/, or into $DUSTCAMPAIGN_ENGINE when set
native: setup
	PYTHONPATH=src $(PYTHON) -m dustcampaign engine build

test: native
	$(PYTHON) -m pytest $(PYTEST_ARGS)

test-fast: setup
	$(PYTHON) -m pytest -m "not engine and not slow" $(PYTEST_ARGS)

smoke: native
	campaign run campaigns/smoke.yaml --store $(STORE)
	campaign status --store $(STORE) --json
	campaign table --store $(STORE)
	campaign figures --store $(STORE) --campaign smoke --output figures --samples 20

figures: setup
	campaign figures --store $(STORE) --output figures

report: setup
	PYTHONPATH=src $(PYTHON) -m dustcampaign report --records results --output results/REPORT.md

bench: native
	$(PYTHON) benchmarks/engine_throughput.py
	$(PYTHON) benchmarks/aggregate_build.py
	$(PYTHON) benchmarks/campaign_scaling.py
	$(PYTHON) benchmarks/analysis_speed.py
	$(PYTHON) benchmarks/speed_vs_error.py
	$(PYTHON) benchmarks/sticking_threshold.py

identify: native
	$(PYTHON) benchmarks/model_identification.py --store $(STORE) --candidates $(IDENTIFY_CANDIDATES) $(IDENTIFY_ARGS)

paper: native
	campaign run campaigns/paper.yaml --store $(STORE)

scaling: native
	campaign run campaigns/scaling.yaml --store $(STORE)
	$(MAKE) figures

reduced: native
	campaign run campaigns/reduced.yaml --store $(STORE)
	$(MAKE) figures

clean:
	rm -f $(SETUP_STAMP)
	$(MAKE) -C native clean
