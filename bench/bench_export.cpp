// Mesh output: the encoders and the atomic file write for the 64-blob at resolution 256
// (545 k triangles, with normals and colours, as `blot mesh` makes it). BM_Encode* build the
// file's bytes in memory (encodeMesh), BM_Write* put the file on disk as `blot mesh` does
// (writeMesh: encode, temporary file, fsync, size check, rename, folder fsync), and
// BM_WriteFileAtomic writes an STL-sized block of bytes that is already in memory (the
// protocol's own cost). Files go to $TMPDIR (or /tmp). Counter: MB, the file's size.
// Run: build/bench/bench_export --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "blot/blobtree/output.h"
#include "blot/blobtree/scene.h"
#include "blot/polygonize/export.h"
#include "blot/polygonize/mesher.h"

using namespace blot::blobtree;
using namespace blot::polygonize;

namespace {

// The 64-blob's mesh at 256, made once for every benchmark.
const Mesh& blob64Mesh() {
  static const Mesh mesh = [] {
    Scene s = loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/blob64.json");
    MeshOptions o;
    o.resolution = 256;
    Mesher m(s.tree, o);
    return m.remesh(s.tree);
  }();
  return mesh;
}

std::string outputPath(const char* ext) {
  const char* tmp = std::getenv("TMPDIR");
  std::filesystem::path dir = std::filesystem::path(tmp && *tmp ? tmp : "/tmp") / "blot-bench-export";
  std::filesystem::create_directories(dir);
  return (dir / (std::string("blob64.") + ext)).string();
}

void encode(benchmark::State& state, MeshFormat format) {
  const Mesh& mesh = blob64Mesh();
  std::size_t bytes = 0;
  for (auto _ : state) {
    std::string out = encodeMesh(mesh, format);
    bytes = out.size();
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["MB"] = double(bytes) / 1e6;
}

void write(benchmark::State& state, const char* ext) {
  const Mesh& mesh = blob64Mesh();
  const std::string path = outputPath(ext);
  for (auto _ : state) writeMesh(mesh, path);
  state.counters["MB"] = double(std::filesystem::file_size(path)) / 1e6;
  std::filesystem::remove(path);
}

void BM_EncodeObj(benchmark::State& s) { encode(s, MeshFormat::Obj); }
void BM_EncodePly(benchmark::State& s) { encode(s, MeshFormat::Ply); }
void BM_EncodeStl(benchmark::State& s) { encode(s, MeshFormat::Stl); }
void BM_EncodeGlb(benchmark::State& s) { encode(s, MeshFormat::Glb); }
void BM_WriteObj(benchmark::State& s) { write(s, "obj"); }
void BM_WritePly(benchmark::State& s) { write(s, "ply"); }
void BM_WriteStl(benchmark::State& s) { write(s, "stl"); }
void BM_WriteGlb(benchmark::State& s) { write(s, "glb"); }

// 26.8 MB (the 64-blob's STL) from memory to disk through writeFileAtomic.
void BM_WriteFileAtomic(benchmark::State& state) {
  const std::string bytes(26'800'000, 'x');
  const std::string path = outputPath("bin");
  for (auto _ : state) writeFileAtomic(path, bytes);
  state.counters["MB"] = double(bytes.size()) / 1e6;
  std::filesystem::remove(path);
}

}  // namespace

BENCHMARK(BM_EncodeObj)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EncodePly)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EncodeStl)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EncodeGlb)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WriteObj)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WritePly)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WriteStl)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WriteGlb)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WriteFileAtomic)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
