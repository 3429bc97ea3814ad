#include "project/video.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include <OpenImageIO/imageio.h>

#include "features/image_ops.h"
#include "util/error.h"
#include "util/fs.h"

namespace plume::project {
namespace {

void checkSettings(const VideoSettings& s) {
  if (!(s.fps > 0.0) || !std::isfinite(s.fps))
    throw InputError(fmt::format("video fps {} must be a positive number", s.fps), {.key = "fps"});
  if (s.maxSide != 0 && s.maxSide < 16)
    throw InputError(fmt::format("video max side {} must be 0 or at least 16", s.maxSide), {.key = "max_side"});
}

/// Reads frame `i`, checks its size against the first frame's, and flattens it.
Image readFlat(const std::vector<std::filesystem::path>& frames, std::size_t i, const VideoSettings& s, int& width,
               int& height) {
  Image image = readImage(frames[i]);
  if (i == 0) {
    width = image.width;
    height = image.height;
  } else if (image.width != width || image.height != height) {
    throw InputError(fmt::format("frame is {}×{}, the sequence's first frame {}×{}", image.width, image.height, width,
                                 height),
                     {.file = frames[i].string()});
  }
  return flattenOver(image, s.background);
}

Image downscale(const Image& rgb, int maxSide) {
  const int side = std::max(rgb.width, rgb.height);
  if (maxSide == 0 || side <= maxSide) return rgb;
  const double f = double(maxSide) / side;
  const int w = std::max(1, int(std::lround(rgb.width * f))), h = std::max(1, int(std::lround(rgb.height * f)));
  // Box-prefilter by repeated halving before the bilinear step, so thin strokes do not alias.
  Image cur = rgb;
  while (cur.width >= 2 * w && cur.height >= 2 * h) {
    Image half(cur.width / 2, cur.height / 2, 3);
    for (int y = 0; y < half.height; ++y)
      for (int x = 0; x < half.width; ++x)
        for (int c = 0; c < 3; ++c)
          half.at(x, y, c) = 0.25f * (cur.at(2 * x, 2 * y, c) + cur.at(2 * x + 1, 2 * y, c) +
                                      cur.at(2 * x, 2 * y + 1, c) + cur.at(2 * x + 1, 2 * y + 1, c));
    cur = std::move(half);
  }
  Image out(w, h, 3);
  for (int c = 0; c < 3; ++c) {
    std::vector<float> plane(std::size_t(cur.width) * cur.height);
    for (std::size_t i = 0; i < plane.size(); ++i) plane[i] = cur.pixels[i * 3 + c];
    const std::vector<float> r = features::resizeBilinear(plane, cur.width, cur.height, w, h);
    for (std::size_t i = 0; i < r.size(); ++i) out.pixels[i * 3 + c] = r[i];
  }
  return out;
}

std::vector<unsigned char> toBytes(const Image& srgb) {
  std::vector<unsigned char> bytes(srgb.pixels.size());
  for (std::size_t i = 0; i < bytes.size(); ++i)
    bytes[i] = static_cast<unsigned char>(std::lround(std::clamp(srgb.pixels[i], 0.0f, 1.0f) * 255.0f));
  return bytes;
}

/// Runs argv, capturing stdout+stderr; returns the exit status and the output.
std::pair<int, std::string> runProcess(const std::vector<std::string>& argv) {
  int pipeFd[2];
  if (pipe(pipeFd) != 0) throw InternalError("cannot create a pipe for ffmpeg");
  const pid_t pid = fork();
  if (pid < 0) throw InternalError("cannot start ffmpeg (fork failed)");
  if (pid == 0) {
    dup2(pipeFd[1], STDOUT_FILENO);
    dup2(pipeFd[1], STDERR_FILENO);
    close(pipeFd[0]);
    close(pipeFd[1]);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  close(pipeFd[1]);
  std::string output;
  std::array<char, 4096> buffer;
  ssize_t n = 0;
  while ((n = read(pipeFd[0], buffer.data(), buffer.size())) > 0) output.append(buffer.data(), std::size_t(n));
  close(pipeFd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

std::string lastLines(const std::string& text, int count) {
  std::size_t pos = text.size();
  for (int i = 0; i < count && pos > 0; ++i) {
    pos = text.rfind('\n', pos - 1);
    if (pos == std::string::npos) return text;
  }
  return text.substr(pos + 1);
}

}  // namespace

Image flattenOver(const Image& straightSrgb, glm::vec3 background) {
  Image out(straightSrgb.width, straightSrgb.height, 3);
  const int c = straightSrgb.channels;
  const float bg[3] = {srgbToLinear(background.r), srgbToLinear(background.g), srgbToLinear(background.b)};
  for (std::size_t i = 0; i < std::size_t(out.width) * out.height; ++i) {
    const float* p = straightSrgb.pixels.data() + i * c;
    const float a = (c == 2 || c == 4) ? std::clamp(p[c - 1], 0.0f, 1.0f) : 1.0f;
    for (int k = 0; k < 3; ++k) {
      const float v = c >= 3 ? p[k] : p[0];
      out.pixels[i * 3 + k] = linearToSrgb(a * srgbToLinear(v) + (1.0f - a) * bg[k]);
    }
  }
  return out;
}

void writeGif(const std::filesystem::path& out, const std::vector<std::filesystem::path>& frames,
              const VideoSettings& settings, const RunContext& ctx) {
  checkSettings(settings);
  if (frames.empty()) throw InputError("no frames to write", {.file = out.string()});
  fs::writeAtomically(out, [&](const std::filesystem::path& tmp) {
    auto writer = OIIO::ImageOutput::create(tmp.string());
    if (!writer) throw InternalError(fmt::format("OpenImageIO cannot write GIF: {}", OIIO::geterror()));
    int width = 0, height = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      ctx.cancel.check();
      ctx.report(double(i) / double(frames.size()), "gif");
      const Image small = downscale(readFlat(frames, i, settings, width, height), settings.maxSide);
      OIIO::ImageSpec spec(small.width, small.height, 3, OIIO::TypeDesc::UINT8);
      // GIF delays are whole centiseconds; OpenImageIO rounds the rational rate to them.
      const int rate[2] = {int(std::lround(settings.fps * 1000.0)), 1000};
      spec.attribute("FramesPerSecond", OIIO::TypeRational, rate);
      spec.attribute("oiio:LoopCount", 0);
      const bool opened = i == 0 ? writer->open(tmp.string(), spec)
                                 : writer->open(tmp.string(), spec, OIIO::ImageOutput::AppendSubimage);
      const std::vector<unsigned char> bytes = toBytes(small);
      if (!opened || !writer->write_image(OIIO::TypeDesc::UINT8, bytes.data()))
        throw InputError(fmt::format("cannot write GIF frame {}: {}", i, writer->geterror()), {.file = out.string()});
    }
    if (!writer->close()) throw InputError(fmt::format("cannot write GIF: {}", writer->geterror()), {.file = out.string()});
  });
  ctx.report(1.0, "gif");
}

std::optional<std::filesystem::path> findFfmpeg() {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const std::filesystem::path candidate = std::filesystem::path(dir) / "ffmpeg";
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return std::nullopt;
}

void writeMp4(const std::filesystem::path& out, const std::vector<std::filesystem::path>& frames,
              const VideoSettings& settings, const RunContext& ctx) {
  checkSettings(settings);
  if (frames.empty()) throw InputError("no frames to write", {.file = out.string()});
  const std::optional<std::filesystem::path> ffmpeg = findFfmpeg();
  if (!ffmpeg)
    throw InputError("MP4 export needs ffmpeg, which is not installed (apt-get install ffmpeg); the GIF and PNG "
                     "sequence are written without it",
                     {.file = out.string()});
  // ffmpeg reads a numbered sequence: flatten the frames over the background into a scratch
  // folder beside the output (the source PNGs keep their alpha), then encode.
  // The scratch folder's name is this process's own, so nothing of anyone else's is removed.
  const std::filesystem::path scratch =
      out.parent_path() / fmt::format(".{}.frames{}", out.filename().string(), ::getpid());
  std::filesystem::remove_all(scratch);
  fs::createFolder(scratch);
  int width = 0, height = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    ctx.cancel.check();
    ctx.report(0.5 * double(i) / double(frames.size()), "mp4");
    Image flat = readFlat(frames, i, settings, width, height);
    // yuv420p needs even dimensions: crop the last odd row/column.
    if (flat.width % 2 || flat.height % 2) {
      Image even(flat.width & ~1, flat.height & ~1, 3);
      for (int y = 0; y < even.height; ++y)
        for (int x = 0; x < even.width; ++x)
          for (int c = 0; c < 3; ++c) even.at(x, y, c) = flat.at(x, y, c);
      flat = std::move(even);
    }
    writeImage(scratch / fmt::format("{:06d}.png", i), flat);
  }
  fs::writeAtomically(out, [&](const std::filesystem::path& tmp) {
    const auto [status, output] =
        runProcess({ffmpeg->string(), "-y", "-loglevel", "error", "-framerate", fmt::format("{}", settings.fps), "-i",
                    (scratch / "%06d.png").string(), "-c:v", "libx264", "-pix_fmt", "yuv420p", "-crf", "18",
                    "-movflags", "+faststart", tmp.string()});
    if (status != 0)
      throw InputError(fmt::format("ffmpeg failed (exit {}): {}", status, lastLines(output, 4)), {.file = out.string()});
  });
  std::filesystem::remove_all(scratch);
  ctx.report(1.0, "mp4");
}

}  // namespace plume::project
