#include "learn/transfer.h"

#include <cmath>

#include <fmt/format.h>

#include "util/error.h"
#include "util/parallel.h"

namespace plume::learn {

namespace {

std::vector<int> mapNames(const std::vector<std::string>& names, const FeatureStack& frame, bool basis,
                          const ErrorContext& ec, const char* model) {
  std::vector<int> cols;
  for (const auto& n : names) {
    const int c = basis ? frame.basisIndex(n) : frame.featureIndex(n);
    if (c < 0) {
      ErrorContext e = ec;
      e.key = n;
      throw InputError(fmt::format("the style's {} model needs {} '{}', which the frame lacks", model,
                                   basis ? "basis" : "feature", n),
                       e);
    }
    cols.push_back(c);
  }
  return cols;
}

TransferredFields transferImpl(const Style& style, const FeatureStack& frame, const RunContext& ctx,
                               const ErrorContext& ec, const Relocation* relocation, bool orientationOnly) {
  const std::size_t n = std::size_t(frame.pixels());
  if (frame.width <= 0 || frame.height <= 0 || frame.values.size() != n * frame.dims() ||
      frame.bases.size() != n * frame.basisCount() * 2)
    throw InputError(fmt::format("feature stack of {}×{} has inconsistent sizes", frame.width, frame.height), ec);
  const std::vector<std::string> none;
  const std::vector<int> cc = mapNames(orientationOnly ? none : style.color.features, frame, false, ec, "colour");
  const std::vector<int> wc = mapNames(orientationOnly ? none : style.width.features, frame, false, ec, "width");
  const std::vector<int> lc = mapNames(orientationOnly ? none : style.length.features, frame, false, ec, "length");
  const std::vector<int> oc = mapNames(style.orientation.features, frame, false, ec, "orientation");
  const std::vector<int> ob = mapNames(style.orientation.bases, frame, true, ec, "orientation");

  // Non-finite inputs among the used channels.
  std::vector<char> usedF(frame.dims(), 0), usedB(frame.basisCount(), 0);
  for (const auto* v : {&cc, &wc, &lc, &oc})
    for (int c : *v) usedF[c] = 1;
  for (int c : ob) usedB[c] = 1;
  const int d = frame.dims(), nb = frame.basisCount();
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < d; ++k)
      if (usedF[k] && !std::isfinite(frame.values[i * d + k])) {
        ErrorContext e = ec;
        e.key = frame.featureNames[k];
        throw InputError(fmt::format("feature '{}' is not finite ({}) at pixel ({}, {})", frame.featureNames[k],
                                     frame.values[i * d + k], i % frame.width, i / frame.width),
                         e);
      }
    for (int j = 0; j < nb; ++j)
      if (usedB[j] &&
          !(std::isfinite(frame.bases[(i * nb + j) * 2]) && std::isfinite(frame.bases[(i * nb + j) * 2 + 1]))) {
        ErrorContext e = ec;
        e.key = frame.basisNames[j];
        throw InputError(fmt::format("basis '{}' is not finite at pixel ({}, {})", frame.basisNames[j], i % frame.width,
                                     i / frame.width),
                         e);
      }
  }

  TransferredFields out;
  out.width = frame.width;
  out.height = frame.height;
  if (!orientationOnly) {
    out.color.resize(n * 4);
    out.strokeWidth.resize(n);
    out.strokeLength.resize(n);
  }
  out.orientationX.resize(n);
  out.orientationY.resize(n);
  const bool labels = !orientationOnly && style.color.hasLabels();
  if (labels) out.labels.resize(n);
  const int nob = int(ob.size());
  parallelFor(
      ctx, 0, frame.height,
      [&](std::int64_t y) {
        std::vector<float> q(std::max({cc.size(), wc.size(), lc.size(), oc.size()}) + 1);
        std::vector<float> b(2 * nob + 2);
        ColorModel::Chain chain;  // neighbours of the previous pixel of this row
        for (int x = 0; x < frame.width; ++x) {
          const std::size_t i = std::size_t(y) * frame.width + x;
          const float* v = frame.pixel(std::int64_t(i));
          if (!orientationOnly) {
            for (std::size_t c = 0; c < cc.size(); ++c) {
              const std::vector<std::int32_t>* src = relocation && std::size_t(cc[c]) < relocation->source.size()
                                                         ? &relocation->source[std::size_t(cc[c])]
                                                         : nullptr;
              q[c] = src && !src->empty() ? frame.pixel(std::int64_t((*src)[i]))[cc[c]] : v[cc[c]];
            }
            int label = 0;
            style.color.predict(q.data(), &out.color[4 * i], labels ? &label : nullptr, &chain);
            if (labels) out.labels[i] = label;
            for (std::size_t c = 0; c < wc.size(); ++c) q[c] = v[wc[c]];
            out.strokeWidth[i] = float(style.width.predict(q.data()));
            for (std::size_t c = 0; c < lc.size(); ++c) q[c] = v[lc[c]];
            out.strokeLength[i] = float(style.length.predict(q.data()));
          }
          for (std::size_t c = 0; c < oc.size(); ++c) q[c] = v[oc[c]];
          const float* bb = frame.basis(std::int64_t(i));
          for (int j = 0; j < nob; ++j) {
            b[2 * j] = bb[2 * ob[j]];
            b[2 * j + 1] = bb[2 * ob[j] + 1];
          }
          float o[2];
          style.orientation.predict(q.data(), b.data(), o);
          out.orientationX[i] = o[0];
          out.orientationY[i] = o[1];
        }
      },
      8);
  return out;
}

}  // namespace

TransferredFields transferFrame(const Style& style, const FeatureStack& frame, const RunContext& ctx,
                                const ErrorContext& ec, const Relocation* relocation) {
  return transferImpl(style, frame, ctx, ec, relocation, false);
}

TransferredFields transferOrientation(const Style& style, const FeatureStack& frame, const RunContext& ctx,
                                      const ErrorContext& ec) {
  return transferImpl(style, frame, ctx, ec, nullptr, true);
}

}  // namespace plume::learn
