#include "learn/criterion_plot.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include <fmt/format.h>

#include "util/error.h"

namespace plume::learn {

namespace {

struct Rgb {
  float r, g, b;
};

constexpr Rgb kWhite{1.0f, 1.0f, 1.0f};
constexpr Rgb kBlack{0.0f, 0.0f, 0.0f};
constexpr Rgb kGrid{0.85f, 0.85f, 0.85f};
constexpr Rgb kLine{0.15f, 0.35f, 0.75f};
constexpr Rgb kReject{0.85f, 0.15f, 0.1f};

/// 3×5 glyphs, rows top to bottom, '#' = ink.
struct Glyph {
  char c;
  std::array<const char*, 5> rows;
};
constexpr Glyph kFont[] = {
    {'0', {"###", "#.#", "#.#", "#.#", "###"}}, {'1', {".#.", "##.", ".#.", ".#.", "###"}},
    {'2', {"###", "..#", "###", "#..", "###"}}, {'3', {"###", "..#", "###", "..#", "###"}},
    {'4', {"#.#", "#.#", "###", "..#", "..#"}}, {'5', {"###", "#..", "###", "..#", "###"}},
    {'6', {"###", "#..", "###", "#.#", "###"}}, {'7', {"###", "..#", "..#", "..#", "..#"}},
    {'8', {"###", "#.#", "###", "#.#", "###"}}, {'9', {"###", "#.#", "###", "..#", "###"}},
    {'.', {"...", "...", "...", "...", ".#."}}, {'-', {"...", "...", "###", "...", "..."}},
    {'+', {"...", ".#.", "###", ".#.", "..."}}, {'E', {"###", "#..", "###", "#..", "###"}},
    {'e', {"...", ".##", "###", "#..", ".##"}}, {'x', {"...", "#.#", ".#.", ".#.", "#.#"}},
    {'a', {"...", ".##", "#.#", "#.#", ".##"}}, {'b', {"#..", "#..", "##.", "#.#", "##."}},
    {'f', {".##", "#..", "##.", "#..", "#.."}}, {'l', {"##.", ".#.", ".#.", ".#.", "###"}},
    {'m', {"...", "##.", "###", "#.#", "#.#"}}, {'n', {"...", "##.", "#.#", "#.#", "#.#"}},
    {'o', {"...", ".#.", "#.#", "#.#", ".#."}}, {'p', {"...", "##.", "#.#", "##.", "#.."}},
    {'r', {"...", "#.#", "##.", "#..", "#.."}}, {'s', {"...", ".##", ".#.", "..#", "##."}},
    {'u', {"...", "#.#", "#.#", "#.#", ".##"}}, {'d', {"..#", "..#", ".##", "#.#", ".##"}},
    {'t', {".#.", "###", ".#.", ".#.", ".##"}}, {'i', {".#.", "...", ".#.", ".#.", ".#."}},
    {'c', {"...", ".##", "#..", "#..", ".##"}}, {'v', {"...", "#.#", "#.#", "#.#", ".#."}},
    {'(', {".#.", "#..", "#..", "#..", ".#."}}, {')', {".#.", "..#", "..#", "..#", ".#."}},
};
constexpr int kScale = 2;
constexpr int kAdvance = 4 * kScale;

class Canvas {
 public:
  Canvas(int w, int h) : img_(w, h, 3, 1.0f) {}
  Image& image() { return img_; }

  void pixel(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= img_.width || y >= img_.height) return;
    img_.at(x, y, 0) = c.r;
    img_.at(x, y, 1) = c.g;
    img_.at(x, y, 2) = c.b;
  }
  void rect(int x0, int y0, int x1, int y1, Rgb c) {
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) pixel(x, y, c);
  }
  void line(double x0, double y0, double x1, double y1, Rgb c, int thick = 1) {
    int steps = int(std::ceil(std::max(std::abs(x1 - x0), std::abs(y1 - y0)))) + 1;
    for (int i = 0; i <= steps; ++i) {
      double t = double(i) / steps;
      int x = int(std::lround(x0 + t * (x1 - x0))), y = int(std::lround(y0 + t * (y1 - y0)));
      rect(x - thick / 2, y - thick / 2, x + (thick - 1) / 2, y + (thick - 1) / 2, c);
    }
  }
  void disc(double cx, double cy, double r, Rgb c, bool filled) {
    for (int y = int(cy - r - 1); y <= int(cy + r + 1); ++y)
      for (int x = int(cx - r - 1); x <= int(cx + r + 1); ++x) {
        double d = std::hypot(x - cx, y - cy);
        if (d <= r && (filled || d >= r - 2.0)) pixel(x, y, c);
      }
  }
  /// Text with its top-left corner at (x, y); unknown characters are blanks.
  void text(int x, int y, const std::string& s, Rgb c) {
    for (char ch : s) {
      for (const Glyph& g : kFont) {
        if (g.c != ch) continue;
        for (int r = 0; r < 5; ++r)
          for (int q = 0; q < 3; ++q)
            if (g.rows[std::size_t(r)][q] == '#')
              rect(x + q * kScale, y + r * kScale, x + q * kScale + kScale - 1, y + r * kScale + kScale - 1, c);
      }
      x += kAdvance;
    }
  }
  static int textWidth(const std::string& s) { return int(s.size()) * kAdvance - kScale; }

 private:
  Image img_;
};

std::string formatValue(double v) {
  return v == 0.0 ? std::string("0") : fmt::format("{:.4g}", v);
}

}  // namespace

Image plotCriterion(const SelectionResult& result, int width, int height) {
  if (width < 160 || height < 120)
    throw InputError(fmt::format("criterion plot: {}×{} is smaller than 160×120", width, height));
  Canvas cv(width, height);
  const int left = 90, right = 20, top = 34, bottom = 50;
  const int x0 = left, x1 = width - right, y0 = top, y1 = height - bottom;

  const int steps = int(result.steps.size());
  const int xCount = std::max(steps, 1);
  double lo = 0.0, hi = 1.0;
  if (steps > 0) {
    lo = hi = result.steps.front().criterion;
    for (const SelectionStep& s : result.steps) {
      if (!std::isfinite(s.criterion)) continue;
      lo = std::min(lo, s.criterion);
      hi = std::max(hi, s.criterion);
    }
    double pad = hi > lo ? 0.1 * (hi - lo) : std::max(1.0, 0.01 * std::abs(hi));
    lo -= pad;
    hi += pad;
  }
  auto px = [&](double k) { return x0 + (k - 0.5) / xCount * (x1 - x0); };
  auto py = [&](double e) { return y1 - (e - lo) / (hi - lo) * (y1 - y0); };

  // Grid, ticks and labels.
  const int yTicks = 5;
  for (int t = 0; t <= yTicks; ++t) {
    double e = lo + (hi - lo) * t / yTicks;
    int y = int(std::lround(py(e)));
    cv.line(x0, y, x1, y, kGrid);
    std::string label = formatValue(e);
    cv.text(x0 - 8 - Canvas::textWidth(label), y - 5, label, kBlack);
  }
  for (int k = 1; k <= xCount; ++k) {
    int x = int(std::lround(px(k)));
    cv.line(x, y0, x, y1, kGrid);
    cv.line(x, y1, x, y1 + 5, kBlack);
    std::string label = std::to_string(k);
    cv.text(x - Canvas::textWidth(label) / 2, y1 + 9, label, kBlack);
  }
  cv.line(x0, y0, x0, y1, kBlack, 2);
  cv.line(x0, y1, x1, y1, kBlack, 2);
  const std::string xTitle = "number of exemplars";
  cv.text((x0 + x1 - Canvas::textWidth(xTitle)) / 2, height - 18, xTitle, kBlack);
  cv.text(8, 10, "E", kBlack);

  // Line, dots and frame labels.
  for (int i = 0; i + 1 < steps; ++i) {
    const SelectionStep &a = result.steps[std::size_t(i)], &b = result.steps[std::size_t(i + 1)];
    if (!std::isfinite(a.criterion) || !std::isfinite(b.criterion)) continue;
    cv.line(px(i + 1), py(a.criterion), px(i + 2), py(b.criterion), b.accepted ? kLine : kReject, 2);
  }
  for (int i = 0; i < steps; ++i) {
    const SelectionStep& s = result.steps[std::size_t(i)];
    if (!std::isfinite(s.criterion)) continue;
    double x = px(i + 1), y = py(s.criterion);
    cv.disc(x, y, 6.0, s.accepted ? kLine : kReject, s.accepted);
    std::string label = std::to_string(s.frame);
    int ty = y - 22 < y0 - 12 ? int(y) + 10 : int(y) - 22;
    cv.text(int(x) - Canvas::textWidth(label) / 2, ty, label, s.accepted ? kBlack : kReject);
  }
  return std::move(cv.image());
}

void writeCriterionPlot(const std::filesystem::path& path, const SelectionResult& result, int width, int height) {
  writeImage(path, plotCriterion(result, width, height), false);
}

}  // namespace plume::learn
