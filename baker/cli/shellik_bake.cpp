// shellik-bake: the baker's command line, for artists and build pipelines.
//
//   shellik-bake IN.glb -o OUT.shk [--description bake.json] [--levels 500,150]
//                [--handle NAME=V,V,...] [--report report.json] ...
//   shellik-bake --validate ASSET
//
// Exit codes (a build system can act on them):
//   0  success
//   1  bad command line
//   2  bad input: unreadable or malformed file, a mesh the shell cannot use,
//      a description that does not fit the mesh
//   3  the bake itself failed (numerical failure)
//   4  the output could not be written (nothing is left behind)
//   5  --validate: the asset is invalid
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "shellik/asset.h"
#include "shellik/baker/asset_writer.h"
#include "shellik/baker/bake.h"
#include "shellik/baker/import.h"
#include "shellik/baker/import_assimp.h"
#include "shellik/baker/import_extras.h"
#include "shellik/baker/import_skinned.h"
#include "shellik/version.h"

namespace {

using namespace shellik;

// 6: the importer's child process (Assimp's formats) crashed, ran out of
// memory or of time: the file may be hostile or simply too big for the
// limits (--import-memory-mib, --import-seconds), not malformed as such.
enum Exit : int {
  kExitOk = 0, kExitUsage = 1, kExitInput = 2, kExitBake = 3, kExitOutput = 4, kExitInvalid = 5, kExitImporter = 6
};

// "shellik-bake 0.1.0 (asset format 1)": the library's version (shellik/version.h).
std::string version_line() {
  return std::string("shellik-bake ") + shellik::version() + " (asset format " +
         std::to_string(asset::kFormatVersion) + ")";
}

bool read_text(const std::string& path, std::string* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream s;
  s << in.rdbuf();
  *out = s.str();
  return static_cast<bool>(in) || in.eof();
}

bool read_bytes(const std::string& path, std::vector<std::byte>* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) return false;
  in.seekg(0);
  out->resize(static_cast<std::size_t>(size));
  in.read(reinterpret_cast<char*>(out->data()), size);
  return static_cast<bool>(in);
}

// "NAME=1,2,3" → name and indices.
bool parse_index_handle(const std::string& text, baker::HandleSpec* spec) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 >= text.size()) return false;
  spec->name = text.substr(0, eq);
  std::stringstream list(text.substr(eq + 1));
  std::string item;
  while (std::getline(list, item, ',')) {
    try {
      std::size_t used = 0;
      const long v = std::stol(item, &used);
      if (used != item.size() || v < 0 || v > INT32_MAX) return false;
      spec->vertices.push_back(static_cast<std::int32_t>(v));
    } catch (...) {
      return false;
    }
  }
  return !spec->vertices.empty();
}

// "NAME=VALUE" → both.
bool split_pair(const std::string& text, std::string* name, std::string* value) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 >= text.size()) return false;
  *name = text.substr(0, eq);
  *value = text.substr(eq + 1);
  return true;
}

// "Walk" (default times), "Walk@0.5,1.25" (seconds) or "Walk/4" (every 4th frame at 30 fps).
bool parse_clip(const std::string& text, baker::ClipSample* out) {
  const auto at = text.find('@'), slash = text.find('/');
  try {
    if (at != std::string::npos) {
      out->clip = text.substr(0, at);
      std::stringstream list(text.substr(at + 1));
      std::string item;
      while (std::getline(list, item, ',')) {
        std::size_t used = 0;
        out->times.push_back(std::stod(item, &used));
        if (used != item.size()) return false;
      }
      return !out->clip.empty() && !out->times.empty();
    }
    if (slash != std::string::npos) {
      out->clip = text.substr(0, slash);
      std::size_t used = 0;
      out->every_n_frames = std::stoi(text.substr(slash + 1), &used);
      return !out->clip.empty() && used == text.size() - slash - 1 && out->every_n_frames > 0;
    }
  } catch (...) {
    return false;
  }
  out->clip = text;
  return !text.empty();
}

int validate_asset(const std::string& path) {
  std::vector<std::byte> bytes;
  if (!read_bytes(path, &bytes)) {
    std::fprintf(stderr, "shellik-bake: cannot read '%s'\n", path.c_str());
    return kExitInput;
  }
  Asset asset;
  const Status s = Asset::open(bytes, &asset);
  if (!s.ok()) {
    std::fprintf(stderr, "shellik-bake: %s: invalid asset (%s): %s\n", path.c_str(), to_string(s.code()), s.message());
    return kExitInvalid;
  }
  std::printf("%s: valid shellik asset, format version %u, %zu bytes\n", path.c_str(), asset.version(), bytes.size());
  if (!asset.writer().empty())
    std::printf("  written by: %.*s\n", static_cast<int>(asset.writer().size()), asset.writer().data());
  std::printf("  render mesh: %u vertices, %u triangles (%u shell vertices after welding and splitting)\n",
              asset.render_vertex_count(), asset.render_triangle_count(), asset.shell_vertex_count());
  std::printf("  render parts (%u):", asset.render_part_count());
  for (std::uint32_t p = 0; p < asset.render_part_count(); ++p) {
    const RenderPartView part = asset.render_part(p);
    std::printf(" '%.*s'[vertices %u+%u, triangles %u+%u]", static_cast<int>(part.name.size()), part.name.data(),
                part.first_vertex, part.vertex_count, part.first_triangle, part.triangle_count);
  }
  std::printf("\n  examples (%u):", asset.example_count());
  for (std::uint32_t i = 0; i < asset.example_count(); ++i)
    std::printf(" %.*s", static_cast<int>(asset.example_name(i).size()), asset.example_name(i).data());
  std::printf("\n  handles (%u):", asset.handle_count());
  for (std::uint32_t h = 0; h < asset.handle_count(); ++h)
    std::printf(" %.*s[%zu%s]", static_cast<int>(asset.handle_name(h).size()), asset.handle_name(h).data(),
                asset.handle_shell_vertices(h).size(),
                asset.handle_kind(h) == asset::HandleKind::kFrozen ? ", frozen" : "");
  std::printf("\n");
  for (std::uint32_t l = 0; l < asset.level_count(); ++l) {
    const ShellModel& m = asset.level(l).model;
    std::printf("  level %u: %d vertices, %d edges (%d of them glue), %zu bend terms, %d dropped by the ±π rule", l,
                m.vertex_count(), m.edge_count(), m.topology().glue_edge_count(), m.bend_edges().size(),
                m.dropped_bend_count());
    if (m.region_count() > 1) std::printf(", %d regions (%zu touching pairs)", m.region_count(), m.region_adjacency().size());
    std::printf("\n");
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  // Past a file size limit (ulimit -f, RLIMIT_FSIZE) the kernel sends SIGXFSZ,
  // which by default kills the process mid-write and leaves the temporary
  // file behind. Ignored, the write fails with EFBIG instead, handled like a
  // full disk (ENOSPC): exit code 4, nothing left, an old output untouched.
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{"shellik-bake: bakes a render mesh and its example poses (glTF morph targets or skinned clips, OBJ files, "
               "or FBX, Collada, X, MD2, MD5, SMD, B3D, MS3D and the rest through Assimp) into a "
               "shellik asset (.shk) for the runtime.\nExit codes: 0 ok, 1 bad command line, 2 bad input, 3 bake "
               "failed, 4 output not written, 5 invalid asset (--validate), 6 the importer's process crashed or ran out of "
               "memory or time (--import-memory-mib, --import-seconds).",
               "shellik-bake"};
  std::string input, output, description_file, report_file, validate_file, stiffness_attribute, inertia_attribute;
  std::vector<std::int32_t> levels;
  bool register_examples = false;
  std::vector<std::string> index_handles, node_handles, attribute_handles, frozen_handles, excluded, pose_files;
  std::int32_t threads = 0, regions = 0;
  std::string region_method;
  double margin = -1;
  bool quiet = false;
  app.add_option("input", input,
                 "glTF/GLB with morph targets or skinned clips, a reference OBJ (with --pose), or any format Assimp "
                 "reads (FBX, DAE, X, MD2, MD3, MD5, SMD, B3D, MS3D, ...)");
  app.add_option("-o,--output", output, "asset to write (.shk); written atomically, never half");
  app.add_option("-d,--description", description_file, "bake description (JSON, see docs/BAKING.md); flags override it");
  app.add_option("--levels", levels, "coarse vertex counts, e.g. --levels 500,150 (default: by mesh size); a count above the mesh's keeps the whole shell as level 0 (full-resolution solves)")
      ->delimiter(',');
  app.add_option("--handle", index_handles, "a handle from render vertex indices: NAME=V,V,... (repeatable)");
  app.add_option("--handle-node", node_handles,
                 "a handle from the vertices nearest a glTF node: NAME=NODE or NAME=NODE:COUNT (repeatable)");
  app.add_option("--handle-attribute", attribute_handles,
                 "a handle from a vertex attribute (> 0.5 selects): NAME=ATTRIBUTE (repeatable)");
  app.add_option("--frozen", frozen_handles, "a frozen region (held at rest) from vertex indices: NAME=V,V,...");
  app.add_option("--stiffness-attribute", stiffness_attribute, "vertex attribute that scales the stiffness (> 0)");
  app.add_option("--inertia-attribute", inertia_attribute,
                 "vertex attribute in [0, 1]: the dynamic mode's inertia (0 the body, 1 ears, tails, cloth)");
  app.add_option("--regions", regions,
                 "mix the examples per region: up to N regions per level, 1..64 (default 1: one mix for the whole "
                 "body)");
  app.add_option("--region-method", region_method,
                 "how regions are found: motion (vertices that move together across the examples, default) or rest "
                 "(the rest pose alone)");
  app.add_option("--exclude-example", excluded, "leave an example out, by name (repeatable)");
  app.add_flag("--register-examples", register_examples,
               "register every example rigidly onto the rest pose (files that place poses arbitrarily)");
  std::vector<std::string> clips;
  app.add_option("--clip", clips,
                 "skinned glTF: sample a clip as example poses: NAME (8 times), NAME@T,T,... (seconds) or NAME/N "
                 "(every Nth frame at 30 fps); repeatable. A skinned file without morph targets samples every clip");
  app.add_option("--pose", pose_files,
                 "OBJ input, or a static mesh of another format: one file per example pose, same connectivity "
                 "(repeatable)");
  std::vector<std::int32_t> keyframes;
  app.add_option("--keyframe", keyframes,
                 "MD2/MD3/MDL/MDC: these frames as example poses, e.g. --keyframe 40,46,53 (or --clip run for an "
                 "MD2 animation's frames)")
      ->delimiter(',');
  std::string up_axis, mirror_axis;
  app.add_option("--mirror", mirror_axis,
                 "Assimp formats: mirror along x, y or z (triangles reversed), for a file that comes in as its own "
                 "mirror image");
  app.add_option("--up", up_axis,
                 "Assimp formats: the file's up axis as Assimp reads it (+x -x +y -y +z -z), turned to glTF's +y; "
                 "default: what the file or its format says");
  std::string mesh_choice;
  std::vector<std::int32_t> primitive_choice;
  app.add_option("--mesh", mesh_choice,
                 "glTF morph targets: the one mesh to read, by name or index (default: mesh 0 and every mesh sharing its "
                 "morph targets by name); the others are listed as left out");
  app.add_option("--primitive", primitive_choice,
                 "glTF morph targets: the primitives of that mesh to merge, in this order, e.g. --primitive 0,2 "
                 "(default: all, in file order)")
      ->delimiter(',');
  app.add_option("--bend-drop-margin", margin, "radians; hinges whose example angles come this close to ±π lose bending");
  baker::ImportIsolation isolation;
  app.add_option("--import-memory-mib", isolation.memory_mib,
                 "Assimp formats: the importer's process may use this much memory beyond its start, in MiB (default "
                 "2048); past it the bake stops with exit code 6")
      ->check(CLI::Range(std::size_t{16}, std::size_t{1} << 20));
  app.add_option("--import-seconds", isolation.seconds,
                 "Assimp formats: wall-clock seconds per read of the file (default 120); past it exit code 6")
      ->check(CLI::Range(0.1, 86400.0));
  bool import_in_process = false;
  app.add_flag("--import-in-process", import_in_process,
               "Assimp formats: read the file in the baker's own process, without the limits (debugging, timing); "
               "a hostile file can then take the machine's memory");
  app.add_option("--threads", threads, "worker threads for the binding (default 2)");
  app.add_option("--report", report_file, "write a JSON report: counts, decimation error, timings, sizes");
  app.add_option("--validate", validate_file, "check an existing asset and print what it holds (no bake)");
  app.add_flag("-q,--quiet", quiet, "no progress output");
  app.set_version_flag("--version", version_line());
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitUsage;
  }

  if (!validate_file.empty()) return validate_asset(validate_file);
  if (input.empty() || output.empty()) {
    std::fprintf(stderr, "shellik-bake: give an input file and -o OUTPUT.shk (or --validate ASSET); see --help\n");
    return kExitUsage;
  }

  baker::BakeDescription description;
  if (!description_file.empty()) {
    std::string text;
    if (!read_text(description_file, &text)) {
      std::fprintf(stderr, "shellik-bake: cannot read the description '%s'\n", description_file.c_str());
      return kExitInput;
    }
    if (Status s = baker::parse_bake_description(text, description_file, &description); !s.ok()) {
      std::fprintf(stderr, "shellik-bake: %s\n", s.message());
      return kExitInput;
    }
  }
  if (!levels.empty()) description.levels = levels;
  if (!stiffness_attribute.empty()) description.stiffness_attribute = stiffness_attribute;
  if (!inertia_attribute.empty()) description.inertia_attribute = inertia_attribute;
  if (regions != 0) description.regions = regions;
  if (!region_method.empty()) description.region_method = region_method;
  if (margin >= 0) description.bend_drop_margin = margin;
  if (threads > 0) description.threads = threads;
  for (const std::string& e : excluded) description.exclude_examples.push_back(e);
  if (register_examples) description.register_examples = true;
  auto add_handle = [&](baker::HandleSpec spec) {
    for (auto& h : description.handles)
      if (h.name == spec.name) {  // a flag overrides the file's handle of that name
        h = std::move(spec);
        return;
      }
    description.handles.push_back(std::move(spec));
  };
  for (const auto& [list, frozen] : {std::pair{&index_handles, false}, std::pair{&frozen_handles, true}})
    for (const std::string& text : *list) {
      baker::HandleSpec spec;
      if (!parse_index_handle(text, &spec)) {
        std::fprintf(stderr, "shellik-bake: '%s' is not NAME=V,V,... with vertex indices\n", text.c_str());
        return kExitUsage;
      }
      spec.frozen = frozen;
      add_handle(std::move(spec));
    }
  for (const std::string& text : node_handles) {
    baker::HandleSpec spec;
    std::string value;
    if (!split_pair(text, &spec.name, &value)) {
      std::fprintf(stderr, "shellik-bake: '%s' is not NAME=NODE[:COUNT]\n", text.c_str());
      return kExitUsage;
    }
    const auto colon = value.rfind(':');
    spec.node = value;
    if (colon != std::string::npos) {
      spec.node = value.substr(0, colon);
      try {
        spec.node_vertex_count = std::stoi(value.substr(colon + 1));
      } catch (...) {
        std::fprintf(stderr, "shellik-bake: '%s': the count after ':' is not a number\n", text.c_str());
        return kExitUsage;
      }
    }
    add_handle(std::move(spec));
  }
  for (const std::string& text : attribute_handles) {
    baker::HandleSpec spec;
    if (!split_pair(text, &spec.name, &spec.attribute)) {
      std::fprintf(stderr, "shellik-bake: '%s' is not NAME=ATTRIBUTE\n", text.c_str());
      return kExitUsage;
    }
    add_handle(std::move(spec));
  }

  const auto start = std::chrono::steady_clock::now();
  auto progress = [&](const char* step, double) {
    if (quiet) return;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "[%7.2f s] %s\n", s, step);
  };

  // Import.
  progress("import", 0);
  PoseSet poses;
  baker::BakeExtras extras;
  const std::string extension = std::filesystem::path(input).extension().string();
  Status s;
  std::vector<baker::ClipSample> clip_samples;
  for (const std::string& text : clips) {
    baker::ClipSample clip;
    if (!parse_clip(text, &clip)) {
      std::fprintf(stderr, "shellik-bake: '%s' is not NAME, NAME@T,T,... or NAME/N\n", text.c_str());
      return kExitUsage;
    }
    clip_samples.push_back(std::move(clip));
  }
  const bool through_assimp = baker::is_assimp_input(input);  // every format but glTF and OBJ
  if ((!keyframes.empty() || !up_axis.empty() || !mirror_axis.empty()) && !through_assimp) {
    std::fprintf(stderr, "shellik-bake: --keyframe, --up and --mirror are for the formats read through Assimp (not glTF or OBJ)\n");
    return kExitUsage;
  }
  if (through_assimp) {
    if (!mesh_choice.empty() || !primitive_choice.empty() || !node_handles.empty() || !attribute_handles.empty() ||
        !stiffness_attribute.empty() || !inertia_attribute.empty()) {
      std::fprintf(stderr, "shellik-bake: --mesh, --primitive, --handle-node, --handle-attribute, "
                           "--stiffness-attribute and --inertia-attribute read glTF nodes and attributes; for %s give handles as "
                           "--handle NAME=V,V,...\n", extension.c_str());
      return kExitUsage;
    }
    baker::AssimpImportOptions options;
    options.samples = clip_samples;
    options.keyframes.assign(keyframes.begin(), keyframes.end());
    options.pose_files = pose_files;
    options.up = up_axis;
    options.mirror = mirror_axis;
    options.isolation = isolation;
    options.isolation.child_process = !import_in_process;
    std::vector<std::string> notes;
    s = baker::import_pose_set_assimp(input, options, &poses, &notes);
    if (s.ok() && !quiet)
      for (const std::string& note : notes) std::fprintf(stderr, "shellik-bake: %s: %s\n", input.c_str(), note.c_str());
  } else if (extension == ".obj" || extension == ".OBJ") {
    if (!mesh_choice.empty() || !primitive_choice.empty()) {
      std::fprintf(stderr, "shellik-bake: --mesh and --primitive are for glTF input\n");
      return kExitUsage;
    }
    s = baker::import_pose_set_obj(input, pose_files, &poses);
  } else {
    if (!pose_files.empty()) {
      std::fprintf(stderr, "shellik-bake: --pose is for OBJ input only\n");
      return kExitUsage;
    }
    const baker::GltfSelection selection{mesh_choice, primitive_choice};
    const bool selects = !mesh_choice.empty() || !primitive_choice.empty();
    if (selects && !clips.empty()) {
      std::fprintf(stderr, "shellik-bake: --mesh and --primitive choose a morph-target mesh; a skinned file's "
                           "--clip reads the first mesh with a skin\n");
      return kExitUsage;
    }
    baker::SkinnedImportOptions skinned;
    skinned.samples = clip_samples;
    baker::ExtrasMesh posed = baker::ExtrasMesh::kFirstMesh;
    if (!clips.empty()) {
      s = baker::import_pose_set_skinned(input, skinned, &poses);
      posed = baker::ExtrasMesh::kSkinnedMesh;
    } else {
      std::vector<std::string> notes;
      s = baker::import_pose_set_gltf(input, selection, &poses, &notes);
      if (s.ok() && !quiet)
        for (const std::string& note : notes) std::fprintf(stderr, "shellik-bake: %s: %s\n", input.c_str(), note.c_str());
      // No morph targets: a skinned character's clips are its examples.
      if (s.ok() && poses.examples.empty() && !selects) {
        PoseSet sampled;
        if (baker::import_pose_set_skinned(input, skinned, &sampled).ok()) {
          poses = std::move(sampled);
          posed = baker::ExtrasMesh::kSkinnedMesh;
        }
      }
    }
    if (s.ok()) s = baker::import_gltf_extras(input, posed, selection, &extras);
  }
  if (!s.ok()) {
    std::fprintf(stderr, "shellik-bake: %s (%s)\n", s.message(), to_string(s.code()));
    return s.code() == ErrorCode::kImporterFailed ? kExitImporter : kExitInput;
  }

  std::vector<std::byte> bytes;
  baker::BakeReport report;
  s = baker::bake(poses, extras, description, &bytes, &report, progress);
  if (!s.ok()) {
    std::fprintf(stderr, "shellik-bake: %s: %s (%s)\n", input.c_str(), s.message(), to_string(s.code()));
    return s.code() == ErrorCode::kNumericalFailure ? kExitBake : kExitInput;
  }
  if (Status w = baker::write_file_atomically(output, bytes); !w.ok()) {
    std::fprintf(stderr, "shellik-bake: %s\n", w.message());
    return kExitOutput;
  }
  if (!report_file.empty()) {
    const std::string json = baker::report_to_json(report);
    if (Status w = baker::write_file_atomically(report_file, std::as_bytes(std::span(json.data(), json.size())));
        !w.ok()) {
      std::fprintf(stderr, "shellik-bake: %s\n", w.message());
      return kExitOutput;
    }
  }
  if (!quiet) {
    std::fprintf(stderr, "shellik-bake: wrote %s (%zu bytes): %d render vertices, %d examples, %d handles, levels",
                 output.c_str(), bytes.size(), report.render_vertices, report.examples, report.handles);
    for (const auto& l : report.levels) std::fprintf(stderr, " %d", l.vertices);
    std::fprintf(stderr, "\n");
    if (report.welded_triangles_dropped > 0)
      std::fprintf(stderr, "shellik-bake: %d triangles left out of the shell: welding their seams made them degenerate "
                   "(the render mesh keeps them)\n", report.welded_triangles_dropped);
    const baker::ShellRepairReport& repair = report.shell_repair;
    if (repair.path != "as given") {
      // What the baker changed to get a usable shell: the artist should know.
      std::fprintf(stderr, "shellik-bake: shell repaired (%s):", repair.path.c_str());
      if (repair.added_vertices > 0)
        std::fprintf(stderr, " %d non-manifold or flipped edges cut, %d vertices split into %d more copies (tied by glue);",
                     repair.cut_edges, repair.split_vertices, repair.added_vertices);
      std::fprintf(stderr, " %d pieces, %d of them glued to the body as loose parts (no handle, no shared point)",
                   repair.components, repair.glued_parts);
      for (std::size_t l = 0; l < report.levels.size(); ++l)
        std::fprintf(stderr, "%s level %zu %d glue edges", l ? "," : ";", l, report.levels[l].glue_edges);
      std::fprintf(stderr, "\n");
    }
    if (report.render_parts.size() > 1) {
      std::fprintf(stderr, "shellik-bake: %zu render parts, split the outputs by them:", report.render_parts.size());
      for (std::size_t p = 0; p < report.render_parts.size(); ++p)
        std::fprintf(stderr, "%s '%s' %u vertices", p ? "," : "", report.render_parts[p].name.c_str(),
                     report.render_parts[p].vertex_count);
      std::fprintf(stderr, "\n");
    }
  }
  return kExitOk;
}
