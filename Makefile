# radfmm: the commands a user runs. `make help` lists them.
# Everything installs its own Debian packages first (`make deps`).

BUILD      ?= build
JOBS       ?= $(shell nproc)
CMAKE_ARGS ?=
# PORTABLE=1 builds without -march=native.
ifeq ($(PORTABLE),1)
CMAKE_ARGS += -DRADFMM_PORTABLE=ON
endif

# The Debian 12 packages the build and tests need (OpenMP comes with g++).
DEB_PACKAGES := cmake make g++ git libeigen3-dev libopenmesh-dev libfmt-dev libcli11-dev \
                nlohmann-json3-dev libbenchmark-dev libgtest-dev

.PHONY: help deps build test bench experiments clean

help:
	@echo "make deps         install missing Debian packages (apt-get; root or sudo)"
	@echo "make build        configure and build (Release) into $(BUILD)/"
	@echo "make test         build and run every test (CTest + GoogleTest)"
	@echo "make bench        run the Google Benchmark binary, JSON into results/bench/"
	@echo "make experiments  regenerate every figure and table (not there yet: issue 5)"
	@echo "make clean        remove $(BUILD)/"

# Idempotent and quiet when everything is present.
deps:
	@missing=""; for p in $(DEB_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q 'ok installed' || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "make deps: installing$$missing"; \
	  if [ "$$(id -u)" -eq 0 ]; then sudo=""; else sudo="sudo"; fi; \
	  $$sudo apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $$sudo apt-get install -y -qq --no-install-recommends $$missing; \
	fi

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

experiments:
	@echo "make experiments: the experiment runner, figures and report arrive with issue 5;"
	@echo "until then use build/radfmm solve (see README.md)."
	@exit 2

clean:
	rm -rf $(BUILD) $(BUILD).configure.log
