// Reading a cached feature frame (the app's first view of an exemplar; every frame of the painted
// timeline): OpenImageIO's interleaved decode (readImage, what readFeatureFrame used to do before
// splitting the channels) beside readFeatureFrame (OpenEXR straight into a buffer per channel),
// with OpenEXR's thread pool at 1 thread and at all threads (OpenImageIO's exr_threads sets the
// pool both use: 0 is all cores).
//   bench_feature_read FEATURE_DIR FRAME [REPEATS]
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include <OpenImageIO/imageio.h>

#include "features/feature_io.h"
#include "util/image.h"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench_feature_read FEATURE_DIR FRAME [REPEATS]\n");
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  const int frame = std::stoi(argv[2]);
  const int repeats = argc > 3 ? std::stoi(argv[3]) : 5;
  const int all = int(std::thread::hardware_concurrency());
  std::printf("| exr threads | readImage (interleaved) s | readFeatureFrame (planar) s (mean of %d) | channels | size |\n|---|---|---|---|---|\n",
              repeats);
  for (int threads : {1, 0, all}) {
    OIIO::attribute("exr_threads", threads);
    double total = 0.0, decode = 0.0;
    plume::features::FrameFeatures f;
    for (int i = 0; i < repeats; ++i) {
      const auto d0 = std::chrono::steady_clock::now();
      const plume::Image img = plume::readImage(plume::features::featureImagePath(dir, frame));
      decode += std::chrono::duration<double>(std::chrono::steady_clock::now() - d0).count();
      const auto t0 = std::chrono::steady_clock::now();
      f = plume::features::readFeatureFrame(dir, frame);
      total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    std::printf("| %d | %.3f | %.3f | %zu | %dx%d |\n", threads, decode / repeats, total / repeats, f.channels.size(),
                f.width, f.height);
  }
  return 0;
}
