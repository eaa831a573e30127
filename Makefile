# sintertwin: the two set-up commands of the README.
#   make run   installs missing Debian packages, builds in Release, runs the default plant forecast
#   make test  the same set-up, then the whole test suite (ctest)
# Further targets: make asan (ASan/UBSan build + tests), make bench (Google Benchmark), make clean.

BUILD     ?= build
ASAN_DIR  ?= build-asan
JOBS      ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_FLAGS ?=

.PHONY: all deps build run test asan bench clean

all: build

deps:
	@bash scripts/install-deps.sh

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DSINTERTWIN_WERROR=ON $(CMAKE_FLAGS)
	cmake --build $(BUILD) -j $(JOBS)

run: build
	./$(BUILD)/sintertwin run configs/plant/default.yaml --out results/default

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

asan: deps
	cmake -S . -B $(ASAN_DIR) -DCMAKE_BUILD_TYPE=Debug -DSINTERTWIN_SANITIZE=ON -DSINTERTWIN_WERROR=ON $(CMAKE_FLAGS)
	cmake --build $(ASAN_DIR) -j $(JOBS)
	cd $(ASAN_DIR) && ctest --output-on-failure -j $(JOBS)

bench: build
	./$(BUILD)/bench/sintertwin_bench --benchmark_min_time=0.5

clean:
	rm -rf $(BUILD) $(ASAN_DIR)
