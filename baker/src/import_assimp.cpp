// The Assimp path of the baker (import_assimp.h): reads the file, copies the
// scene (assimp_scene.cpp), then chooses the examples by what the file has.
#include "shellik/baker/import_assimp.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <cstdlib>
#include <cstring>
#include <memory>

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "assimp_scene.h"
#include "assimp_wire.h"
#include "clip_times.h"
#include "file_io.h"
#include "import_isolated.h"
#include "keyframe_headers.h"

namespace shellik::baker {
namespace {

using detail::AssimpModel;

std::string lower_extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  if (!e.empty() && e[0] == '.') e.erase(0, 1);
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}

// Where a file's bytes come from: a path (Assimp opens it, and the files it
// refers to), or memory with a format hint.
struct Source {
  std::string path;                         // ReadFile's, when bytes is empty
  std::string shown;                        // the name in messages
  std::string extension;                    // lower case, no dot
  std::span<const std::byte> bytes;         // memory input
};

// Assimp's steps: triangulate polygons; check the data structure (Assimp's
// own validation). No welding (every vertex is kept: the baker welds the
// shell) and no pretransform (the baker evaluates the nodes itself).
constexpr unsigned kAssimpSteps = aiProcess_Triangulate | aiProcess_ValidateDataStructure;

Status read_model_here(const Source& source, int keyframe, AssimpModel* model) {
  Assimp::Importer importer;
  // One keyframe per import for MD2/MD3/MDL/MDC (and SMD's animation frames).
  importer.SetPropertyInteger(AI_CONFIG_IMPORT_GLOBAL_KEYFRAME, keyframe);
  // Cameras and lights are no geometry; the baker takes the mesh as it is.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_READ_CAMERAS, false);
  importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_READ_LIGHTS, false);
  const aiScene* scene = nullptr;
  if (source.bytes.empty()) {
    scene = importer.ReadFile(source.path, kAssimpSteps);
  } else {
    scene = importer.ReadFileFromMemory(source.bytes.data(), source.bytes.size(), kAssimpSteps,
                                        source.extension.c_str());
  }
  if (scene == nullptr)
    return Status::error(ErrorCode::kInvalidArgument, "%s: Assimp cannot read it: %s", source.shown.c_str(),
                         importer.GetErrorString());
  if ((scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0 || scene->mNumMeshes == 0)
    return Status::error(ErrorCode::kEmptyMesh, "%s: the file holds no mesh (Assimp read %u meshes%s)",
                         source.shown.c_str(), scene->mNumMeshes,
                         (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0 ? ", an incomplete scene" : "");
  return detail::copy_assimp_scene(*scene, source.shown, model);
}

// A read as the importer's worker process gets it: the source (its path,
// name, extension and, for memory input, its bytes) and the keyframe.
void put_text(std::vector<unsigned char>* out, const std::string& text) {
  const auto n = static_cast<std::uint64_t>(text.size());
  const auto* b = reinterpret_cast<const unsigned char*>(&n);
  out->insert(out->end(), b, b + 8);
  out->insert(out->end(), text.begin(), text.end());
}

bool get_text(std::span<const unsigned char>* in, std::string* text) {
  std::uint64_t n = 0;
  if (in->size() < 8) return false;
  std::memcpy(&n, in->data(), 8);
  if (n > in->size() - 8) return false;
  text->assign(reinterpret_cast<const char*>(in->data() + 8), static_cast<std::size_t>(n));
  *in = in->subspan(8 + static_cast<std::size_t>(n));
  return true;
}

// What the worker runs: read_model_here, the copy sent back as bytes.
Status serve_read(std::span<const unsigned char> request, std::vector<unsigned char>* reply) {
  Source source;
  std::string bytes, keyframe;
  if (!get_text(&request, &source.path) || !get_text(&request, &source.shown) ||
      !get_text(&request, &source.extension) || !get_text(&request, &bytes) || !get_text(&request, &keyframe))
    return Status::error(ErrorCode::kInvalidArgument, "the importer's request does not read");
  source.bytes = std::as_bytes(std::span(bytes.data(), bytes.size()));
  AssimpModel model;
  if (Status s = read_model_here(source, std::atoi(keyframe.c_str()), &model); !s.ok()) return s;
  detail::write_assimp_model(model, reply);
  return Status::ok_status();
}

// read_model_here in the importer's worker process (import_isolated.h), its
// copy of the scene sent back as bytes and read with every count and index
// checked.
Status read_model(const Source& source, int keyframe, const ImportIsolation& isolation, AssimpModel* model) {
  if (!isolation.child_process) return read_model_here(source, keyframe, model);
  std::vector<unsigned char> request, bytes;
  put_text(&request, source.path);
  put_text(&request, source.shown);
  put_text(&request, source.extension);
  put_text(&request, std::string(reinterpret_cast<const char*>(source.bytes.data()), source.bytes.size()));
  put_text(&request, std::to_string(keyframe));
  if (Status s = detail::run_in_worker(isolation, source.shown, serve_read, request, &bytes); !s.ok()) return s;
  return detail::read_assimp_model(bytes, source.shown, model);
}

// The rotation (and scale) that takes the file's frame to glTF's: the up
// axis to +Y, right-handed kept (a proper rotation), metres.
Status to_gltf_frame(const AssimpModel& model, const std::string& extension, const std::string& up,
                     Eigen::Matrix3d* out, std::string* said) {
  int axis = 1, sign = 1;
  if (!up.empty()) {
    if (up.size() != 2 || (up[0] != '+' && up[0] != '-') || up[1] < 'x' || up[1] > 'z')
      return Status::error(ErrorCode::kInvalidArgument, "up axis \"%s\": expected +x, -x, +y, -y, +z or -z",
                           up.c_str());
    axis = up[1] - 'x';
    sign = up[0] == '-' ? -1 : 1;
    *said = "the up axis given (" + up + ")";
  } else if (model.up_axis >= 0) {
    axis = model.up_axis;
    sign = model.up_sign;
    *said = std::string("the file's UpAxis (") + (sign < 0 ? "-" : "+") + static_cast<char>('x' + axis) + ")";
  } else if (extension == "smd") {
    // Valve's SMD is +Z up and Assimp leaves it so. (Assimp's Quake loaders,
    // MD2 and the rest, already turn their +Z up to +Y.)
    axis = 2;
    *said = "the format's convention (+z up)";
  } else {
    *said = "the format's convention as Assimp reads it (+y up)";
  }
  // The rotation taking (sign · e_axis) to +Y by the shortest turn (about X
  // for a z axis, about Z for an x axis; 180° about X for -y).
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d from = sign * Eigen::Vector3d::Unit(axis);
  if (from.isApprox(-Eigen::Vector3d::UnitY())) {
    r = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  } else if (!from.isApprox(Eigen::Vector3d::UnitY())) {
    r = Eigen::Quaterniond::FromTwoVectors(from, Eigen::Vector3d::UnitY()).toRotationMatrix();
    r = r.unaryExpr([](double v) { return std::round(v); });  // exact quarter turns
  }
  *out = model.unit_scale * r;
  return Status::ok_status();
}

// The examples of a keyframe file: which frames, and their names.
Status choose_keyframes(const detail::KeyframeTable& table, const AssimpImportOptions& options,
                        const std::string& file, std::vector<int>* frames, std::vector<std::string>* names) {
  auto frame_name = [&](std::size_t f) {
    return f < table.names.size() && !table.names[f].empty() ? table.names[f] : "frame_" + std::to_string(f);
  };
  for (int k : options.keyframes) {
    if (k < 0 || (table.frame_count > 0 && static_cast<std::size_t>(k) >= table.frame_count))
      return Status::error(ErrorCode::kInvalidArgument, "%s: keyframe %d: the file has frames 0 to %zu", file.c_str(),
                           k, table.frame_count == 0 ? 0 : table.frame_count - 1);
    frames->push_back(k);
    names->push_back(frame_name(static_cast<std::size_t>(k)));
  }
  for (const ClipSample& sample : options.samples) {
    if (!sample.times.empty())
      return Status::error(ErrorCode::kInvalidArgument,
                           "%s: clip \"%s\": a keyframe file's animations are frame runs: NAME or NAME/N, not times",
                           file.c_str(), sample.clip.c_str());
    std::vector<std::size_t> run;
    for (std::size_t f = 0; f < table.names.size(); ++f)
      if (detail::animation_of_frame(table.names[f]) == sample.clip) run.push_back(f);
    if (run.empty()) {
      std::string list;
      for (std::size_t f = 0; f < table.names.size() && list.size() < 200; ++f) {
        const std::string a = detail::animation_of_frame(table.names[f]);
        if (list.find("\"" + a + "\"") == std::string::npos) list += (list.empty() ? "\"" : ", \"") + a + "\"";
      }
      return Status::error(ErrorCode::kInvalidArgument, "%s: no frames of an animation \"%s\"; it has %s",
                           file.c_str(), sample.clip.c_str(), list.empty() ? "no named frames" : list.c_str());
    }
    const std::size_t step = sample.every_n_frames > 0 ? static_cast<std::size_t>(sample.every_n_frames) : 1;
    for (std::size_t i = 0; i < run.size(); i += step) {
      frames->push_back(static_cast<int>(run[i]));
      names->push_back(frame_name(run[i]));
    }
  }
  if (!frames->empty()) return Status::ok_status();
  // Defaults: the first frame of each named animation but the first (frame 0
  // is the rest), or 8 frames spread over the file.
  if (!table.names.empty()) {
    std::string previous = detail::animation_of_frame(table.names[0]);
    for (std::size_t f = 1; f < table.names.size(); ++f) {
      const std::string a = detail::animation_of_frame(table.names[f]);
      if (a != previous) {
        frames->push_back(static_cast<int>(f));
        names->push_back(frame_name(f));
      }
      previous = a;
    }
  }
  if (frames->empty() && table.frame_count > 1) {
    const std::size_t n = std::min<std::size_t>(8, table.frame_count - 1);
    for (std::size_t k = 1; k <= n; ++k) {
      const std::size_t f = k * (table.frame_count - 1) / n;
      frames->push_back(static_cast<int>(f));
      names->push_back(frame_name(f));
    }
  }
  if (frames->empty())
    return Status::error(ErrorCode::kInvalidArgument, "%s: a keyframe file with one frame: give example poses",
                         file.c_str());
  return Status::ok_status();
}

std::string clip_list(const AssimpModel& model) {
  std::string list;
  for (const auto& a : model.animations) list += (list.empty() ? "\"" : ", \"") + a.name + "\"";
  return list.empty() ? "none" : list;
}

int find_animation(const AssimpModel& model, const std::string& name) {
  if (name.size() > 1 && name[0] == '#') {
    try {
      const int i = std::stoi(name.substr(1));
      return i >= 0 && static_cast<std::size_t>(i) < model.animations.size() ? i : -1;
    } catch (...) {
      return -1;
    }
  }
  for (std::size_t i = 0; i < model.animations.size(); ++i)
    if (model.animations[i].name == name) return static_cast<int>(i);
  return -1;
}

// Whether an animation of the model spans time (an SMD reference file or a
// "bind" clip holds one frame: a still, not motion to learn from).
bool moves(const AssimpModel& model) {
  for (const auto& a : model.animations)
    if (a.last_tick > a.first_tick) return true;
  return false;
}

std::string time_label(double t) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3f", t);
  return buffer;
}

bool same_triangles(const AssimpModel& a, const AssimpModel& b) {
  if (a.parts.size() != b.parts.size()) return false;
  for (std::size_t p = 0; p < a.parts.size(); ++p)
    if (a.parts[p].positions.size() != b.parts[p].positions.size() || a.parts[p].triangles != b.parts[p].triangles)
      return false;
  return true;
}

Status import(const Source& source, const AssimpImportOptions& options, PoseSet* out,
              std::vector<std::string>* notes_out) {
  std::vector<std::string> notes;
  const std::string& file = source.shown;
  const detail::KeyframeFormat keyframe_format = detail::keyframe_format(source.extension);
  AssimpModel model;
  if (Status s = read_model(source, 0, options.isolation, &model); !s.ok()) return s;
  if (model.parts.empty())
    return Status::error(ErrorCode::kEmptyMesh, "%s: no mesh of the file has triangles", file.c_str());
  if (!options.mirror.empty() && options.mirror != "x" && options.mirror != "y" && options.mirror != "z")
    return Status::error(ErrorCode::kInvalidArgument, "mirror axis \"%s\": expected x, y or z",
                         options.mirror.c_str());
  Eigen::Matrix3d frame;
  std::string frame_said;
  if (Status s = to_gltf_frame(model, source.extension, options.up, &frame, &frame_said); !s.ok()) return s;

  PoseSet poses;
  std::size_t triangle_count = 0;
  for (const auto& part : model.parts) {
    const auto base = static_cast<std::int32_t>(poses.rest.size());
    RenderPart rp;
    rp.name = part.name;
    rp.first_vertex = static_cast<std::uint32_t>(poses.rest.size());
    rp.vertex_count = static_cast<std::uint32_t>(part.positions.size());
    rp.first_triangle = static_cast<std::uint32_t>(poses.triangles.size());
    rp.triangle_count = static_cast<std::uint32_t>(part.triangles.size());
    rp.source_index = part.mesh_index;
    for (const Triangle& t : part.triangles) poses.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    triangle_count += part.triangles.size();
    poses.rest.resize(poses.rest.size() + part.positions.size());  // filled below
    if (model.parts.size() > 1) poses.parts.push_back(rp);
  }
  auto convert = [&](std::vector<Vec3>* positions) {
    for (Vec3& p : *positions) p = frame * p;
  };
  if (Status s = detail::pose_assimp_model(model, -1, 0, -1, &poses.rest); !s.ok()) return s;
  convert(&poses.rest);

  std::size_t target_count = 0;
  for (const auto& part : model.parts) target_count = std::max(target_count, part.targets.size());
  // Where the examples come from (import_assimp.h's order), decided before
  // any of them is made, so that a --pose the file cannot take is refused
  // at once.
  enum class From { kMorphTargets, kKeyframes, kAnimations, kPoseFiles };
  const From from = target_count > 0 ? From::kMorphTargets
                    : keyframe_format != detail::KeyframeFormat::kNone ? From::kKeyframes
                    : moves(model) || !options.samples.empty()        ? From::kAnimations
                                                                      : From::kPoseFiles;
  if (!options.pose_files.empty() && from != From::kPoseFiles)
    return Status::error(ErrorCode::kInvalidArgument, "%s: --pose is for a static mesh; this file has %s",
                         file.c_str(), from == From::kMorphTargets ? "morph targets"
                                       : from == From::kKeyframes  ? "keyframes"
                                                                   : "animations");
  std::string examples_said;
  if (from == From::kMorphTargets) {
    for (std::size_t t = 0; t < target_count; ++t) {
      std::vector<Vec3> pose;
      if (Status s = detail::pose_assimp_model(model, -1, 0, static_cast<int>(t), &pose); !s.ok()) return s;
      convert(&pose);
      std::string name = "target_" + std::to_string(t);
      for (const auto& part : model.parts)
        if (t < part.target_names.size()) {
          name = part.target_names[t];
          break;
        }
      poses.examples.push_back(std::move(pose));
      poses.names.push_back(std::move(name));
    }
    examples_said = std::to_string(target_count) + " morph targets";
  } else if (from == From::kKeyframes) {
    std::vector<unsigned char> bytes;
    if (source.bytes.empty()) {
      if (Status s = detail::read_whole_file(source.path, &bytes); !s.ok()) return s;
    } else {
      const auto* b = reinterpret_cast<const unsigned char*>(source.bytes.data());
      bytes.assign(b, b + source.bytes.size());
    }
    const detail::KeyframeTable table = detail::read_keyframe_table(keyframe_format, bytes);
    std::vector<int> frames;
    std::vector<std::string> names;
    if (Status s = choose_keyframes(table, options, file, &frames, &names); !s.ok()) return s;
    for (std::size_t k = 0; k < frames.size(); ++k) {
      AssimpModel posed;
      if (Status s = read_model(source, frames[k], options.isolation, &posed); !s.ok()) return s;
      if (!same_triangles(model, posed))
        return Status::error(ErrorCode::kConnectivityMismatch, "%s: keyframe %d has other vertices or triangles "
                             "than frame 0", file.c_str(), frames[k]);
      std::vector<Vec3> pose;
      if (Status s = detail::pose_assimp_model(posed, -1, 0, -1, &pose); !s.ok()) return s;
      convert(&pose);
      poses.examples.push_back(std::move(pose));
      poses.names.push_back(names[k]);
    }
    examples_said = std::to_string(frames.size()) + " keyframes of " + std::to_string(table.frame_count);
  } else if (from == From::kAnimations) {
    std::vector<ClipSample> samples = options.samples;
    if (samples.empty()) {
      for (const auto& a : model.animations) {
        if (a.last_tick > a.first_tick)
          samples.push_back(ClipSample{a.name, {}, 0, 30.0});
        else
          notes.push_back("clip \"" + a.name + "\" has one time only (a bind or reference pose): not sampled");
      }
    }
    if (!options.keyframes.empty())
      return Status::error(ErrorCode::kInvalidArgument, "%s: keyframes are for MD2, MD3, MDL and MDC files; this one "
                           "has animations (clips: %s)", file.c_str(), clip_list(model).c_str());
    for (const ClipSample& sample : samples) {
      const int a = find_animation(model, sample.clip);
      if (a < 0)
        return Status::error(ErrorCode::kInvalidArgument, "%s: no clip \"%s\"; the clips are %s", file.c_str(),
                             sample.clip.c_str(), clip_list(model).c_str());
      const auto& anim = model.animations[static_cast<std::size_t>(a)];
      ClipInfo info{anim.name, anim.first_tick / anim.ticks_per_second, anim.last_tick / anim.ticks_per_second};
      if (info.start < 0) info.start = 0;
      std::vector<double> times;
      if (Status s = sample_times(sample, info, file, &times); !s.ok()) return s;
      for (double t : times) {
        std::vector<Vec3> pose;
        if (Status s = detail::pose_assimp_model(model, a, t, -1, &pose); !s.ok()) return s;
        convert(&pose);
        poses.examples.push_back(std::move(pose));
        poses.names.push_back(anim.name + "@" + time_label(t));
      }
    }
    examples_said = std::to_string(poses.examples.size()) + " samples of " + std::to_string(samples.size()) +
                    " clips (of " + std::to_string(model.animations.size()) + ")";
  } else if (!options.pose_files.empty()) {
    for (const std::string& pose_file : options.pose_files) {
      AssimpModel posed;
      if (Status s = read_model(Source{pose_file, detail::display_name(pose_file), lower_extension(pose_file), {}}, 0, options.isolation, &posed); !s.ok()) return s;
      if (!same_triangles(model, posed))
        return Status::error(ErrorCode::kConnectivityMismatch, "%s: its meshes, vertex counts or triangles differ "
                             "from %s's", pose_file.c_str(), file.c_str());
      std::vector<Vec3> pose;
      if (Status s = detail::pose_assimp_model(posed, -1, 0, -1, &pose); !s.ok()) return s;
      convert(&pose);
      poses.examples.push_back(std::move(pose));
      poses.names.push_back(std::filesystem::path(pose_file).stem().string());
    }
    examples_said = std::to_string(options.pose_files.size()) + " pose files";
  } else {
    return Status::error(ErrorCode::kInvalidArgument,
                         "%s: a static mesh (%zu vertices, %zu triangles): it has no morph targets, keyframes or "
                         "animations to take examples from; give example poses of the same connectivity with --pose",
                         file.c_str(), poses.rest.size(), triangle_count);
  }
  if (!options.mirror.empty()) {
    const int axis = options.mirror[0] - 'x';
    for (std::vector<Vec3>* pose : {&poses.rest}) for (Vec3& p : *pose) p[axis] = -p[axis];
    for (auto& pose : poses.examples) for (Vec3& p : pose) p[axis] = -p[axis];
    for (Triangle& t : poses.triangles) std::swap(t[1], t[2]);
    notes.push_back("mirrored along " + options.mirror + " (triangles reversed to face out)");
  }
  notes.push_back("read through Assimp: " + std::to_string(model.parts.size()) + " meshes merged, " +
                  std::to_string(poses.rest.size()) + " vertices, " + std::to_string(triangle_count) + " triangles");
  notes.push_back("examples: " + examples_said);
  notes.push_back("axes: " + frame_said + " turned to glTF's +y up" +
                  (model.unit_scale != 1 ? ", units scaled by " + std::to_string(model.unit_scale) + " to metres"
                                         : std::string()));
  for (std::string& n : model.notes) notes.push_back(std::move(n));
  notes.push_back("left out: materials, textures, UVs and normals (the render mesh's normals come from the shell), "
                  "cameras and lights");
  *out = std::move(poses);
  if (notes_out != nullptr) *notes_out = std::move(notes);
  return Status::ok_status();
}

}  // namespace

bool is_assimp_input(const std::string& path) {
  const std::string e = lower_extension(path);
  if (e.empty() || e == "gltf" || e == "glb" || e == "obj") return false;
  Assimp::Importer importer;
  return importer.IsExtensionSupported("." + e);
}

Status import_pose_set_assimp(const std::string& path, const AssimpImportOptions& options, PoseSet* out,
                              std::vector<std::string>* notes) {
  if (out == nullptr) return Status::error(ErrorCode::kInvalidArgument, "import_pose_set_assimp: output is null");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return Status::error(ErrorCode::kInvalidArgument, "%s: %s", detail::display_name(path).c_str(),
                         std::filesystem::exists(path, ec) ? "not a regular file" : "no such file");
  return import(Source{path, detail::display_name(path), lower_extension(path), {}}, options, out, notes);
}

Status list_assimp_clips(const std::string& path, std::vector<ClipInfo>* clips, const ImportIsolation& isolation) {
  if (clips == nullptr) return Status::error(ErrorCode::kInvalidArgument, "list_assimp_clips: output is null");
  AssimpModel model;
  if (Status s = read_model(Source{path, detail::display_name(path), lower_extension(path), {}}, 0, isolation, &model);
      !s.ok())
    return s;
  clips->clear();
  for (const auto& a : model.animations)
    clips->push_back(ClipInfo{a.name, std::max(0.0, a.first_tick / a.ticks_per_second), a.last_tick / a.ticks_per_second});
  return Status::ok_status();
}

Status import_pose_set_assimp_memory(std::span<const std::byte> bytes, const std::string& extension,
                                     const AssimpImportOptions& options, PoseSet* out,
                                     std::vector<std::string>* notes) {
  if (out == nullptr) return Status::error(ErrorCode::kInvalidArgument, "import_pose_set_assimp: output is null");
  if (bytes.empty()) return Status::error(ErrorCode::kInvalidArgument, "<memory>.%s: no bytes", extension.c_str());
  return import(Source{"", "<memory>." + extension, lower_extension("x." + extension), bytes}, options, out, notes);
}

}  // namespace shellik::baker
