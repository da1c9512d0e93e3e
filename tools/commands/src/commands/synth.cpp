// `ropetrack synth SCENE OUTDIR [--force]` / `ropetrack synth --family NAME --seed K OUTDIR`: writes a
// synthetic scene with ground truth as a `tum:` folder.
#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "ropetrack/synthetic/scene.hpp"
#include "cli_checks.hpp"
#include "command.hpp"

namespace ropetrack::commands {
namespace {

struct SynthFlags {
  std::string scene;
  std::string out_dir;
  int frames = 0;
  bool no_noise = false;
  unsigned seed = 1;
  bool seed_given = false;
  std::string family;
  bool list = false;
  bool force = false;
};

// A folder that holds anything is not written into unless --force: the scene's files would mix
// with what is there (an older scene's images beside the new index files).
void check_out_dir(const std::string& dir, bool force) {
  std::error_code ec;
  const auto status = std::filesystem::status(dir, ec);
  if (!std::filesystem::exists(status)) return;  // created
  if (!std::filesystem::is_directory(status)) throw std::runtime_error(dir + ": exists and is not a folder");
  if (force || std::filesystem::is_empty(dir, ec)) return;
  throw std::runtime_error(dir +
                           ": folder is not empty (give an empty or new folder, or --force to write into it: "
                           "files of the same names are replaced, others are left)");
}

std::string scene_list() {
  std::string list;
  for (const std::string& name : synthetic::Scene::names()) list += (list.empty() ? "" : ", ") + name;
  for (const std::string& family : synthetic::Scene::families()) list += ", family:" + family + ":SEED";
  return list;
}

// The scene to write: SCENE, or family:NAME:SEED from --family and --seed. For a family scene the
// seed drives both the draw and the noise, so a --seed that differs from the name's is refused.
std::string scene_name(SynthFlags& f) {
  if (!f.family.empty()) {
    if (!f.out_dir.empty())
      throw std::runtime_error("give a SCENE or --family, not both ('" + f.scene + "' and --family " + f.family + ")");
    f.out_dir = f.scene;
    return "family:" + f.family + ":" + std::to_string(f.seed);
  }
  const std::string prefix = "family:";
  if (f.seed_given && f.scene.rfind(prefix, 0) == 0) {
    const std::string seed = f.scene.substr(f.scene.rfind(':') + 1);
    if (seed != std::to_string(f.seed))
      throw std::runtime_error("--seed " + std::to_string(f.seed) + " differs from the seed of '" + f.scene +
                               "' (a family scene's seed is also its noise seed: give it once)");
  }
  return f.scene;
}

const CommandRegistration kSynth(
    "synth", "write a synthetic scene (RGB-D frames + ground truth) as a tum: folder",
    [](CLI::App& sub) -> CommandAction {
      auto flags = std::make_shared<SynthFlags>();
      sub.add_option("scene", flags->scene, "scene name (see --list)");
      sub.add_option("outdir", flags->out_dir, "output folder (created; refused if not empty, unless --force)");
      sub.add_option("--frames", flags->frames, "number of frames (default: the scene's length)")
          ->check(non_negative());
      sub.add_flag("--no-noise", flags->no_noise, "no depth or colour noise (exact mm depth)");
      sub.add_option("--seed", flags->seed,
                     "noise seed (default 1); with --family the family seed, which draws the scene and is also "
                     "its noise seed (a family:NAME:SEED scene's noise seed is its SEED)")
          ->each([flags](const std::string&) { flags->seed_given = true; });
      sub.add_option(
          "--family", flags->family,
          "write the scene of family NAME drawn from --seed (the same as SCENE family:NAME:SEED); see --list");
      sub.add_flag("--list", flags->list, "list the scenes and the scene families with one line each and exit");
      sub.add_flag("--force", flags->force, "write into a folder that is not empty");
      return [flags]() -> int {
        if (flags->list) {
          for (const std::string& name : synthetic::Scene::names())
            std::cout << name << "  " << synthetic::Scene::make(name).description() << "\n";
          for (const std::string& family : synthetic::Scene::families())
            std::cout << "family:" << family << ":SEED  scene family: " << synthetic::Scene::family_description(family)
                      << "\n";
          return 0;
        }
        const std::string name = scene_name(*flags);
        if (name.empty() || flags->out_dir.empty()) {
          std::cerr << "ropetrack synth: usage: ropetrack synth SCENE OUTDIR [--frames N] "
                       "[--no-noise] [--seed S] | --family NAME --seed K OUTDIR | --list\n  scenes: "
                    << scene_list() << "\n";
          return 1;
        }
        check_out_dir(flags->out_dir, flags->force);
        synthetic::SceneOptions options;
        options.frames = flags->frames;
        options.depth_noise = !flags->no_noise;
        options.color_noise = !flags->no_noise;
        options.seed = flags->seed;
        // An unknown name throws std::invalid_argument listing the scenes; main reports it, exit 1.
        const synthetic::Scene scene = synthetic::Scene::make(name, options);
        synthetic::write_tum(scene, flags->out_dir);
        std::cout << "wrote " << scene.frame_count() << " frames of '" << scene.name() << "' ("
                  << scene.background_frames() << " background) to " << flags->out_dir << "\n";
        if (!scene.parameters().empty())
          std::cout << scene.description() << "\nrope radius " << scene.rope_radius() * 1e3
                    << " mm: track it with --config " << flags->out_dir
                    << "/scene.yaml (or --set rope.radius=" << scene.rope_radius() << ")\n";
        return 0;
      };
    });

}  // namespace
}  // namespace ropetrack::commands
