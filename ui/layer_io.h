#pragma once
/// Painted layers in and out of the app (issue 14): a layer exported as a PNG to paint on in
/// Krita or Photoshop, and a picture painted there imported into a layer as one undoable step.
/// UI-free: the editor and the tests call these.
#include <filesystem>
#include <memory>
#include <string>

#include "project/project.h"
#include "ui/commands.h"
#include "util/image.h"

namespace plume::ui {

/// A picture file as a layer of `kind` for an exemplar of width × height: colour and region
/// layers RGBA (a grey picture gives grey RGB, a picture without alpha gets alpha 1), masks one
/// channel (the mean of the picture's colour channels). Values are taken as the file holds them
/// (sRGB-encoded for PNG), as the app paints them. Throws InputError naming the file when it
/// cannot be read or its size is not the exemplar's.
Image layerFromFile(const std::filesystem::path& file, LayerKind kind, int width, int height);

/// The command that replaces `frame`'s layer of `kind` with the picture in `file` (undoable).
std::unique_ptr<LayerPatch> importLayerCommand(const project::Project& project, int frame, LayerKind kind,
                                               const std::filesystem::path& file);

/// The command that replaces `frame`'s layer of `kind` (an exemplar of the project) with `after`,
/// which has the exemplar's size and the kind's channels (layerChannels).
std::unique_ptr<LayerPatch> replaceLayerCommand(const project::Project& project, int frame, LayerKind kind,
                                                const Image& after, std::string label);

/// Writes the layer as a PNG (8-bit, straight alpha, values as painted). Refuses (InputError) an
/// existing file — Plume never overwrites a file it did not write — and an empty layer.
void exportLayer(const Image& layer, LayerKind kind, const std::filesystem::path& file);

}  // namespace plume::ui
