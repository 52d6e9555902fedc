# fieldsim — thin wrapper over CMake. The two commands that matter:
#   make run    build and start the main job
#   make test   install what is missing, build from scratch, run every test
# (plus sanitizer passes). See README.md.

BUILD      ?= build
JOBS       ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_ARGS ?=

.PHONY: all deps deps-test deps-bench build run test test-fast test-asan test-tsan test-safety bench soak soak-chunk soak-stop fuzz format clean

all: build

# What running needs (make run, make build); make test adds the test tools
# (chromium, clang, ...), make bench the plotting.
deps:
	@sh scripts/install-deps.sh run
deps-test:
	@sh scripts/install-deps.sh test
deps-bench:
	@sh scripts/install-deps.sh bench

build: deps
	@cmake -S . -B $(BUILD)/release -DCMAKE_BUILD_TYPE=Release $(CMAKE_ARGS) >/dev/null
	@cmake --build $(BUILD)/release -j $(JOBS)

# The main job: fieldsimd on its embedded default configuration (a forwarder
# and a shovel, DDS on domain 0 over loopback, the gateway when built).
# Ctrl-C stops it.
run: build
	$(BUILD)/release/server/fieldsimd

# Everything, from scratch, in its own build directories.
test: deps-test
	@rm -rf $(BUILD)/test $(BUILD)/asan $(BUILD)/tsan
	$(MAKE) --no-print-directory test-fast test-asan test-tsan

test-fast:
	cmake -S . -B $(BUILD)/test -DCMAKE_BUILD_TYPE=RelWithDebInfo $(CMAKE_ARGS) >/dev/null
	cmake --build $(BUILD)/test -j $(JOBS)
	cd $(BUILD)/test && ctest --output-on-failure -j $(JOBS)

# The unit tests again under AddressSanitizer + UBSan.
test-asan:
	cmake -S . -B $(BUILD)/asan -DCMAKE_BUILD_TYPE=Debug -DFS_SANITIZE=address,undefined $(CMAKE_ARGS) >/dev/null
	cmake --build $(BUILD)/asan -j $(JOBS)
	cd $(BUILD)/asan && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
		ctest --output-on-failure -j $(JOBS) -L unit

# The threaded tests under ThreadSanitizer (label "threaded").
test-tsan:
	cmake -S . -B $(BUILD)/tsan -DCMAKE_BUILD_TYPE=Debug -DFS_SANITIZE=thread $(CMAKE_ARGS) >/dev/null
	cmake --build $(BUILD)/tsan -j $(JOBS)
	cd $(BUILD)/tsan && TSAN_OPTIONS=halt_on_error=1 ctest --output-on-failure -L threaded

# Longer libFuzzer runs of the gateway's message parser and its dispatcher (FUZZ_SECONDS each, default 600).
FUZZ_SECONDS ?= 600
fuzz: deps-test
	cmake -S . -B $(BUILD)/fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFS_FUZZ_SECONDS=$(FUZZ_SECONDS) -DFS_FUZZ_DISPATCH_SECONDS=$(FUZZ_SECONDS) $(CMAKE_ARGS) >/dev/null
	cmake --build $(BUILD)/fuzz --target fuzz_proto_bin fuzz_dispatch_bin
	cd $(BUILD)/fuzz && ctest --output-on-failure -R 'gateway_fuzz_(proto|dispatch)'

# The whole hold matrix of tests/gateway/test_safety.py: the default run
# (ctest gateway_safety_*, in `make test`) skips the cases it lists as left out,
# each with why; this runs them too.
test-safety: build
	FS_SAFETY_FULL=1 /usr/bin/python3 tests/gateway/test_safety.py \
		--fieldsimd $(BUILD)/release/server/fieldsimd \
		--track $(BUILD)/release/clients/controllers/fieldsim-forwarder-track

# fieldsim-soak for SOAK_S seconds (default 30 minutes) against its own
# fieldsimd; the 2-minute version runs inside `make test` (ctest label
# "soak"). `make soak-chunk SOAK_S=1800` runs one chunk of a longer soak
# against one long-lived server instead, continuing one heap series
# (scripts/soak-chunks.sh; `make soak-stop` ends that server).
SOAK_S ?= 1800
soak: build
	$(BUILD)/release/clients/soak/fieldsim-soak --spawn $(BUILD)/release/server/fieldsimd \
		--duration $(SOAK_S) --report 60 --csv $(BUILD)/soak.csv --log-dir $(BUILD)

soak-chunk: build
	sh scripts/soak-chunks.sh $(BUILD)/release start
	sh scripts/soak-chunks.sh $(BUILD)/release chunk $(SOAK_S)

soak-stop:
	sh scripts/soak-chunks.sh $(BUILD)/release stop

# The benchmark set; rewrites docs/benchmarks.md and docs/img/.
bench: deps-bench build
	sh scripts/bench.sh $(BUILD)/release

format:
	find server clients tests -name '*.[ch]' | xargs clang-format -i

clean:
	rm -rf $(BUILD)
