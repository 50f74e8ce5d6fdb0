// Skinned glTF import: copies the node hierarchy, the skin, the skinned mesh
// and the animations out of the file (validating each on the way), then
// evaluates them at any (clip, time). See import_skinned.h for the formulas.
#include "shellik/baker/import_skinned.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "clip_times.h"
#include "file_io.h"
#include "gltf_animation.h"
#include "gltf_read.h"

namespace shellik::baker {

using detail::accessor_element;
using detail::component_name;
using detail::kFloat;
using detail::kUnsignedByte;
using detail::kUnsignedShort;
using detail::read_accessor;
using detail::type_name;
using detail::Where;
using Mat4 = Eigen::Matrix4d;

namespace {

enum class Path { kTranslation, kRotation, kScale };

struct Node {
  int parent = -1;
  bool has_matrix = false;
  Mat4 matrix = Mat4::Identity();  // when has_matrix
  NodeTrs trs;                     // otherwise
};

struct Channel {
  int node = 0;
  Path path = Path::kTranslation;
  detail::Sampler sampler;
};

struct Clip {
  std::vector<Channel> channels;
};

// The merged primitives.
struct MeshData {
  std::vector<Vec3> positions;
  std::vector<Triangle> triangles;
  std::vector<std::size_t> influence_begin{0};  // vertex_count + 1 offsets into influences
  std::vector<JointInfluence> influences;
  std::vector<RenderPart> parts;  // one per primitive, in order
};


Mat4 trs_matrix(const NodeTrs& trs) {
  Mat4 m = Mat4::Identity();
  m.topLeftCorner<3, 3>() = trs.rotation.toRotationMatrix() * trs.scale.asDiagonal();
  m.topRightCorner<3, 1>() = trs.translation;
  return m;
}

bool all_finite(const std::vector<double>& values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

// A normalised integer component as glTF defines it (§3.11, "normalized").
double normalised(double raw, int component_type) {
  switch (component_type) {
    case detail::kByte:
      return std::max(raw / 127.0, -1.0);
    case kUnsignedByte:
      return raw / 255.0;
    case detail::kShort:
      return std::max(raw / 32767.0, -1.0);
    case kUnsignedShort:
      return raw / 65535.0;
    default:
      return raw;
  }
}

// Looks up accessor `index`, checks its type and component type (one of
// `components`) and reads it.
Status typed_accessor(const tinygltf::Model& model, int index, const Where& where, int type,
                      std::initializer_list<int> components, const char* expected,
                      const tinygltf::Accessor** accessor, std::vector<double>* values) {
  if (index < 0 || static_cast<std::size_t>(index) >= model.accessors.size()) {
    return Status::error(ErrorCode::kInvalidArgument,
                         "%s: %s: does not exist (the file has %zu accessors)", where.file.c_str(),
                         where.element.c_str(), model.accessors.size());
  }
  const tinygltf::Accessor& a = model.accessors[static_cast<std::size_t>(index)];
  if (a.type != type ||
      std::find(components.begin(), components.end(), a.componentType) == components.end()) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: %s: is %s %s, expected %s",
                         where.file.c_str(), where.element.c_str(), component_name(a.componentType),
                         type_name(a.type), expected);
  }
  *accessor = &a;
  return read_accessor(model, a, where, values);
}

Status non_finite(const std::string& file, const std::string& element, const char* what) {
  return Status::error(ErrorCode::kNonFiniteInput, "%s: %s: %s is NaN or Inf", file.c_str(),
                       element.c_str(), what);
}

// --------------------------------------------------------------- nodes

Status read_nodes(const tinygltf::Model& model, const std::string& file, std::vector<Node>* out,
                  std::vector<std::string>* names, std::vector<int>* order) {
  const std::size_t n = model.nodes.size();
  std::vector<Node> nodes(n);
  names->assign(n, std::string());
  for (std::size_t i = 0; i < n; ++i) {
    const tinygltf::Node& src = model.nodes[i];
    const std::string element = "node " + std::to_string(i);
    (*names)[i] = src.name;
    Node& node = nodes[i];
    const auto check_size = [&](const std::vector<double>& v, std::size_t size, const char* what) {
      if (!v.empty() && v.size() != size) {
        return Status::error(ErrorCode::kInvalidArgument,
                             "%s: %s: %s has %zu numbers, expected %zu", file.c_str(),
                             element.c_str(), what, v.size(), size);
      }
      if (!all_finite(v)) return non_finite(file, element, what);
      return Status::ok_status();
    };
    Status s = check_size(src.matrix, 16, "matrix");
    if (s.ok()) s = check_size(src.translation, 3, "translation");
    if (s.ok()) s = check_size(src.rotation, 4, "rotation");
    if (s.ok()) s = check_size(src.scale, 3, "scale");
    if (!s.ok()) return s;
    if (!src.matrix.empty()) {
      node.has_matrix = true;
      for (int k = 0; k < 16; ++k)
        node.matrix(k % 4, k / 4) = src.matrix[static_cast<std::size_t>(k)];
    }
    if (!src.translation.empty()) {
      node.trs.translation = Vec3(src.translation[0], src.translation[1], src.translation[2]);
    }
    if (!src.rotation.empty()) {
      const Eigen::Quaterniond q(src.rotation[3], src.rotation[0], src.rotation[1],
                                 src.rotation[2]);
      if (q.norm() < 1e-12) {
        return Status::error(ErrorCode::kInvalidArgument, "%s: %s: rotation is a zero quaternion",
                             file.c_str(), element.c_str());
      }
      node.trs.rotation = q.normalized();
    }
    if (!src.scale.empty()) node.trs.scale = Vec3(src.scale[0], src.scale[1], src.scale[2]);
    if (node.has_matrix) node.trs = NodeTrs();  // glTF: matrix or TRS, never both
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (const int child : model.nodes[i].children) {
      if (child < 0 || static_cast<std::size_t>(child) >= n) {
        return Status::error(ErrorCode::kIndexOutOfRange,
                             "%s: node %zu: child %d does not exist (the file has %zu nodes)",
                             file.c_str(), i, child, n);
      }
      Node& c = nodes[static_cast<std::size_t>(child)];
      if (c.parent >= 0 || static_cast<std::size_t>(child) == i) {
        return Status::error(ErrorCode::kInvalidArgument,
                             "%s: node %d: is a child of node %d and of node %zu (the node "
                             "hierarchy must be a forest)",
                             file.c_str(), child, c.parent, i);
      }
      c.parent = static_cast<int>(i);
    }
  }
  // Parents before children: breadth first from the roots; a node not reached
  // lies on a cycle.
  order->clear();
  order->reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (nodes[i].parent < 0) order->push_back(static_cast<int>(i));
  }
  for (std::size_t k = 0; k < order->size(); ++k) {
    for (const int child : model.nodes[static_cast<std::size_t>((*order)[k])].children) {
      order->push_back(child);
    }
  }
  if (order->size() != n) {
    std::vector<bool> reached(n, false);
    for (const int i : *order) reached[static_cast<std::size_t>(i)] = true;
    const auto first = std::find(reached.begin(), reached.end(), false) - reached.begin();
    return Status::error(ErrorCode::kInvalidArgument,
                         "%s: node %td: lies on a cycle of the node hierarchy", file.c_str(),
                         first);
  }
  *out = std::move(nodes);
  return Status::ok_status();
}

// --------------------------------------------------------------- animations

Status read_interpolation(const std::string& name, const std::string& file,
                          const std::string& element, detail::Interpolation* out) {
  if (name.empty() || name == "LINEAR") {
    *out = detail::Interpolation::kLinear;
  } else if (name == "STEP") {
    *out = detail::Interpolation::kStep;
  } else if (name == "CUBICSPLINE") {
    *out = detail::Interpolation::kCubicSpline;
  } else {
    return Status::error(ErrorCode::kInvalidArgument,
                         "%s: %s: interpolation \"%s\" is not LINEAR, STEP or CUBICSPLINE",
                         file.c_str(), element.c_str(), name.c_str());
  }
  return Status::ok_status();
}

Status read_channel(const tinygltf::Model& model, const tinygltf::Animation& animation,
                    const tinygltf::AnimationChannel& ch, Path path, const std::string& file,
                    const std::string& element, const std::vector<Node>& nodes, Channel* out) {
  if (ch.target_node < 0 || static_cast<std::size_t>(ch.target_node) >= nodes.size()) {
    return Status::error(ErrorCode::kIndexOutOfRange,
                         "%s: %s: target node %d does not exist (the file has %zu nodes)",
                         file.c_str(), element.c_str(), ch.target_node, nodes.size());
  }
  if (nodes[static_cast<std::size_t>(ch.target_node)].has_matrix) {
    return Status::error(ErrorCode::kInvalidArgument,
                         "%s: %s: targets node %d, which has a matrix (animated nodes must use "
                         "translation/rotation/scale)",
                         file.c_str(), element.c_str(), ch.target_node);
  }
  if (ch.sampler < 0 || static_cast<std::size_t>(ch.sampler) >= animation.samplers.size()) {
    return Status::error(ErrorCode::kIndexOutOfRange,
                         "%s: %s: sampler %d does not exist (the animation has %zu)", file.c_str(),
                         element.c_str(), ch.sampler, animation.samplers.size());
  }
  const tinygltf::AnimationSampler& src = animation.samplers[static_cast<std::size_t>(ch.sampler)];
  const std::string sampler_element = element + " sampler " + std::to_string(ch.sampler);
  Channel channel;
  channel.node = ch.target_node;
  channel.path = path;
  detail::Sampler& sampler = channel.sampler;
  Status s = read_interpolation(src.interpolation, file, sampler_element, &sampler.interpolation);
  if (!s.ok()) return s;

  const Where in_where{file, accessor_element(sampler_element + " input", src.input)};
  const tinygltf::Accessor* in_accessor = nullptr;
  s = typed_accessor(model, src.input, in_where, TINYGLTF_TYPE_SCALAR, {kFloat}, "FLOAT SCALAR",
                     &in_accessor, &sampler.input);
  if (!s.ok()) return s;
  if (sampler.input.empty()) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: %s: no keyframes", file.c_str(),
                         in_where.element.c_str());
  }
  if (!all_finite(sampler.input)) return non_finite(file, in_where.element, "a keyframe time");
  for (std::size_t k = 1; k < sampler.input.size(); ++k) {
    if (!(sampler.input[k] > sampler.input[k - 1])) {
      return Status::error(ErrorCode::kInvalidArgument,
                           "%s: %s: keyframe time %zu (%g) does not follow time %zu (%g)",
                           file.c_str(), in_where.element.c_str(), k, sampler.input[k], k - 1,
                           sampler.input[k - 1]);
    }
  }

  const Where out_where{file, accessor_element(sampler_element + " output", src.output)};
  const tinygltf::Accessor* out_accessor = nullptr;
  if (path == Path::kRotation) {
    sampler.width = 4;
    sampler.rotation = true;
    s = typed_accessor(model, src.output, out_where, TINYGLTF_TYPE_VEC4,
                       {kFloat, detail::kByte, kUnsignedByte, detail::kShort, kUnsignedShort},
                       "a FLOAT or normalised integer VEC4", &out_accessor, &sampler.output);
    if (!s.ok()) return s;
    for (double& v : sampler.output) v = normalised(v, out_accessor->componentType);
  } else {
    sampler.width = 3;
    s = typed_accessor(model, src.output, out_where, TINYGLTF_TYPE_VEC3, {kFloat}, "FLOAT VEC3",
                       &out_accessor, &sampler.output);
    if (!s.ok()) return s;
  }
  const std::size_t per_key = sampler.interpolation == detail::Interpolation::kCubicSpline ? 3 : 1;
  if (out_accessor->count != per_key * sampler.input.size()) {
    return Status::error(ErrorCode::kInvalidArgument,
                         "%s: %s: %zu elements, the %zu keyframes with %s need %zu", file.c_str(),
                         out_where.element.c_str(), out_accessor->count, sampler.input.size(),
                         src.interpolation.empty() ? "LINEAR" : src.interpolation.c_str(),
                         per_key * sampler.input.size());
  }
  if (!all_finite(sampler.output)) return non_finite(file, out_where.element, "a keyframe value");
  *out = std::move(channel);
  return Status::ok_status();
}

Status read_animations(const tinygltf::Model& model, const std::string& file,
                       const std::vector<Node>& nodes, std::vector<Clip>* clips,
                       std::vector<ClipInfo>* infos) {
  clips->clear();
  infos->clear();
  for (std::size_t a = 0; a < model.animations.size(); ++a) {
    const tinygltf::Animation& animation = model.animations[a];
    ClipInfo info;
    info.name = animation.name.empty() ? "animation_" + std::to_string(a) : animation.name;
    Clip clip;
    double start = std::numeric_limits<double>::infinity();
    double end = -std::numeric_limits<double>::infinity();
    for (std::size_t c = 0; c < animation.channels.size(); ++c) {
      const tinygltf::AnimationChannel& ch = animation.channels[c];
      Path path;
      if (ch.target_path == "translation") {
        path = Path::kTranslation;
      } else if (ch.target_path == "rotation") {
        path = Path::kRotation;
      } else if (ch.target_path == "scale") {
        path = Path::kScale;
      } else {
        continue;  // "weights" (morph targets are not applied) or an extension's path
      }
      if (ch.target_node < 0) continue;  // no node: an extension's target, ignored
      const std::string element =
          "animation " + std::to_string(a) + " (" + info.name + ") channel " + std::to_string(c);
      Channel channel;
      Status s = read_channel(model, animation, ch, path, file, element, nodes, &channel);
      if (!s.ok()) return s;
      start = std::min(start, channel.sampler.input.front());
      end = std::max(end, channel.sampler.input.back());
      clip.channels.push_back(std::move(channel));
    }
    info.start = clip.channels.empty() ? 0.0 : start;
    info.end = clip.channels.empty() ? 0.0 : end;
    clips->push_back(std::move(clip));
    infos->push_back(std::move(info));
  }
  return Status::ok_status();
}

}  // namespace

// --------------------------------------------------------------- SkinnedGltf

struct SkinnedGltf::Impl {
  std::string file;
  int mesh_node = -1;
  std::vector<int> mesh_nodes;  // mesh_node, then the other nodes with its skin
  std::vector<Node> nodes;
  std::vector<std::string> names;
  std::vector<int> order;  // parents before children
  std::vector<int> joints;
  std::vector<Mat4> inverse_bind;
  MeshData mesh;
  std::vector<ClipInfo> clip_infos;
  std::vector<Clip> clips;

  Status check_request(int clip, double time) const {
    if (clip < -1 || clip >= static_cast<int>(clips.size())) {
      return Status::error(ErrorCode::kInvalidArgument,
                           "%s: clip %d does not exist (the file has %zu)", file.c_str(), clip,
                           clips.size());
    }
    if (!std::isfinite(time)) {
      return Status::error(ErrorCode::kInvalidArgument, "%s: clip %d: time %g is not finite",
                           file.c_str(), clip, time);
    }
    return Status::ok_status();
  }

  // Local TRS of every node with the clip applied (matrix nodes keep identity TRS).
  void local_trs(int clip, double time, std::vector<NodeTrs>* trs) const {
    trs->resize(nodes.size());
    for (std::size_t i = 0; i < nodes.size(); ++i) (*trs)[i] = nodes[i].trs;
    if (clip < 0) return;
    std::array<double, 4> v{};
    for (const Channel& ch : clips[static_cast<std::size_t>(clip)].channels) {
      detail::evaluate(ch.sampler, time, &v);
      NodeTrs& t = (*trs)[static_cast<std::size_t>(ch.node)];
      switch (ch.path) {
        case Path::kTranslation:
          t.translation = Vec3(v[0], v[1], v[2]);
          break;
        case Path::kRotation:
          t.rotation = Eigen::Quaterniond(v[3], v[0], v[1], v[2]);
          break;
        case Path::kScale:
          t.scale = Vec3(v[0], v[1], v[2]);
          break;
      }
    }
  }

  void globals(int clip, double time, std::vector<Mat4>* out) const {
    std::vector<NodeTrs> trs;
    local_trs(clip, time, &trs);
    out->assign(nodes.size(), Mat4::Identity());
    for (const int i : order) {
      const auto u = static_cast<std::size_t>(i);
      const Mat4 local = nodes[u].has_matrix ? nodes[u].matrix : trs_matrix(trs[u]);
      (*out)[u] =
          nodes[u].parent < 0 ? local : (*out)[static_cast<std::size_t>(nodes[u].parent)] * local;
    }
  }

  Status joint_matrices(int clip, double time, std::vector<Mat4>* out) const {
    std::vector<Mat4> g;
    globals(clip, time, &g);
    const Mat4& mesh_global = g[static_cast<std::size_t>(mesh_node)];
    const double det = mesh_global.topLeftCorner<3, 3>().determinant();
    if (!std::isfinite(det) || std::abs(det) < 1e-300) {
      return Status::error(ErrorCode::kInvalidArgument,
                           "%s: node %d (the skinned mesh): global transform is singular at "
                           "clip %d time %g",
                           file.c_str(), mesh_node, clip, time);
    }
    const Mat4 mesh_inverse = mesh_global.inverse();
    out->resize(joints.size());
    for (std::size_t j = 0; j < joints.size(); ++j) {
      (*out)[j] = mesh_inverse * g[static_cast<std::size_t>(joints[j])] * inverse_bind[j];
      if (!(*out)[j].allFinite()) {
        return Status::error(ErrorCode::kNonFiniteInput,
                             "%s: skin joint %zu (node %d): joint matrix is NaN or Inf at clip %d "
                             "time %g",
                             file.c_str(), j, joints[j], clip, time);
      }
    }
    return Status::ok_status();
  }
};

SkinnedGltf::SkinnedGltf() : impl_(std::make_unique<Impl>()) {}
SkinnedGltf::~SkinnedGltf() = default;
SkinnedGltf::SkinnedGltf(SkinnedGltf&&) noexcept = default;
SkinnedGltf& SkinnedGltf::operator=(SkinnedGltf&&) noexcept = default;

const std::string& SkinnedGltf::file() const { return impl_->file; }
int SkinnedGltf::mesh_node() const { return impl_->mesh_node; }
const std::vector<int>& SkinnedGltf::mesh_nodes() const { return impl_->mesh_nodes; }
std::size_t SkinnedGltf::node_count() const { return impl_->nodes.size(); }
const std::vector<std::string>& SkinnedGltf::node_names() const { return impl_->names; }
const std::vector<int>& SkinnedGltf::joints() const { return impl_->joints; }
const std::vector<Vec3>& SkinnedGltf::bind_positions() const { return impl_->mesh.positions; }
const std::vector<Triangle>& SkinnedGltf::triangles() const { return impl_->mesh.triangles; }
const std::vector<RenderPart>& SkinnedGltf::parts() const { return impl_->mesh.parts; }
const std::vector<ClipInfo>& SkinnedGltf::clips() const { return impl_->clip_infos; }

std::span<const JointInfluence> SkinnedGltf::influences(std::size_t vertex) const {
  if (vertex + 1 >= impl_->mesh.influence_begin.size()) return {};
  const std::size_t b = impl_->mesh.influence_begin[vertex];
  return std::span<const JointInfluence>(impl_->mesh.influences)
      .subspan(b, impl_->mesh.influence_begin[vertex + 1] - b);
}

int SkinnedGltf::find_clip(std::string_view name) const {
  const auto& infos = impl_->clip_infos;
  for (std::size_t i = 0; i < infos.size(); ++i) {
    if (infos[i].name == name) return static_cast<int>(i);
  }
  if (name.size() > 1 && name[0] == '#') {
    int index = 0;
    for (const char c : name.substr(1)) {
      if (c < '0' || c > '9' || index > 100000000) return -1;
      index = index * 10 + (c - '0');
    }
    if (static_cast<std::size_t>(index) < infos.size()) return index;
  }
  return -1;
}

Status SkinnedGltf::node_trs(int clip, double time, int node, NodeTrs* out) const {
  Status s = impl_->check_request(clip, time);
  if (!s.ok()) return s;
  if (node < 0 || static_cast<std::size_t>(node) >= impl_->nodes.size()) {
    return Status::error(ErrorCode::kInvalidArgument,
                         "%s: node %d does not exist (the file has %zu)", impl_->file.c_str(), node,
                         impl_->nodes.size());
  }
  if (impl_->nodes[static_cast<std::size_t>(node)].has_matrix) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: node %d: has a matrix, not TRS",
                         impl_->file.c_str(), node);
  }
  std::vector<NodeTrs> trs;
  impl_->local_trs(clip, time, &trs);
  *out = trs[static_cast<std::size_t>(node)];
  return Status::ok_status();
}

Status SkinnedGltf::node_globals(int clip, double time, std::vector<Mat4>* globals) const {
  Status s = impl_->check_request(clip, time);
  if (!s.ok()) return s;
  impl_->globals(clip, time, globals);
  return Status::ok_status();
}

Status SkinnedGltf::joint_matrices(int clip, double time, std::vector<Mat4>* matrices) const {
  Status s = impl_->check_request(clip, time);
  if (!s.ok()) return s;
  return impl_->joint_matrices(clip, time, matrices);
}

Status SkinnedGltf::skin(int clip, double time, std::vector<Vec3>* positions) const {
  Status s = impl_->check_request(clip, time);
  if (!s.ok()) return s;
  std::vector<Mat4> m;
  s = impl_->joint_matrices(clip, time, &m);
  if (!s.ok()) return s;
  const std::size_t n = impl_->mesh.positions.size();
  std::vector<Vec3> out(n);
  for (std::size_t v = 0; v < n; ++v) {
    const Eigen::Vector4d p = impl_->mesh.positions[v].homogeneous();
    Eigen::Vector4d q = Eigen::Vector4d::Zero();
    for (std::size_t k = impl_->mesh.influence_begin[v]; k < impl_->mesh.influence_begin[v + 1];
         ++k) {
      const JointInfluence& inf = impl_->mesh.influences[k];
      q += inf.weight * (m[static_cast<std::size_t>(inf.joint)] * p);
    }
    out[v] = q.head<3>();
    if (!out[v].allFinite()) {
      return Status::error(ErrorCode::kNonFiniteInput,
                           "%s: vertex %zu: skinned to NaN or Inf at "
                           "clip %d time %g",
                           impl_->file.c_str(), v, clip, time);
    }
  }
  *positions = std::move(out);
  return Status::ok_status();
}

namespace {

// Reads one primitive's POSITION, triangles and influences, appending them
// (indices offset by the vertices already read).
Status read_primitive(const tinygltf::Model& model, const tinygltf::Primitive& prim,
                      const std::string& file, const std::string& prim_name,
                      std::size_t joint_count, MeshData* mesh);

}  // namespace

Status SkinnedGltf::load(const std::string& path, int mesh_node, SkinnedGltf* out) {
  const std::string file = detail::display_name(path);
  if (out == nullptr) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: output SkinnedGltf is null",
                         file.c_str());
  }
  tinygltf::Model model;
  Status s = detail::load_model(path, file, &model);
  if (!s.ok()) return s;

  auto impl = std::make_unique<Impl>();
  impl->file = file;
  s = read_nodes(model, file, &impl->nodes, &impl->names, &impl->order);
  if (!s.ok()) return s;

  // The skinned mesh node.
  const std::size_t node_count = model.nodes.size();
  if (mesh_node < 0) {
    for (std::size_t i = 0; i < node_count && mesh_node < 0; ++i) {
      if (model.nodes[i].mesh >= 0 && model.nodes[i].skin >= 0) mesh_node = static_cast<int>(i);
    }
    if (mesh_node < 0) {
      return Status::error(ErrorCode::kInvalidArgument,
                           "%s: no skin: no node has both a mesh and a skin (%zu nodes, %zu "
                           "skins)",
                           file.c_str(), node_count, model.skins.size());
    }
  } else if (static_cast<std::size_t>(mesh_node) >= node_count) {
    return Status::error(ErrorCode::kInvalidArgument,
                         "%s: node %d does not exist (the file has %zu nodes)", file.c_str(),
                         mesh_node, node_count);
  }
  const tinygltf::Node& node = model.nodes[static_cast<std::size_t>(mesh_node)];
  const std::string node_element = "node " + std::to_string(mesh_node);
  if (node.mesh < 0 || node.skin < 0) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: %s: has no %s", file.c_str(),
                         node_element.c_str(), node.mesh < 0 ? "mesh" : "skin");
  }
  if (static_cast<std::size_t>(node.mesh) >= model.meshes.size() ||
      static_cast<std::size_t>(node.skin) >= model.skins.size()) {
    const bool bad_mesh = static_cast<std::size_t>(node.mesh) >= model.meshes.size();
    return Status::error(
        ErrorCode::kIndexOutOfRange, "%s: %s: %s %d does not exist (the file has %zu)",
        file.c_str(), node_element.c_str(), bad_mesh ? "mesh" : "skin",
        bad_mesh ? node.mesh : node.skin, bad_mesh ? model.meshes.size() : model.skins.size());
  }
  impl->mesh_node = mesh_node;

  // The skin.
  const tinygltf::Skin& skin = model.skins[static_cast<std::size_t>(node.skin)];
  const std::string skin_element = "skin " + std::to_string(node.skin);
  if (skin.joints.empty()) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: %s: has no joints", file.c_str(),
                         skin_element.c_str());
  }
  for (std::size_t j = 0; j < skin.joints.size(); ++j) {
    if (skin.joints[j] < 0 || static_cast<std::size_t>(skin.joints[j]) >= node_count) {
      return Status::error(ErrorCode::kIndexOutOfRange,
                           "%s: %s: joint %zu is node %d, which does not exist (the file has %zu "
                           "nodes)",
                           file.c_str(), skin_element.c_str(), j, skin.joints[j], node_count);
    }
  }
  impl->joints = skin.joints;
  impl->inverse_bind.assign(skin.joints.size(), Mat4::Identity());
  if (skin.inverseBindMatrices >= 0) {
    const Where where{
        file, accessor_element(skin_element + " inverseBindMatrices", skin.inverseBindMatrices)};
    const tinygltf::Accessor* accessor = nullptr;
    std::vector<double> values;
    s = typed_accessor(model, skin.inverseBindMatrices, where, TINYGLTF_TYPE_MAT4, {kFloat},
                       "FLOAT MAT4", &accessor, &values);
    if (!s.ok()) return s;
    if (accessor->count < skin.joints.size()) {
      return Status::error(ErrorCode::kInvalidArgument, "%s: %s: %zu matrices for %zu joints",
                           file.c_str(), where.element.c_str(), accessor->count,
                           skin.joints.size());
    }
    for (std::size_t j = 0; j < skin.joints.size(); ++j) {
      for (std::size_t k = 0; k < 16; ++k) {
        const double v = values[16 * j + k];
        if (!std::isfinite(v)) {
          return Status::error(ErrorCode::kNonFiniteInput, "%s: %s: matrix %zu is NaN or Inf",
                               file.c_str(), where.element.c_str(), j);
        }
        impl->inverse_bind[j](static_cast<Eigen::Index>(k % 4), static_cast<Eigen::Index>(k / 4)) =
            v;
      }
    }
  }

  // The mesh, all primitives merged, then those of every other node skinned
  // by the same skin (a character split into body, head and clothes meshes),
  // in node order. They all go through this node's joint matrices: glTF
  // ignores a skinned mesh node's own transform, so the frame is the same.
  std::vector<int> mesh_nodes{mesh_node};
  for (std::size_t i = 0; i < node_count; ++i)
    if (static_cast<int>(i) != mesh_node && model.nodes[i].skin == node.skin && model.nodes[i].mesh >= 0)
      mesh_nodes.push_back(static_cast<int>(i));
  for (const int n : mesh_nodes) {
    const tinygltf::Node& part_node = model.nodes[static_cast<std::size_t>(n)];
    if (static_cast<std::size_t>(part_node.mesh) >= model.meshes.size()) {
      return Status::error(ErrorCode::kIndexOutOfRange, "%s: node %d: mesh %d does not exist (the file has %zu)",
                           file.c_str(), n, part_node.mesh, model.meshes.size());
    }
    const tinygltf::Mesh& mesh = model.meshes[static_cast<std::size_t>(part_node.mesh)];
    if (mesh.primitives.empty()) {
      return Status::error(ErrorCode::kEmptyMesh, "%s: mesh %d: has no primitives", file.c_str(), part_node.mesh);
    }
    for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
      const std::string prim_name = "mesh " + std::to_string(part_node.mesh) + " primitive " + std::to_string(p);
      const std::size_t first_vertex = impl->mesh.positions.size(), first_triangle = impl->mesh.triangles.size();
      s = read_primitive(model, mesh.primitives[p], file, prim_name, skin.joints.size(), &impl->mesh);
      if (!s.ok()) return s;
      RenderPart part = detail::primitive_part(model, mesh.primitives[p], p, first_vertex,
                                               impl->mesh.positions.size() - first_vertex, first_triangle,
                                               impl->mesh.triangles.size() - first_triangle);
      if (mesh_nodes.size() > 1)  // say which node's mesh
        part.name = (part_node.name.empty() ? "node " + std::to_string(n) : part_node.name) + "/" + part.name;
      impl->mesh.parts.push_back(std::move(part));
    }
  }
  impl->mesh_nodes = mesh_nodes;
  if (impl->mesh.positions.empty() || impl->mesh.triangles.empty()) {
    return Status::error(ErrorCode::kEmptyMesh, "%s: mesh %d: no %s", file.c_str(), node.mesh,
                         impl->mesh.positions.empty() ? "vertices" : "triangles");
  }

  s = read_animations(model, file, impl->nodes, &impl->clips, &impl->clip_infos);
  if (!s.ok()) return s;
  out->impl_ = std::move(impl);
  return Status::ok_status();
}

namespace {

Status read_primitive(const tinygltf::Model& model, const tinygltf::Primitive& prim,
                      const std::string& file, const std::string& prim_name,
                      std::size_t joint_count, MeshData* mesh) {
  // tinygltf reports an absent mode as -1 or as TRIANGLES depending on version.
  if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: %s: mode %d is not TRIANGLES (4)",
                         file.c_str(), prim_name.c_str(), prim.mode);
  }
  const auto attribute = [&](const std::string& name) {
    const auto it = prim.attributes.find(name);
    return it == prim.attributes.end() ? -1 : it->second;
  };
  const int position = attribute("POSITION");
  if (position < 0) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: %s: no POSITION attribute", file.c_str(),
                         prim_name.c_str());
  }
  const Where pos_where{file, accessor_element(prim_name + " POSITION", position)};
  const tinygltf::Accessor* pos_accessor = nullptr;
  std::vector<double> xyz;
  Status s = typed_accessor(model, position, pos_where, TINYGLTF_TYPE_VEC3, {kFloat}, "FLOAT VEC3",
                            &pos_accessor, &xyz);
  if (!s.ok()) return s;
  s = detail::check_finite(xyz, pos_where);
  if (!s.ok()) return s;
  const std::size_t count = pos_accessor->count;
  const std::size_t base = mesh->positions.size();
  if (base + count > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: %s: %zu vertices is too many",
                         file.c_str(), pos_where.element.c_str(), base + count);
  }

  std::vector<Triangle> triangles;
  s = detail::read_triangles(model, prim, file, prim_name, count, &triangles);
  if (!s.ok()) return s;

  // Influences: JOINTS_n / WEIGHTS_n for n = 0 (required) and 1 (optional).
  std::vector<std::vector<double>> joint_sets;
  std::vector<std::vector<double>> weight_sets;
  std::vector<std::string> joint_elements;
  for (int set = 0; set < 2; ++set) {
    const std::string jname = "JOINTS_" + std::to_string(set);
    const std::string wname = "WEIGHTS_" + std::to_string(set);
    const int ja = attribute(jname);
    const int wa = attribute(wname);
    if (ja < 0 && wa < 0 && set > 0) break;
    if (ja < 0 || wa < 0) {
      return Status::error(ErrorCode::kInvalidArgument,
                           "%s: %s: no %s attribute (a skinned primitive needs JOINTS_%d and "
                           "WEIGHTS_%d)",
                           file.c_str(), prim_name.c_str(), ja < 0 ? jname.c_str() : wname.c_str(),
                           set, set);
    }
    const Where jwhere{file, accessor_element(prim_name + " " + jname, ja)};
    const Where wwhere{file, accessor_element(prim_name + " " + wname, wa)};
    const tinygltf::Accessor* jacc = nullptr;
    const tinygltf::Accessor* wacc = nullptr;
    std::vector<double> jv;
    std::vector<double> wv;
    s = typed_accessor(model, ja, jwhere, TINYGLTF_TYPE_VEC4, {kUnsignedByte, kUnsignedShort},
                       "UNSIGNED_BYTE or UNSIGNED_SHORT VEC4", &jacc, &jv);
    if (!s.ok()) return s;
    s = typed_accessor(model, wa, wwhere, TINYGLTF_TYPE_VEC4,
                       {kFloat, kUnsignedByte, kUnsignedShort},
                       "FLOAT or normalised UNSIGNED_BYTE / UNSIGNED_SHORT VEC4", &wacc, &wv);
    if (!s.ok()) return s;
    for (const auto* acc : {jacc, wacc}) {
      if (acc->count != count) {
        return Status::error(ErrorCode::kInvalidArgument,
                             "%s: %s: %zu elements, POSITION has %zu vertices", file.c_str(),
                             (acc == jacc ? jwhere : wwhere).element.c_str(), acc->count, count);
      }
    }
    for (double& w : wv) w = normalised(w, wacc->componentType);
    joint_sets.push_back(std::move(jv));
    weight_sets.push_back(std::move(wv));
    joint_elements.push_back(jwhere.element);
    joint_elements.push_back(wwhere.element);
  }

  std::vector<JointInfluence> vertex_influences;
  for (std::size_t v = 0; v < count; ++v) {
    vertex_influences.clear();
    double sum = 0.0;
    for (std::size_t set = 0; set < joint_sets.size(); ++set) {
      for (std::size_t c = 0; c < 4; ++c) {
        const double w = weight_sets[set][4 * v + c];
        const double j = joint_sets[set][4 * v + c];
        const std::string& welement = joint_elements[2 * set + 1];
        if (!std::isfinite(w)) {
          return Status::error(ErrorCode::kNonFiniteInput, "%s: %s: vertex %zu: weight %zu is %g",
                               file.c_str(), welement.c_str(), v, c, w);
        }
        if (w < 0.0) {
          return Status::error(ErrorCode::kInvalidArgument,
                               "%s: %s: vertex %zu: weight %zu is negative (%g)", file.c_str(),
                               welement.c_str(), v, c, w);
        }
        if (w == 0.0) continue;
        if (j >= static_cast<double>(joint_count)) {
          return Status::error(ErrorCode::kIndexOutOfRange,
                               "%s: %s: vertex %zu: joint %.0f (weight %g) does not exist, the "
                               "skin has %zu joints",
                               file.c_str(), joint_elements[2 * set].c_str(), v, j, w, joint_count);
        }
        const auto joint = static_cast<std::int32_t>(j);
        // The same joint twice (JOINTS_0 and JOINTS_1) adds up.
        auto same = std::find_if(vertex_influences.begin(), vertex_influences.end(),
                                 [joint](const JointInfluence& i) { return i.joint == joint; });
        if (same != vertex_influences.end()) {
          same->weight += w;
        } else {
          vertex_influences.push_back({joint, w});
        }
        sum += w;
      }
    }
    if (!(sum > 0.0)) {
      return Status::error(ErrorCode::kInvalidArgument, "%s: %s: vertex %zu: all weights are 0",
                           file.c_str(), joint_elements[1].c_str(), v);
    }
    for (JointInfluence& i : vertex_influences) {
      i.weight /= sum;
      mesh->influences.push_back(i);
    }
    mesh->influence_begin.push_back(mesh->influences.size());
  }

  for (std::size_t v = 0; v < count; ++v) {
    mesh->positions.emplace_back(xyz[3 * v], xyz[3 * v + 1], xyz[3 * v + 2]);
  }
  const auto offset = static_cast<std::int32_t>(base);
  for (Triangle t : triangles) {
    mesh->triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  }
  return Status::ok_status();
}

std::string clip_list(const std::vector<ClipInfo>& clips) {
  std::string list;
  for (const ClipInfo& c : clips) {
    if (!list.empty()) list += ", ";
    list += "\"" + c.name + "\"";
    if (list.size() > 160) {
      list += ", ...";
      break;
    }
  }
  return list.empty() ? "none" : list;
}

}  // namespace

Status import_pose_set_skinned(const std::string& path, const SkinnedImportOptions& options,
                               PoseSet* out) {
  const std::string file = detail::display_name(path);
  if (out == nullptr) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: output PoseSet is null", file.c_str());
  }
  SkinnedGltf gltf;
  Status s = SkinnedGltf::load(path, options.mesh_node, &gltf);
  if (!s.ok()) return s;
  const std::vector<ClipInfo>& clips = gltf.clips();

  std::vector<ClipSample> samples = options.samples;
  if (samples.empty()) {
    if (clips.empty()) {
      return Status::error(ErrorCode::kInvalidArgument, "%s: no animations to sample",
                           file.c_str());
    }
    for (std::size_t c = 0; c < clips.size(); ++c) {
      ClipSample all;
      all.clip = "#" + std::to_string(c);
      samples.push_back(std::move(all));
    }
  }

  PoseSet set;
  set.triangles = gltf.triangles();
  set.parts = gltf.parts();
  if (options.rest == SkinnedRest::kBindPose) {
    set.rest = gltf.bind_positions();
  } else {
    s = gltf.skin(-1, 0.0, &set.rest);
    if (!s.ok()) return s;
  }
  std::vector<double> times;
  for (const ClipSample& sample : samples) {
    const int clip = gltf.find_clip(sample.clip);
    if (clip < 0) {
      return Status::error(ErrorCode::kInvalidArgument,
                           "%s: no animation named \"%s\"; the clips are %s", file.c_str(),
                           sample.clip.c_str(), clip_list(clips).c_str());
    }
    const ClipInfo& info = clips[static_cast<std::size_t>(clip)];
    s = sample_times(sample, info, file, &times);
    if (!s.ok()) return s;
    for (const double t : times) {
      std::vector<Vec3> pose;
      s = gltf.skin(clip, t, &pose);
      if (!s.ok()) return s;
      char stamp[48];
      std::snprintf(stamp, sizeof stamp, "@%.3f", t);
      set.examples.push_back(std::move(pose));
      set.names.push_back(info.name + stamp);
    }
  }
  *out = std::move(set);
  return Status::ok_status();
}

}  // namespace shellik::baker
