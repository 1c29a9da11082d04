// libFuzzer target on what `slosh check-mesh` runs: load_mesh -> check_mesh -> find_problems ->
// repair_mesh -> check_mesh of the repaired mesh. An InputError is a correct answer to a bad file;
// a crash, a sanitizer report, an InvariantError or a hang is a bug. Built by
// tests/fuzz/run_fuzz.sh with clang++ -fsanitize=fuzzer,address,undefined (GCC, the project
// compiler, has no libFuzzer).
//
// The first byte picks the file name extension, because assimp chooses its reader by extension
// before it sniffs the content; the rest of the input is the file.
#include "core/error.hpp"
#include "geometry/mesh_check.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

constexpr double kReaderSeconds = 3.0;

constexpr const char* kExtensions[] = {".stl", ".obj", ".ply", ".off"};
constexpr std::size_t kExtensionCount = sizeof(kExtensions) / sizeof(kExtensions[0]);

// One scratch file per extension, written again for every input, in the TMPDIR run_fuzz.sh gives
// this run alone. No process id in the name: its length would change the paths our messages
// format, and with them the coverage, from one run to the next.
std::string scratch_path(std::size_t extension) {
  const char* tmp = std::getenv("TMPDIR");
  return fmt::format("{}/slosh-fuzz{}", tmp != nullptr ? tmp : "/tmp", kExtensions[extension]);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string path = scratch_path(data[0] % kExtensionCount);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return 0;
  std::fwrite(data + 1, 1, size - 1, f);
  std::fclose(f);

  using namespace slosh::geometry;
  try {
    // The reader process gets 3 s, well inside libFuzzer's -timeout of 10 s, so a file assimp
    // hangs on comes back as the InputError a user sees rather than as a fuzzer timeout.
    IsolationLimits limits;
    limits.seconds = kReaderSeconds;
    const TriangleMesh mesh = load_mesh(path, /*scale=*/1.0, /*join_vertices=*/false, limits);
    MeshCheckOptions options;
    // An l0 relative to the mesh keeps the narrow-gap pass (Embree) and the fill in play for any
    // size of input; 1/8 of the extent is coarse enough to stay fast.
    const Aabb box = mesh.bounds();
    const double extent = (box.max - box.min).maxCoeff();
    options.l0 = std::isfinite(extent) && extent > 0.0 ? extent / 8.0 : 0.0;
    options.fill_ratio = 0.5;
    options.open_fill_cells = 6;  // the lattice count, not its resolution, is under test; 40 costs 2 s under ASan
    check_mesh(mesh, options, /*is_indexed_format=*/false);
    find_problems(mesh);  // what --preview draws
    RepairLog log;
    const TriangleMesh fixed = repair_mesh(mesh, log);
    check_mesh(fixed, options, /*is_indexed_format=*/false);
  } catch (const slosh::InputError&) {
    // A clear refusal of a bad file is the contract.
  }
  std::remove(path.c_str());
  return 0;
}
