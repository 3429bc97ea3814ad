#pragma once
/// The project's palette as undoable edits: the named region labels (one exact colour each,
/// painted by the region brush into every exemplar's region layer) and the colour swatches.
/// A label's colour is its identity in the layers, so recolouring a label repaints its pixels in
/// every exemplar, and removing one clears its pixels (unlabelled) — both in the same undo step
/// as the list's change. Commands are made here and executed by the caller.
#include <memory>
#include <optional>
#include <string>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "project/project.h"
#include "ui/commands.h"

namespace plume::ui {

/// Colours for new labels: well apart in hue, saturated, none already used by a label.
glm::vec3 nextLabelColor(const project::Project& project);

/// Adds a label at the end of the list. Null when its colour is taken by another label.
std::unique_ptr<Command> addLabel(const project::Project& project, project::RegionLabel label);
/// Renames label `index` (null when the name is unchanged).
std::unique_ptr<Command> renameLabel(const project::Project& project, int index, const std::string& name);
/// Gives label `index` a new colour and repaints its pixels in every region layer. Null when the
/// colour is unchanged or taken by another label.
std::unique_ptr<Command> recolorLabel(const project::Project& project, int index, glm::vec3 color);
/// Removes label `index` from the list and clears its pixels in every region layer.
std::unique_ptr<Command> removeLabel(const project::Project& project, int index);

/// Adds a swatch (null when the same colour is a swatch already, to 8 bits).
std::unique_ptr<Command> addSwatch(const project::Project& project, glm::vec3 color);
std::unique_ptr<Command> removeSwatch(const project::Project& project, int index);

/// The label painted at layer pixel `p` of the frame's region layer: its index in the list, or
/// nothing (unlabelled, outside, or a colour no label names).
std::optional<int> labelAt(const project::Project& project, int frame, glm::vec2 p);

}  // namespace plume::ui
