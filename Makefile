# Blot: build, run and test. Every target installs missing Debian packages first.
#   make run    build and run the main job (summarise, evaluate and mesh bundled scenes into out/)
#   make test   build and run every test, once more under ASan+UBSan, plus a bounded fuzz run
#   make bench  build and run the benchmarks (JSON to build/bench-*.json)
JOBS      ?= 2
BUILD     ?= build
ASAN      ?= build-asan
FUZZBUILD ?= build-fuzz
FUZZ_SECONDS ?= 45
CMAKE     := cmake -G Ninja
# ccache (the compiler launcher where installed) shares its cache between checkouts: paths
# below this folder are hashed relative to it.
export CCACHE_BASEDIR := $(CURDIR)

.PHONY: deps build run test test-release test-asan fuzz bench clean

deps:
	./scripts/install-deps.sh

build: deps
	$(CMAKE) -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD) -j $(JOBS)

run: build
	./$(BUILD)/app/blot info scenes/gremlin.json
	./$(BUILD)/app/blot eval scenes/jug.json 0 -1.4 0
	mkdir -p out
	./$(BUILD)/app/blot mesh scenes/gremlin.json -o out/gremlin.glb --resolution 256 --check
	./$(BUILD)/app/blot mesh scenes/jug.json -o out/jug.ply --check
	./$(BUILD)/app/blot vdb scenes/jug.json -o out/jug.vdb
	./$(BUILD)/app/blot sketch scenes/strokes/dog.json -o out/dog.json
	./$(BUILD)/app/blot mesh out/dog.json -o out/dog.glb --check
	./$(BUILD)/app/blot render scenes/gremlin.json -o out/gremlin.png --resolution 256
	./$(BUILD)/app/blot render out/dog.json -o out/dog.png --width 480 --height 300
	./$(BUILD)/app/blot render scenes/jug.json -o out/jug.png --exact --width 320 --height 240
	./$(BUILD)/app/blot ink scenes/jug.json -o out/jug.svg
	./$(BUILD)/app/blot ink scenes/python/steam_train.py -o out/train.svg
	./$(BUILD)/app/blot sketch scenes/relief/cat_mask.strokes.json -o out/cat_mask.json
	./$(BUILD)/app/blot ink out/cat_mask.json -o out/cat_mask.svg
	@echo "run: meshes, a VDB level set, sketched scenes and renders and pen-and-ink drawings written to out/ (gremlin.glb, jug.ply, jug.vdb, dog.json, dog.glb, gremlin.png, dog.png, jug.png, jug.svg, train.svg from a Python script, cat_mask.json and cat_mask.svg: a relief sketched from strokes)"
	@# Last, the modeler on the dog: a window when there is a display; without one it writes
	@# the scene's mesh, image and pen-and-ink drawing into out/modeler/ and says so.
	./$(BUILD)/app/blot out/dog.json --headless-out out/modeler

test: deps
	$(MAKE) test-release
	$(MAKE) test-asan
	$(MAKE) fuzz

test-release:
	$(CMAKE) -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD) -j $(JOBS)
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# The unit tests once more under AddressSanitizer + UndefinedBehaviorSanitizer.
test-asan:
	$(CMAKE) -S . -B $(ASAN) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBLOT_SANITIZE=ON -DBLOT_BUILD_BENCH=OFF
	cmake --build $(ASAN) -j $(JOBS)
	cd $(ASAN) && ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --output-on-failure -j $(JOBS)

# A bounded libFuzzer run of the scene loader (built with Debian's clang).
fuzz:
	CXX=clang++ $(CMAKE) -S . -B $(FUZZBUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBLOT_SANITIZE=ON \
	  -DBLOT_BUILD_FUZZ=ON -DBLOT_BUILD_TESTS=OFF -DBLOT_BUILD_BENCH=OFF
	cmake --build $(FUZZBUILD) -j $(JOBS) --target fuzz_scene_loader fuzz_stroke_file
	rm -rf $(FUZZBUILD)/corpus && mkdir -p $(FUZZBUILD)/corpus && cp scenes/*.json scenes/relief/leaf.json tests/data/*.json $(FUZZBUILD)/corpus/ 2>/dev/null || true
	./$(FUZZBUILD)/fuzz/fuzz_scene_loader -seed=1 -max_total_time=$(FUZZ_SECONDS) -timeout=10 -rss_limit_mb=4096 \
	  -max_len=65536 -print_final_stats=1 -artifact_prefix=$(FUZZBUILD)/ $(FUZZBUILD)/corpus > $(FUZZBUILD)/fuzz.log 2>&1; \
	  status=$$?; tail -n 15 $(FUZZBUILD)/fuzz.log; exit $$status
	rm -rf $(FUZZBUILD)/strokes && mkdir -p $(FUZZBUILD)/strokes && cp scenes/strokes/*.json scenes/relief/*.strokes.json $(FUZZBUILD)/strokes/
	./$(FUZZBUILD)/fuzz/fuzz_stroke_file -seed=1 -max_total_time=$(FUZZ_SECONDS) -timeout=20 -rss_limit_mb=4096 \
	  -max_len=65536 -print_final_stats=1 -artifact_prefix=$(FUZZBUILD)/strokes- $(FUZZBUILD)/strokes > $(FUZZBUILD)/fuzz_strokes.log 2>&1; \
	  status=$$?; tail -n 15 $(FUZZBUILD)/fuzz_strokes.log; exit $$status

bench: build
	./$(BUILD)/bench/bench_field --benchmark_format=json --benchmark_out=$(BUILD)/bench-field.json \
	  --benchmark_out_format=json

clean:
	rm -rf $(BUILD) $(ASAN) $(FUZZBUILD)
