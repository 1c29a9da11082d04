// One HDF5 frame (output/frame_writer.hpp: position, velocity, pressure, type, free_surface, and the
// XDMF index rewritten after it, as it is when frames come slowly: index spacing 0) of the 3D water
// block, into a temporary run folder.
#include "bench_main.hpp"
#include "bench_support.hpp"
#include "output/frame_writer.hpp"

#include <unistd.h>

#include <filesystem>

namespace slosh::bench {
namespace {

// Frames per file before the writer starts a fresh one (outside the timed region): the XDMF index
// grows with the frame count, and a long benchmark would otherwise fill the disk (100k particles
// are 5.8 MB a frame).
constexpr int kFramesPerFile = 8;

void frame_write(benchmark::State& state, std::size_t particles) {
  namespace fs = std::filesystem;
  const WaterBlock<3>& b = water_block<3>(particles, Stage::positions);
  const std::size_t n = b.position.size();
  output::Frame frame;
  frame.position.resize(3 * n);
  frame.velocity.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) {
      frame.position[3 * i + a] = b.position[i][a];
      frame.velocity[3 * i + a] = b.velocity[i][a];
    }
  frame.pressure = b.pressure;
  frame.type.assign(n, 0);
  frame.free_surface.assign(n, 0);
  const fs::path folder = fs::temp_directory_path() / ("slosh-bench-frames-" + std::to_string(getpid()));
  fs::create_directories(folder);
  std::unique_ptr<output::FrameWriter> writer;
  auto fresh_writer = [&] {
    writer.reset();
    writer = std::make_unique<output::FrameWriter>(folder.string(), 0.0);
    writer->write_header(3, b.model.l0, {});
  };
  fresh_writer();
  int written = 0;
  for (auto _ : state) {
    if (writer->frames_written() == kFramesPerFile) {
      state.PauseTiming();
      fresh_writer();
      state.ResumeTiming();
    }
    frame.time = 0.01 * writer->frames_written();
    writer->write(frame);
    ++written;
  }
  const int in_file = writer->frames_written();
  writer.reset();
  const output::FrameIndex index = output::read_frame_index((folder / "frames.h5").string());
  if (static_cast<int>(index.counts.size()) != in_file || (in_file > 0 && index.counts.back() != n))
    fail(state, "frames.h5 does not hold the frames written");
  std::error_code ec;
  fs::remove_all(folder, ec);
  const std::size_t bytes = n * (2 * 3 * sizeof(double) + sizeof(double) + 2 * sizeof(std::uint8_t));
  state.SetBytesProcessed(static_cast<int64_t>(written) * static_cast<int64_t>(bytes));
  state.SetItemsProcessed(static_cast<int64_t>(written) * static_cast<int64_t>(n));
  state.counters["particles"] = static_cast<double>(n);
}

}  // namespace

void register_frame_writer_benchmarks(const Sizes& sizes) {
  const std::size_t n = sizes.frame_particles;
  benchmark::RegisterBenchmark(("frame_write/3d/n:" + size_name(n)).c_str(), [=](benchmark::State& s) { frame_write(s, n); })
      ->UseRealTime()->Unit(benchmark::kMillisecond);
}

}  // namespace slosh::bench
