// The vision work per observation and per prediction: a predicted contour (silhouette
// rasterisation + contour extraction of a ~300-triangle mesh, done for every grasp state the
// §IV-C update scores) and an observed one (segmentation of a 640×480 frame + contour).
// predict_contour rasterises only the mesh's bounding box; the full-frame path
// (render_silhouette, then extract_contour) is the reference it is compared with in the same run.
//
//   build/bench/vision_bench [--benchmark_repetitions=5 --benchmark_report_aggregates_only]
#include <benchmark/benchmark.h>

#include <malloc.h>
#include <Eigen/Core>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "unfurl/core/allocator.hpp"
#include "unfurl/vision/camera_model.hpp"
#include "unfurl/vision/segmentation.hpp"
#include "unfurl/vision/silhouette.hpp"

#include "median_reporter.hpp"
// The Makefile links one object per benchmark: take the test meshes' generator as source.
#include "../tests/sim/test_meshes.cpp"

namespace {

using namespace unfurl::vision;

const CameraCalibration& calibration() {
  static const CameraCalibration loaded = [] {
    auto result = load_camera_calibration("firmware-config/camera.yaml");
    if (!result) {
      std::fprintf(stderr, "%s\n", result.error().message.c_str());
      std::exit(1);
    }
    return *result;
  }();
  return loaded;
}

struct Hanging {
  Eigen::Matrix3Xd positions_m;
  std::vector<std::array<int, 3>> triangles;
  ContourOptions options;
};

// A two-sided 0.5 × 0.6 m grid (300 triangles, the paper's mesh size) hanging between grippers
// 0.5 m apart at x = 0.6, z = 1.4, with a sag and some out-of-plane waves.
const Hanging& hanging() {
  static const Hanging scene = [] {
    const auto mesh = unfurl::sim::testing::two_sided_grid(0.5, 0.6, 10, 8);
    Hanging out;
    out.triangles = mesh.triangles;
    out.positions_m.resize(3, mesh.rest_m.cols());
    for (int i = 0; i < mesh.rest_m.cols(); ++i) {
      const double s = mesh.rest_m(0, i), t = mesh.rest_m(1, i);
      const double sag = 0.06 * std::sin(M_PI * s / 0.5) * (1 - t / 0.6);
      out.positions_m.col(i) << 0.6 + 0.03 * std::sin(9 * t + 5 * s), 0.25 - s,
          1.4 - (0.6 - t) - sag;
    }
    const PinholeCamera& camera = calibration().stereo.left;
    out.options.start_px = *camera.project(Eigen::Vector3d(0.6, 0.25, 1.4));
    out.options.end_px = *camera.project(Eigen::Vector3d(0.6, -0.25, 1.4));
    return out;
  }();
  return scene;
}

void BM_PredictContour(benchmark::State& state) {
  const Hanging& scene = hanging();
  const PinholeCamera& camera = calibration().stereo.left;
  for (auto _ : state) {
    auto contour = predict_contour(camera, scene.positions_m, scene.triangles, scene.options);
    benchmark::DoNotOptimize(contour);
  }
  state.counters["triangles"] = static_cast<double>(scene.triangles.size());
}
BENCHMARK(BM_PredictContour)->Unit(benchmark::kMicrosecond);

// The same with the trim threshold back at glibc's default (128 KB: freed heap memory handed back
// at once), the part of unfurl::keep_freed_heap_memory() that saves the time (its raised mmap
// threshold stays: the freed buffers are brk memory either way): the reference for what it saves.
void BM_PredictContourGlibcDefaultTrim(benchmark::State& state) {
  mallopt(M_TRIM_THRESHOLD, 128 * 1024);
  BM_PredictContour(state);
  unfurl::keep_freed_heap_memory();
}
BENCHMARK(BM_PredictContourGlibcDefaultTrim)->Unit(benchmark::kMicrosecond);

void BM_FullFrameSilhouetteAndContour(benchmark::State& state) {
  const Hanging& scene = hanging();
  const PinholeCamera& camera = calibration().stereo.left;
  for (auto _ : state) {
    const cv::Mat1b mask = render_silhouette(camera, scene.positions_m, scene.triangles);
    auto contour = extract_contour(mask, scene.options);
    benchmark::DoNotOptimize(contour);
  }
}
BENCHMARK(BM_FullFrameSilhouetteAndContour)->Unit(benchmark::kMicrosecond);

void BM_ObservedFrameToContour(benchmark::State& state) {
  const Hanging& scene = hanging();
  const PinholeCamera& camera = calibration().stereo.left;
  // The silhouette painted on green with sensor noise, as the world renders a frame.
  const cv::Mat1b mask = render_silhouette(camera, scene.positions_m, scene.triangles);
  cv::Mat3b frame(mask.size(), cv::Vec3b(60, 150, 70));
  frame.setTo(cv::Scalar(200, 200, 205), mask);
  cv::Mat noise(frame.size(), CV_8SC3);
  cv::RNG rng(5);
  rng.fill(noise, cv::RNG::NORMAL, 0, 8);
  cv::add(frame, noise, frame, cv::noArray(), CV_8UC3);
  for (auto _ : state) {
    const cv::Mat1b segmented = segment_garment(frame, SegmentationOptions{}, {});
    auto contour = extract_contour(segmented, scene.options);
    benchmark::DoNotOptimize(contour);
  }
}
BENCHMARK(BM_ObservedFrameToContour)->Unit(benchmark::kMicrosecond);

void print_ratio(const unfurl::bench::MedianTimeReporter& reporter) {
  const auto& times = reporter.times();
  const auto fast = times.find("BM_PredictContour");
  const auto full = times.find("BM_FullFrameSilhouetteAndContour");
  if (fast == times.end() || full == times.end()) return;
  std::printf("\npredict_contour (bounding box) vs full frame: %.1f us vs %.1f us, %.2fx\n",
              fast->second, full->second, full->second / fast->second);
  if (const auto trimmed = times.find("BM_PredictContourGlibcDefaultTrim");
      trimmed != times.end()) {
    std::printf(
        "predict_contour, freed memory kept vs glibc's default trim: %.1f us vs %.1f us, %.2fx\n",
        fast->second, trimmed->second, trimmed->second / fast->second);
  }
}

}  // namespace

int main(int argc, char** argv) {
  unfurl::keep_freed_heap_memory();
  unfurl::bench::MedianTimeReporter reporter;
  return unfurl::bench::run_benchmarks(argc, argv, reporter, print_ratio);
}
