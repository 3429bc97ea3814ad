// plume-cli scene commands: info, export-vdb, import, builtins.
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/common.h"
#include "scene/builtin/builtin_scenes.h"
#include "scene/scene.h"
#include "scene/scene_export.h"
#include "scene/scene_file.h"
#include "scene/scene_info.h"
#include "util/error.h"
#include "util/frame_range.h"
#include "util/fs.h"

namespace plume::cli {
namespace {

using json::Json;

int cmdInfo(const Globals& g, const std::string& spec, const std::vector<std::string>& frameArgs) {
  ProgressPrinter progress(g);
  plume::RunContext ctx = makeContext(g, progress);
  plume::scene::Scene scene = plume::scene::openScene(spec, ctx);
  std::vector<int> frames;
  for (const std::string& f : frameArgs)
    for (int v : plume::parseFrameRange(f).frames()) frames.push_back(v);
  Json d = plume::scene::describeScene(scene, frames, ctx);
  emit(g, d, plume::scene::formatSceneDescription(d));
  return 0;
}

int cmdExport(const Globals& g, const std::string& spec, const std::string& dir, const std::string& frames, bool half) {
  ProgressPrinter progress(g);
  plume::RunContext ctx = makeContext(g, progress);
  plume::scene::Scene scene = plume::scene::openScene(spec, ctx);
  plume::scene::ExportOptions o;
  o.halfPrecision = half;
  if (!frames.empty()) {
    plume::FrameRange r = plume::parseFrameRange(frames);
    if (r.step != 1) throw plume::UsageError("export-vdb exports consecutive frames: --frames A:B without a step");
    o.frameStart = r.first;
    o.frameEnd = r.last;
  }
  Json doc = plume::scene::exportScene(scene, dir, o, ctx);
  Json summary = {{"scene", spec}, {"out", dir}, {"scene_file", dir + "/scene.json"}, {"frames", doc["frames"]}};
  emit(g, summary, fmt::format("exported {} to {} (scene file {}/scene.json)\n", spec, dir, dir));
  return 0;
}

int cmdImport(const Globals& g, const std::string& input, const std::string& output) {
  std::filesystem::path in(input);
  if (std::filesystem::is_directory(in)) in /= "scene.json";
  Json doc = plume::json::parseFile(in, plume::json::kBlenderExport);
  if (!plume::scene::isBlenderDataExport(doc))
    throw plume::InputError("not a Blender data export (expected keys 'domain', 'vdb_files', 'camera')",
                            {.file = in.string()});
  Json converted = plume::scene::convertBlenderDataExport(doc, in);
  // Paths in the converted document are relative to the input; rebase them onto the output (the
  // volume's files and every surface's OBJ).
  const std::filesystem::path outDir = std::filesystem::absolute(output).parent_path();
  const auto rebase = [&](Json& path) {
    path = std::filesystem::relative(std::filesystem::absolute(in.parent_path()) / path.get<std::string>(), outDir).string();
  };
  rebase(converted["volume"]["files"]);
  if (converted.contains("surfaces"))
    for (Json& surface : converted["surfaces"])
      for (const char* key : {"obj", "obj_sequence"})
        if (surface.contains(key)) rebase(surface[key]);
  // Read it back before writing, so a file Plume cannot open is never produced.
  plume::scene::sceneFromJson(converted, in.string(), in.parent_path());
  plume::fs::writeTextAtomically(output, converted.dump(1));
  emit(g, {{"input", in.string()}, {"output", output}}, fmt::format("wrote {}\n", output));
  return 0;
}

int cmdBuiltins(const Globals& g) {
  Json list = Json::array();
  std::string text;
  for (const auto& b : plume::scene::builtin::builtinScenes()) {
    Json opts = Json::array();
    text += fmt::format("builtin:{:<14} {}\n", b.name, b.description);
    for (const auto& o : b.options) {
      opts.push_back({{"key", o.key}, {"default", o.defaultValue}, {"help", o.help}});
      text += fmt::format("    {:<18} {:<12} {}\n", o.key, o.defaultValue, o.help);
    }
    list.push_back({{"name", b.name}, {"description", b.description}, {"options", opts}});
  }
  emit(g, list, text);
  return 0;
}

}  // namespace

void registerSceneCommands(CLI::App& app, Globals& g, Action& selected) {
  struct Opts {
    std::string scene, dir, frames, input, output;
    std::vector<std::string> infoFrames;
    bool half = false;
  };
  auto o = std::make_shared<Opts>();

  auto* info = app.add_subcommand("info", "frames, grids (bbox, voxel size, range), cameras, lights, surfaces");
  info->add_option("SCENE", o->scene, "builtin:NAME, a scene file or a folder with scene.json")->required();
  info->add_option("--frame,--frames", o->infoFrames, "frames to inspect (N or A:B[:S]; default: the middle frame)");
  addCommand(info, g, selected, [&g, o] { return cmdInfo(g, o->scene, o->infoFrames); });

  auto* exp = app.add_subcommand("export-vdb", "write a scene as a VDB sequence plus a Plume scene file");
  exp->add_option("SCENE", o->scene)->required();
  exp->add_option("DIR", o->dir)->required();
  exp->add_option("--frames", o->frames, "A:B (default: all)");
  exp->add_flag("--half", o->half, "half-precision grids");
  addCommand(exp, g, selected, [&g, o] { return cmdExport(g, o->scene, o->dir, o->frames, o->half); });

  auto* imp =
      app.add_subcommand("import", "convert a Blender data export (../shared/data scene.json) into a Plume scene file");
  imp->add_option("INPUT", o->input, "scene.json or its folder")->required();
  imp->add_option("OUTPUT", o->output, "Plume scene file to write")->required();
  addCommand(imp, g, selected, [&g, o] { return cmdImport(g, o->input, o->output); });

  auto* builtins = app.add_subcommand("builtins", "list the builtin scenes and their options");
  addCommand(builtins, g, selected, [&g] { return cmdBuiltins(g); });
}

}  // namespace plume::cli
