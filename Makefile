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

# The Debian 12 packages the build and tests need (OpenMP comes with g++;
# Open MPI's mpirun looks for an ssh agent even for ranks on this machine).
DEB_PACKAGES := cmake make g++ git jq libeigen3-dev libopenmesh-dev libfmt-dev libcli11-dev \
                nlohmann-json3-dev libbenchmark-dev libgtest-dev \
                libbenchmark-tools python3-scipy libembree-dev libstb-dev \
                libopenmpi-dev openmpi-bin openssh-client

.PHONY: help deps build test test-cluster fault-check test-sanitize fuzz deps-fuzz bench bench-compare experiments reproducibility deps-report clean

help:
	@echo "make deps         install missing Debian packages (apt-get; root or sudo)"
	@echo "make build        configure and build (Release) into $(BUILD)/"
	@echo "make test         build and run every test (CTest + GoogleTest)"
	@echo "make test-cluster the Slurm scripts of experiments/cluster/ on a one-node Slurm started here (minutes)"
	@echo "make fault-check  put each of a few deliberate faults into a copy of the tree, build, run the"
	@echo "                   suite, and print which tests caught each (tools/fault_check.sh; minutes)"
	@echo "make test-sanitize  the same under AddressSanitizer and UBSan, in $(SANITIZE_BUILD)/"
	@echo "make fuzz         libFuzzer on the scene and mesh loaders (clang), FUZZ_SECONDS each, in $(FUZZ_BUILD)/"
	@echo "make bench        run the Google Benchmark binary, JSON into results/bench/"
	@echo "make bench-compare BASE=REV  speed and accuracy of the working tree against REV; fails on a regression"
	@echo "make experiments  run every experiment, make the figures and tables, build paper/report.pdf"
	@echo "                   (QUICK=1: small sizes into results/quick/, minutes; FORCE=1: rerun everything)"
	@echo "make reproducibility  run the scaling sweep a second time and compare it with results/scaling"
	@echo "                   (each median inside the other run's interval? exponent intervals overlapping?)"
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

# make fault-check: does the suite catch a sign flip, a two-sided clamp, a
# loop bound, a wrong cutoff? Each fault in tools/fault_check.sh goes into a
# copy of the tree (.fault-check/), which is built and tested; a fault no
# test catches fails the target. Not part of `make test` (a build per fault).
fault-check: deps
	tools/fault_check.sh

# make test-sanitize: the whole suite built with ASan and UBSan (-O1 -g, with
# assertions: Eigen's index checks and _GLIBCXX_ASSERTIONS), in its own build
# folder. Any report stops the process (halt_on_error; UBSan does not
# recover), and a test whose process stops fails.
SANITIZE_BUILD ?= build-sanitize
SANITIZE_ENV   := ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:detect_stack_use_after_return=1:strict_string_checks=1:check_initialization_order=1 \
                  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1

test-sanitize: deps
	@cmake -S . -B $(SANITIZE_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo '-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g' \
	  -DRADFMM_SANITIZE=ON -DRADFMM_BUILD_BENCH=OFF $(CMAKE_ARGS) > $(SANITIZE_BUILD).configure.log 2>&1 \
	  || { cat $(SANITIZE_BUILD).configure.log; exit 1; }
	cmake --build $(SANITIZE_BUILD) -j $(JOBS)
	cd $(SANITIZE_BUILD) && $(SANITIZE_ENV) ctest --output-on-failure -j $(JOBS)

# make fuzz: libFuzzer targets on the scene and mesh loaders (fuzz/), built
# with clang, ASan and UBSan in $(FUZZ_BUILD)/, each run FUZZ_SECONDS on one
# core. New inputs go to $(FUZZ_BUILD)/corpus-<target>/ (the committed seeds
# in fuzz/corpus/ are only read); a crash is written to
# $(FUZZ_BUILD)/artifacts-<target>/ and fails the target. FUZZ_ARGS adds
# libFuzzer options.
FUZZ_BUILD    ?= build-fuzz
FUZZ_SECONDS  ?= 60
FUZZ_TARGETS  ?= scene mesh
FUZZ_ARGS     ?=
# clang and its libFuzzer/sanitizer runtimes; llvm for llvm-symbolizer
FUZZ_PACKAGES := clang libclang-rt-14-dev llvm

deps-fuzz:
	$(call install_missing,deps-fuzz,$(FUZZ_PACKAGES))

fuzz: deps deps-fuzz
	@cmake -S . -B $(FUZZ_BUILD) -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DRADFMM_FUZZ=ON $(CMAKE_ARGS) > $(FUZZ_BUILD).configure.log 2>&1 \
	  || { cat $(FUZZ_BUILD).configure.log; exit 1; }
	cmake --build $(FUZZ_BUILD) -j $(JOBS)
	@for t in $(FUZZ_TARGETS); do \
	  mkdir -p $(FUZZ_BUILD)/corpus-$$t $(FUZZ_BUILD)/artifacts-$$t; \
	  echo "make fuzz: fuzz_$$t for $(FUZZ_SECONDS) s"; \
	  $(FUZZ_BUILD)/fuzz_$$t $(FUZZ_BUILD)/corpus-$$t fuzz/corpus/$$t -dict=fuzz/$$t.dict \
	    -max_total_time=$(FUZZ_SECONDS) -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
	    -artifact_prefix=$(FUZZ_BUILD)/artifacts-$$t/ $(FUZZ_ARGS) 2> $(FUZZ_BUILD)/fuzz_$$t.log \
	    || { tail -60 $(FUZZ_BUILD)/fuzz_$$t.log; echo "make fuzz: fuzz_$$t found a crash: $(FUZZ_BUILD)/artifacts-$$t/" >&2; exit 1; }; \
	  grep -E '^stat::number_of_executed_units|^stat::new_units_added|^Done' $(FUZZ_BUILD)/fuzz_$$t.log; \
	done

# Benchmark JSON is kept by commit: results/bench/<commit>[-dirty].json, and
# each run's medians and counters are appended to results/bench/history.csv
# (tools/bench_history.sh; the report draws it across commits).
bench: build
	@mkdir -p results/bench
	@rev=$$(git rev-parse --short=12 HEAD); dirty=false; \
	git diff --quiet HEAD -- || { rev="$$rev-dirty"; dirty=true; }; \
	$(BUILD)/radfmm_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
	  --benchmark_out=results/bench/$$rev.json --benchmark_out_format=json && \
	echo "saved results/bench/$$rev.json" && \
	sh tools/bench_history.sh results/bench/$$rev.json results/bench/history.csv \
	  $$(git rev-parse --short=12 HEAD) $$dirty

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
EXPERIMENT_SCRIPTS := energy slow_convergence stability closed_forms visibility distributed
# gnuplot with the cairo PDF terminal, and the smallest TeX Live set that
# builds paper/report.tex (every file its build reads comes from these).
REPORT_PACKAGES := gnuplot-nox jq latexmk texlive-latex-base texlive-latex-recommended lmodern
EXP_MODE        := $(if $(filter 1,$(QUICK)),quick,full)
EXP_RESULTS     := results$(if $(filter 1,$(QUICK)),/quick)
# Every timing interval is floored by the drift between two earlier runs that
# the last make reproducibility measured (src/experiments/run_drift.hpp)
EXP_DRIFT       := $(wildcard results/reproducibility/summary.csv)
EXP_FLAGS       := $(if $(filter 1,$(QUICK)),--quick) $(if $(filter 1,$(FORCE)),--force) \
                   $(if $(EXP_DRIFT),--drift $(EXP_DRIFT))

deps-report:
	$(call install_missing,deps-report,$(REPORT_PACKAGES))

experiments: deps-report build
	@echo "make experiments: $(EXP_MODE) mode$(if $(filter 1,$(FORCE)), with FORCE=1), results in $(EXP_RESULTS)/"
	@start=$$(date +%s); failed=""; mkdir -p $(EXP_RESULTS); \
	echo "start $$(cat /proc/loadavg)" > $(EXP_RESULTS)/load.txt; \
	echo "started $$(date -u +%Y-%m-%dT%H:%M:%SZ)" >> $(EXP_RESULTS)/load.txt; \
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

# make test-cluster: experiments/cluster/'s job array, summary and MPI batch
# scripts on a one-node Slurm started locally and stopped again
# (tools/test_cluster.sh). Not part of `make test`: it starts daemons.
CLUSTER_PACKAGES := slurm-wlm munge
test-cluster: build
	$(call install_missing,test-cluster,$(CLUSTER_PACKAGES))
	sh tools/test_cluster.sh $(BUILD)

# make reproducibility: after make experiments, the scaling sweep again with
# the same binary, compared with the first (experiments/reproducibility.sh).
reproducibility: build
	bash experiments/reproducibility.sh results $(BUILD)

clean:
	rm -rf $(BUILD) $(BUILD).configure.log $(SANITIZE_BUILD) $(SANITIZE_BUILD).configure.log \
	  $(FUZZ_BUILD) $(FUZZ_BUILD).configure.log
