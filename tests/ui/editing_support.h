#pragma once
// Fixtures of the editing tests: a small hand-made project and exact comparisons of projects,
// with the apply → revert → apply check every command must pass.
#include <doctest/doctest.h>

#include "project/project.h"
#include "ui/commands.h"

namespace plume::test {


/// A project with two exemplars of 96×64: frame 10 with a colour layer (a gradient), a mask and
/// two strokes; frame 30 with nothing painted yet.
inline project::Project handMadeProject() {
  project::Project p;
  p.scene = "builtin:sphere";
  learn::ExemplarAnnotation a;
  a.frame = 10;
  a.width = 96;
  a.height = 64;
  a.color = Image(96, 64, 4);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 96; ++x) {
      a.color.at(x, y, 0) = float(x) / 95.0f;
      a.color.at(x, y, 1) = float(y) / 63.0f;
      a.color.at(x, y, 2) = 0.25f;
      a.color.at(x, y, 3) = 1.0f;
    }
  a.mask = Image(96, 64, 1, 1.0f);
  a.strokes = {{.points = {{0.1, 0.1}, {0.3, 0.2}}, .width = 0.05},
               {.points = {{0.5, 0.3}, {0.6, 0.4}, {0.7, 0.4}}, .width = 0.02}};
  learn::ExemplarAnnotation b;
  b.frame = 30;
  b.width = 96;
  b.height = 64;
  p.exemplars = {a, b};
  return p;
}

inline bool sameImage(const Image& a, const Image& b) {
  return a.width == b.width && a.height == b.height && a.channels == b.channels && a.pixels == b.pixels;
}

inline bool sameStrokes(const std::vector<learn::StrokeAnnotation>& a, const std::vector<learn::StrokeAnnotation>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].points != b[i].points || a[i].width != b[i].width) return false;
  return true;
}

/// Every layer's bytes, emptiness and every stroke list equal.
inline bool sameProject(const project::Project& a, const project::Project& b) {
  if (a.exemplars.size() != b.exemplars.size()) return false;
  for (std::size_t i = 0; i < a.exemplars.size(); ++i) {
    const auto &x = a.exemplars[i], &y = b.exemplars[i];
    if (x.frame != y.frame || !sameImage(x.color, y.color) || !sameImage(x.mask, y.mask) ||
        !sameImage(x.regions, y.regions) || !sameStrokes(x.strokes, y.strokes))
      return false;
  }
  return a.labels == b.labels && a.swatches == b.swatches;
}

/// Applies the command to a copy of `p`, checks it changed something, reverts and checks the
/// copy equals `p` again; then applies once more and checks it equals the first application.
inline void checkApplyRevert(const project::Project& p, ui::Command& c) {
  project::Project q = p;
  c.apply(q);
  CHECK_FALSE(sameProject(p, q));
  const project::Project applied = q;
  c.revert(q);
  CHECK(sameProject(p, q));
  c.apply(q);
  CHECK(sameProject(applied, q));
}

}  // namespace plume::test
