#pragma once
/// Helpers of the project tests that read attribute EXRs (core/project/train.h).
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "util/image.h"

namespace plume::test {

/// Channel `name` of an image (EXR files list channels alphabetically, so never by index).
inline std::vector<float> channelOf(const Image& img, const std::string& name) {
  int c = -1;
  for (int k = 0; k < img.channels; ++k)
    if (img.channelNames[std::size_t(k)] == name) c = k;
  REQUIRE_MESSAGE(c >= 0, "no channel " << name);
  std::vector<float> v(std::size_t(img.width) * img.height);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = img.pixels[i * std::size_t(img.channels) + std::size_t(c)];
  return v;
}

}  // namespace plume::test
