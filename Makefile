# radfmm: the commands a user runs. `make help` lists them.
# Everything installs its own Debian packages first (`make deps`).

# OpenMP threads sleep rather than spin while they wait: on a shared machine
# spinning threads take the cores the working ones need, and an apply
# stalls for whole time slices (measured on 2 cores at load 6: a test
# took 6.9 s spinning, 0.84 s passive). Override with OMP_WAIT_POLICY=active.
export OMP_WAIT_POLICY ?= passive

BUILD      ?= build
JOBS       ?= $(shell nproc)
CMAKE_ARGS ?=
# PORTABLE=1 builds without -march=native.
ifeq ($(PORTABLE),1)
CMAKE_ARGS += -DRADFMM_PORTABLE=ON
endif

# The Debian 12 packages the build and tests need (OpenMP comes with g++).
DEB_PACKAGES := cmake make g++ git libeigen3-dev libopenmesh-dev libfmt-dev libcli11-dev \
                nlohmann-json3-dev libbenchmark-dev libgtest-dev \
                libbenchmark-tools python3-scipy libembree-dev libstb-dev

.PHONY: help deps build test bench bench-compare experiments deps-report clean

help:
	@echo "make deps         install missing Debian packages (apt-get; root or sudo)"
	@echo "make build        configure and build (Release) into $(BUILD)/"
	@echo "make test         build and run every test (CTest + GoogleTest)"
	@echo "make bench        run the Google Benchmark binary, JSON into results/bench/"
	@echo "make bench-compare BASE=REV  speed and accuracy of the working tree against REV; fails on a regression"
	@echo "make experiments  run every experiment, make the figures and tables, build paper/report.pdf"
	@echo "                   (QUICK=1: small sizes into results/quick/, minutes; FORCE=1: rerun everything)"
	@echo "make deps-report  install missing Debian packages of the report (gnuplot, TeX Live)"
	@echo "make clean        remove $(BUILD)/"

# Installs those of the Debian packages $(2) that are missing, as target $(1):
# idempotent and quiet when everything is present.
define install_missing
	@missing=""; for p in $(2); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q 'ok installed' || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "make $(1): installing$$missing"; \
	  if [ "$$(id -u)" -eq 0 ]; then sudo=""; else sudo="sudo"; fi; \
	  $$sudo apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $$sudo apt-get install -y -qq --no-install-recommends $$missing; \
	fi
endef

deps:
	$(call install_missing,deps,$(DEB_PACKAGES))

build: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_ARGS) > $(BUILD).configure.log 2>&1 \
	  || { cat $(BUILD).configure.log; exit 1; }
	cmake --build $(BUILD) -j $(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# Benchmark JSON is kept by commit: results/bench/<commit>[-dirty].json.
bench: build
	@mkdir -p results/bench
	@rev=$$(git rev-parse --short=12 HEAD); \
	git diff --quiet HEAD -- || rev="$$rev-dirty"; \
	$(BUILD)/radfmm_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
	  --benchmark_out=results/bench/$$rev.json --benchmark_out_format=json; \
	echo "saved results/bench/$$rev.json"

# Regression gate: REV (built in a git worktree) against the working tree's
# build, run interleaved; compare.py reports, radfmm_bench_gate decides
# (tools/bench_compare.sh, README "Regression tracking"). Fails when a median
# real time is more than THRESHOLD slower with U-test p < ALPHA, or an
# *error* counter grows beyond base * (1 + ERR_RTOL) + ERR_ATOL
# (tools/bench_gate.cpp says why 5% and 1e-6).
BASE        ?=
FILTER      ?= ^directFloat/8000/1/|/5000/
ROUNDS      ?= 5
REPETITIONS ?= 3
MIN_TIME    ?= 0.25
THRESHOLD   ?= 0.10
ALPHA       ?= 0.05
ERR_RTOL    ?= 0.05
ERR_ATOL    ?= 1e-6

bench-compare: deps
	@BASE='$(BASE)' BUILD='$(BUILD)' JOBS='$(JOBS)' CMAKE_ARGS='$(CMAKE_ARGS)' FILTER='$(FILTER)' \
	  ROUNDS='$(ROUNDS)' REPETITIONS='$(REPETITIONS)' MIN_TIME='$(MIN_TIME)' THRESHOLD='$(THRESHOLD)' \
	  ALPHA='$(ALPHA)' ERR_RTOL='$(ERR_RTOL)' ERR_ATOL='$(ERR_ATOL)' sh tools/bench_compare.sh

# make experiments: the experiment files, scaling first (the error
# figures come from it too), the timing fits, every figure and table and
# paper/report.pdf (experiments/report/build.sh). QUICK=1 runs each file's
# quick sizes into results/quick/; FORCE=1 reruns configurations whose
# results exist for this commit. Failed configurations still get a report
# (marked there), then the target fails.
EXPERIMENTS     := scaling ablation tradeoff threads converged form_factor
# Scripts run after them, each as `experiments/NAME.sh RESULTS MODE BUILD`.
EXPERIMENT_SCRIPTS := energy slow_convergence stability
# gnuplot with the cairo PDF terminal, and the smallest TeX Live set that
# builds paper/report.tex (every file its build reads comes from these).
REPORT_PACKAGES := gnuplot-nox jq latexmk texlive-latex-base texlive-latex-recommended lmodern
EXP_MODE        := $(if $(filter 1,$(QUICK)),quick,full)
EXP_RESULTS     := results$(if $(filter 1,$(QUICK)),/quick)
EXP_FLAGS       := $(if $(filter 1,$(QUICK)),--quick) $(if $(filter 1,$(FORCE)),--force)

deps-report:
	$(call install_missing,deps-report,$(REPORT_PACKAGES))

experiments: deps-report build
	@echo "make experiments: $(EXP_MODE) mode$(if $(filter 1,$(FORCE)), with FORCE=1), results in $(EXP_RESULTS)/"
	@start=$$(date +%s); failed=""; mkdir -p $(EXP_RESULTS); \
	echo "start $$(cat /proc/loadavg)" > $(EXP_RESULTS)/load.txt; \
	for e in $(EXPERIMENTS); do \
	  $(BUILD)/radfmm run experiments/$$e.json $(EXP_FLAGS) || failed="$$failed $$e"; \
	done; \
	for s in $(EXPERIMENT_SCRIPTS); do \
	  FORCE='$(FORCE)' bash experiments/$$s.sh $(EXP_RESULTS) $(EXP_MODE) $(BUILD) || failed="$$failed $$s"; \
	done; \
	echo "end $$(cat /proc/loadavg)" >> $(EXP_RESULTS)/load.txt; \
	bash experiments/report/build.sh $(EXP_RESULTS) $(EXP_MODE) $(BUILD) || exit 1; \
	echo "make experiments: $(EXP_MODE) mode done in $$(($$(date +%s) - start)) s (runs and report): paper/report.pdf"; \
	if [ -n "$$failed" ]; then echo "make experiments: configurations failed in:$$failed (FAILED lines above)" >&2; exit 1; fi

clean:
	rm -rf $(BUILD) $(BUILD).configure.log
