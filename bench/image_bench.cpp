// Benchmarks of the image stages of `kcgmm pipeline` (issue 14): decoding one
// camera's PNG and its silhouette against the background plate, on a 656×490
// synthetic view (the size of the synthetic rig's cameras): a textured room
// with camera noise and a figure covering about 5 % of the frame. Set
// KCGMM_BENCH_IMAGE and KCGMM_BENCH_BACKGROUND (RGB PNGs) to time your own.
#include <kcgmm/carve/image.hpp>
#include <kcgmm/carve/silhouette.hpp>

#include <benchmark/benchmark.h>

#include <unistd.h>
#include <cstdlib>
#include <filesystem>
#include <random>

using namespace kcgmm;

namespace {

struct View {
  Image image, background;
  std::string png;  // the image written as a PNG (for the decode)
  bool written = false;
  View() = default;
  View(View&& o) noexcept
      : image(std::move(o.image)), background(std::move(o.background)), png(std::move(o.png)), written(o.written) {
    o.written = false;  // the file is removed once, by the last owner
  }
  ~View() {
    std::error_code error;
    if (written) std::filesystem::remove(png, error);
  }
};

const View& view() {
  static const View v = [] {
    View out;
    const char* image = std::getenv("KCGMM_BENCH_IMAGE");
    const char* background = std::getenv("KCGMM_BENCH_BACKGROUND");
    if (image && background) {
      out.image = read_png(image, 3);
      out.background = read_png(background, 3);
      out.png = image;
      return out;
    }
    const int w = 656, h = 490;
    out.image = Image(w, h, 3);
    out.background = Image(w, h, 3);
    std::mt19937 rng(7);
    std::normal_distribution<double> noise(0, 2);
    auto level = [](double v) { return static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0)); };
    for (int row = 0; row < h; ++row)
      for (int col = 0; col < w; ++col) {
        const double checker = ((col / 24 + row / 24) % 2) ? 10 : -10;
        const double room[3] = {80 + 70.0 * col / w + checker, 110 + 50.0 * row / h + checker,
                                100 + 40.0 * (w - col) / w};
        const double dx = (col - 330) / 45.0, dy = (row - 250) / 170.0;
        const bool figure = dx * dx + dy * dy <= 1;
        static constexpr double shirt[3] = {190, 50, 45};
        for (int ch = 0; ch < 3; ++ch) {
          out.background.at(col, row, ch) = level(room[ch] + noise(rng));
          out.image.at(col, row, ch) = level((figure ? shirt[ch] : room[ch]) + noise(rng));
        }
      }
    out.png = (std::filesystem::temp_directory_path() / ("kcgmm_image_bench_" + std::to_string(::getpid()) + ".png"))
                  .string();
    write_png(out.png, out.image);
    out.written = true;
    return out;
  }();
  return v;
}

// One camera's frame: PNG file → RGB pixels (libpng).
void BM_DecodePng(benchmark::State& state) {
  const View& v = view();
  for (auto _ : state) benchmark::DoNotOptimize(read_png(v.png, 3));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DecodePng)->Unit(benchmark::kMillisecond);

// One camera's silhouette: the HSI test, opening, closing, components.
void BM_Silhouette(benchmark::State& state) {
  const View& v = view();
  const BackgroundModel model(v.background);
  for (auto _ : state) benchmark::DoNotOptimize(model.extract(v.image, SilhouetteOptions{}));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Silhouette)->Unit(benchmark::kMillisecond);

}  // namespace
