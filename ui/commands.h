#pragma once
/// The edits an artist makes to a project, as commands that apply and revert themselves
/// exactly (Krita's KUndo2Command, Blender's operators): a patch of a painted layer (a dirty
/// rectangle's pixels before and after), the insertion, removal or replacement of one
/// annotation stroke, and the addition or removal of an exemplar frame. Commands act on a
/// project::Project and never see the window, so tests and replays drive them directly.
///
/// Invariant: for every command c and project p it was made for, c.apply(p); c.revert(p)
/// leaves p's layers (bytes, sizes, emptiness) and stroke lists exactly as they were.
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "learn/annotation.h"
#include "project/project.h"

namespace plume::ui {

/// The painted layers of an exemplar (learn::ExemplarAnnotation).
enum class LayerKind { Color, Mask, Regions };
/// "colour", "mask", "regions".
const char* layerName(LayerKind kind);
/// Channels a new layer of this kind gets: 4 (colour), 1 (mask), 4 (regions).
int layerChannels(LayerKind kind);

/// The layer image of `kind` in `exemplar`.
Image& layerImage(learn::ExemplarAnnotation& exemplar, LayerKind kind);
const Image& layerImage(const learn::ExemplarAnnotation& exemplar, LayerKind kind);

/// The exemplar of `frame`; throws InternalError when the frame is no exemplar (an edit or tool
/// that refers to one is a bug, not bad input).
learn::ExemplarAnnotation& exemplarFor(project::Project& project, int frame);

/// A half-open pixel rectangle [x0, x1) × [y0, y1).
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
  /// The smallest rectangle holding both (an empty one adds nothing).
  PixelRect united(const PixelRect& o) const;
  PixelRect clipped(int w, int h) const;
  bool operator==(const PixelRect&) const = default;
};

/// What a command changed, for the views that mirror the project (layer textures, stroke
/// overlays, the gallery).
struct Change {
  int frame = 0;
  std::optional<LayerKind> layer;  ///< a layer's pixels changed inside `rect`
  PixelRect rect;
  bool strokes = false;    ///< the frame's stroke list changed
  bool exemplars = false;  ///< the set of exemplar frames changed
  bool style = false;      ///< the project's render settings (Project::style) changed
  bool palette = false;    ///< the region labels or swatches changed (nothing training reads)
  /// What training reads (exemplars, layers, strokes) changed.
  bool annotation() const { return !style && !palette; }
};

class Command {
 public:
  virtual ~Command() = default;
  virtual void apply(project::Project& project) = 0;
  virtual void revert(project::Project& project) = 0;
  /// Memory the command holds (for the undo budget), bytes.
  virtual std::size_t bytes() const = 0;
  /// A short description for menus and the history ("paint colour", "add stroke").
  virtual std::string label() const = 0;
  virtual Change change() const = 0;
  /// Every change, for a command that changes several layers (a group); defaults to change().
  virtual std::vector<Change> changes() const { return {change()}; }
};

/// The pixels of one layer's rectangle before and after an edit. `created`: the layer was empty
/// before (revert empties it again; apply creates it zero-filled at the exemplar's size).
class LayerPatch final : public Command {
 public:
  LayerPatch(int frame, LayerKind kind, PixelRect rect, int channels, std::vector<float> before,
             std::vector<float> after, bool created, std::string label);
  /// A patch from a whole layer before and after (same size and channels); the rectangle is
  /// `rect`, which must hold every differing pixel.
  static std::unique_ptr<LayerPatch> fromImages(int frame, LayerKind kind, const Image& before, const Image& after,
                                                PixelRect rect, bool created, std::string label);

  void apply(project::Project& project) override;
  void revert(project::Project& project) override;
  std::size_t bytes() const override;
  std::string label() const override { return label_; }
  Change change() const override { return {.frame = frame_, .layer = kind_, .rect = rect_}; }
  const PixelRect& rect() const { return rect_; }

 private:
  void write(project::Project& project, const std::vector<float>& pixels) const;

  int frame_;
  LayerKind kind_;
  PixelRect rect_;
  int channels_;
  std::vector<float> before_, after_;
  bool created_;
  std::string label_;
};

/// One stroke of a frame's stroke list: inserted at `index` (before empty), removed from it
/// (after empty) or replaced there (both set).
class StrokeEdit final : public Command {
 public:
  StrokeEdit(int frame, std::size_t index, std::optional<learn::StrokeAnnotation> before,
             std::optional<learn::StrokeAnnotation> after);
  static std::unique_ptr<StrokeEdit> insert(int frame, std::size_t index, learn::StrokeAnnotation stroke);
  static std::unique_ptr<StrokeEdit> erase(const project::Project& project, int frame, std::size_t index);

  void apply(project::Project& project) override;
  void revert(project::Project& project) override;
  std::size_t bytes() const override;
  std::string label() const override;
  Change change() const override { return {.frame = frame_, .strokes = true}; }

 private:
  static void set(project::Project& project, int frame, std::size_t index,
                  const std::optional<learn::StrokeAnnotation>& from, const std::optional<learn::StrokeAnnotation>& to);
  int frame_;
  std::size_t index_;
  std::optional<learn::StrokeAnnotation> before_, after_;
};

/// A frame's whole stroke list before and after an edit of several strokes at once (the comb,
/// moving or deleting a selection, changing its width).
class StrokeListEdit final : public Command {
 public:
  StrokeListEdit(int frame, std::vector<learn::StrokeAnnotation> before, std::vector<learn::StrokeAnnotation> after,
                 std::string label)
      : frame_(frame), before_(std::move(before)), after_(std::move(after)), label_(std::move(label)) {}
  void apply(project::Project& project) override { exemplarFor(project, frame_).strokes = after_; }
  void revert(project::Project& project) override { exemplarFor(project, frame_).strokes = before_; }
  std::size_t bytes() const override;
  std::string label() const override { return label_; }
  Change change() const override { return {.frame = frame_, .strokes = true}; }

 private:
  int frame_;
  std::vector<learn::StrokeAnnotation> before_, after_;
  std::string label_;
};

/// The project's named region labels and colour swatches before and after an edit.
class PaletteEdit final : public Command {
 public:
  struct Palette {
    std::vector<project::RegionLabel> labels;
    std::vector<glm::vec3> swatches;
  };
  PaletteEdit(Palette before, Palette after, std::string label)
      : before_(std::move(before)), after_(std::move(after)), label_(std::move(label)) {}
  static Palette of(const project::Project& p) { return {p.labels, p.swatches}; }
  void apply(project::Project& project) override { set(project, after_); }
  void revert(project::Project& project) override { set(project, before_); }
  std::size_t bytes() const override;
  std::string label() const override { return label_; }
  Change change() const override { return {.palette = true}; }

 private:
  static void set(project::Project& project, const Palette& p) {
    project.labels = p.labels;
    project.swatches = p.swatches;
  }
  Palette before_, after_;
  std::string label_;
};

/// Several commands as one step (applied in order, reverted in reverse): "start from the
/// render" replaces a layer and the strokes together.
class CommandGroup final : public Command {
 public:
  CommandGroup(std::vector<std::unique_ptr<Command>> commands, std::string label)
      : commands_(std::move(commands)), label_(std::move(label)) {}
  void apply(project::Project& project) override;
  void revert(project::Project& project) override;
  std::size_t bytes() const override;
  std::string label() const override { return label_; }
  /// The first command's change with the others' flags merged (one frame's edits).
  Change change() const override;
  std::vector<Change> changes() const override;
  const std::vector<std::unique_ptr<Command>>& commands() const { return commands_; }

 private:
  std::vector<std::unique_ptr<Command>> commands_;
  std::string label_;
};

/// Adds an exemplar frame (kept in frame order) or removes one, with everything painted on it.
class ExemplarEdit final : public Command {
 public:
  /// `add`: the exemplar to insert (its frame must not be an exemplar yet). Otherwise removes
  /// the exemplar of `exemplar.frame`, which the command keeps for revert.
  ExemplarEdit(learn::ExemplarAnnotation exemplar, bool add);
  static std::unique_ptr<ExemplarEdit> remove(const project::Project& project, int frame);

  void apply(project::Project& project) override;
  void revert(project::Project& project) override;
  std::size_t bytes() const override;
  std::string label() const override;
  Change change() const override { return {.frame = exemplar_.frame, .exemplars = true}; }

 private:
  void insert(project::Project& project) const;
  void erase(project::Project& project) const;
  learn::ExemplarAnnotation exemplar_;
  bool add_;
};

/// The project's render settings (Project::style: `{"strokes": {…}, "paint": {…},
/// "color_optimization": {…}}`, what `plume-cli render` reads) before and after an edit.
class StyleEdit final : public Command {
 public:
  StyleEdit(json::Json before, json::Json after, std::string label)
      : before_(std::move(before)), after_(std::move(after)), label_(std::move(label)) {}
  void apply(project::Project& project) override { project.style = after_; }
  void revert(project::Project& project) override { project.style = before_; }
  std::size_t bytes() const override { return sizeof(*this) + before_.dump().size() + after_.dump().size(); }
  std::string label() const override { return label_; }
  Change change() const override { return {.style = true}; }

 private:
  json::Json before_, after_;
  std::string label_;
};

}  // namespace plume::ui
