#include "assimp_scene.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include <assimp/scene.h>

namespace shellik::baker::detail {
namespace {

Eigen::Matrix4d to_eigen(const aiMatrix4x4& m) {
  // Assimp's matrices act on column vectors, translation in a4, b4, c4:
  // the same convention as Eigen's, row by row.
  Eigen::Matrix4d e;
  e << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3, m.d4;
  return e;
}

bool finite(const Eigen::Matrix4d& m) { return m.allFinite(); }
bool finite(const aiVector3D& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

std::string name_of(const aiString& s) { return std::string(s.C_Str(), s.length); }

// Metadata as a double, whatever numeric type the loader stored.
bool metadata_number(const aiScene& scene, const char* key, double* out) {
  const aiMetadata* meta = scene.mMetaData;
  if (meta == nullptr) return false;
  for (unsigned i = 0; i < meta->mNumProperties; ++i) {
    if (std::string(meta->mKeys[i].C_Str()) != key || meta->mValues[i].mData == nullptr) continue;
    const aiMetadataEntry& e = meta->mValues[i];
    switch (e.mType) {
      case AI_INT32: *out = *static_cast<const std::int32_t*>(e.mData); return true;
      case AI_UINT64: *out = static_cast<double>(*static_cast<const std::uint64_t*>(e.mData)); return true;
      case AI_FLOAT: *out = *static_cast<const float*>(e.mData); return true;
      case AI_DOUBLE: *out = *static_cast<const double*>(e.mData); return true;
      default: return false;
    }
  }
  return false;
}

// The keys around `t`: *a and *b with b = a + 1 and u in [0, 1] between
// them, or a == b at either end (held before the first key and after the
// last, as Assimp's own viewers play it). `keys` is not empty.
template <class T>
void bracket(const std::vector<AssimpKey<T>>& keys, double t, const AssimpKey<T>** a, const AssimpKey<T>** b,
             double* u) {
  *u = 0;
  if (t <= keys.front().time) {
    *a = *b = &keys.front();
    return;
  }
  if (t >= keys.back().time) {
    *a = *b = &keys.back();
    return;
  }
  const auto it = std::upper_bound(keys.begin(), keys.end(), t, [](double x, const auto& k) { return x < k.time; });
  *b = &*it;
  *a = &*(it - 1);
  const double span = (*b)->time - (*a)->time;
  *u = span > 0 ? (t - (*a)->time) / span : 0.0;
}

// Linear for positions and scales, slerp for rotations.
Vec3 sample(const std::vector<AssimpKey<Vec3>>& keys, double t, const Vec3& fallback) {
  if (keys.empty()) return fallback;
  const AssimpKey<Vec3>* a = nullptr;
  const AssimpKey<Vec3>* b = nullptr;
  double u = 0;
  bracket(keys, t, &a, &b, &u);
  return a->value + u * (b->value - a->value);
}

Eigen::Quaterniond sample(const std::vector<AssimpKey<Eigen::Quaterniond>>& keys, double t,
                          const Eigen::Quaterniond& fallback) {
  if (keys.empty()) return fallback;
  const AssimpKey<Eigen::Quaterniond>* a = nullptr;
  const AssimpKey<Eigen::Quaterniond>* b = nullptr;
  double u = 0;
  bracket(keys, t, &a, &b, &u);
  return a->value.slerp(u, b->value).normalized();  // Eigen's slerp takes the shorter arc
}

// The node's local TRS split, for a channel that animates only some parts.
void decompose(const Eigen::Matrix4d& m, Vec3* t, Eigen::Quaterniond* r, Vec3* s) {
  *t = m.block<3, 1>(0, 3);
  Eigen::Matrix3d a = m.block<3, 3>(0, 0);
  for (int c = 0; c < 3; ++c) (*s)[c] = a.col(c).norm();
  if (a.determinant() < 0) (*s)[0] = -(*s)[0];
  for (int c = 0; c < 3; ++c) a.col(c) /= ((*s)[c] != 0 ? (*s)[c] : 1.0);
  *r = Eigen::Quaterniond(a).normalized();
}

template <class Key, class Value>
Status copy_keys(const Key* keys, unsigned count, const std::string& file, const char* what, int channel,
                 std::vector<AssimpKey<Value>>* out) {
  for (unsigned k = 0; k < count; ++k) {
    AssimpKey<Value> key;
    key.time = keys[k].mTime;
    if constexpr (std::is_same_v<Value, Vec3>) {
      if (!finite(keys[k].mValue))
        return Status::error(ErrorCode::kNonFiniteInput, "%s: animation channel %d: a %s key is not finite",
                             file.c_str(), channel, what);
      key.value = Vec3(keys[k].mValue.x, keys[k].mValue.y, keys[k].mValue.z);
    } else {
      const aiQuaternion& q = keys[k].mValue;
      key.value = Eigen::Quaterniond(q.w, q.x, q.y, q.z);
      if (!key.value.coeffs().allFinite() || key.value.norm() == 0)
        return Status::error(ErrorCode::kNonFiniteInput, "%s: animation channel %d: a rotation key is not finite",
                             file.c_str(), channel);
      key.value.normalize();
    }
    if (!std::isfinite(key.time))
      return Status::error(ErrorCode::kNonFiniteInput, "%s: animation channel %d: a key time is not finite",
                           file.c_str(), channel);
    out->push_back(key);
  }
  // Loaders give keys in time order; sorting (stable) makes sure of it.
  std::stable_sort(out->begin(), out->end(), [](const auto& a, const auto& b) { return a.time < b.time; });
  return Status::ok_status();
}

Status copy_part(const aiMesh& mesh, int node, std::int32_t mesh_index,
                 const std::unordered_map<std::string, int>& node_by_name, const std::string& file,
                 const std::string& node_name, AssimpPart* part, std::size_t* dropped_faces,
                 std::size_t* unmoved_bones, std::size_t* seams_unified) {
  part->node = node;
  part->mesh_index = mesh_index;
  part->name = node_name + "/" + (mesh.mName.length > 0 ? name_of(mesh.mName) : "mesh " + std::to_string(mesh_index));
  const unsigned n = mesh.mNumVertices;
  if (n > 0 && mesh.mVertices == nullptr)
    return Status::error(ErrorCode::kInvalidArgument, "%s: mesh %d has %u vertices but no positions", file.c_str(),
                         mesh_index, n);
  part->positions.reserve(n);
  for (unsigned v = 0; v < n; ++v) {
    if (!finite(mesh.mVertices[v]))
      return Status::error(ErrorCode::kNonFiniteInput, "%s: mesh %d, vertex %u: position is not finite", file.c_str(),
                           mesh_index, v);
    part->positions.emplace_back(mesh.mVertices[v].x, mesh.mVertices[v].y, mesh.mVertices[v].z);
  }
  for (unsigned f = 0; f < mesh.mNumFaces && mesh.mFaces != nullptr; ++f) {
    const aiFace& face = mesh.mFaces[f];
    if (face.mNumIndices != 3 || face.mIndices == nullptr) {
      ++*dropped_faces;
      continue;
    }
    Triangle t;
    for (int c = 0; c < 3; ++c) {
      if (face.mIndices[c] >= n)
        return Status::error(ErrorCode::kIndexOutOfRange, "%s: mesh %d, face %u: index %u >= %u vertices",
                             file.c_str(), mesh_index, f, face.mIndices[c], n);
      t[c] = static_cast<std::int32_t>(face.mIndices[c]);
    }
    part->triangles.push_back(t);
  }
  // Bones: each names the node that moves it.
  if (mesh.mNumBones > 0 && mesh.mBones != nullptr) {
    std::vector<std::vector<std::pair<std::uint32_t, double>>> per_vertex(n);
    for (unsigned b = 0; b < mesh.mNumBones; ++b) {
      const aiBone* bone = mesh.mBones[b];
      if (bone == nullptr) continue;
      const auto it = node_by_name.find(name_of(bone->mName));
      AssimpBone copy;
      copy.offset = to_eigen(bone->mOffsetMatrix);
      if (it != node_by_name.end()) {
        copy.node = it->second;
      } else {
        // A bone no node moves (an exporter's slip: X/anim_test.x): its
        // vertices stay with the mesh's node, as at bind.
        copy.node = node;
        copy.offset = Eigen::Matrix4d::Identity();
        ++*unmoved_bones;
      }
      if (!finite(copy.offset))
        return Status::error(ErrorCode::kNonFiniteInput, "%s: mesh %d: bone \"%s\" has a non-finite offset matrix",
                             file.c_str(), mesh_index, bone->mName.C_Str());
      const auto index = static_cast<std::uint32_t>(part->bones.size());
      part->bones.push_back(copy);
      for (unsigned w = 0; w < bone->mNumWeights && bone->mWeights != nullptr; ++w) {
        const aiVertexWeight& vw = bone->mWeights[w];
        if (vw.mVertexId >= n)
          return Status::error(ErrorCode::kIndexOutOfRange, "%s: mesh %d: bone \"%s\" weighs vertex %u of %u",
                               file.c_str(), mesh_index, bone->mName.C_Str(), vw.mVertexId, n);
        if (!std::isfinite(vw.mWeight) || vw.mWeight < 0)
          return Status::error(ErrorCode::kNonFiniteInput, "%s: mesh %d: bone \"%s\": weight %g on vertex %u",
                               file.c_str(), mesh_index, bone->mName.C_Str(), vw.mWeight, vw.mVertexId);
        if (vw.mWeight > 0) per_vertex[vw.mVertexId].emplace_back(index, vw.mWeight);
      }
    }
    // Seam copies: the first vertex at each bit-identical position leads.
    std::unordered_map<std::string, std::uint32_t> first_at;
    part->seam_leader.resize(n);
    for (unsigned v = 0; v < n; ++v) {
      const std::string key(reinterpret_cast<const char*>(&mesh.mVertices[v]), sizeof(aiVector3D));
      const auto [it, added] = first_at.emplace(key, v);
      part->seam_leader[v] = it->second;
      if (!added) {
        auto& mine = per_vertex[v];
        auto& theirs = per_vertex[it->second];
        if (mine != theirs) ++*seams_unified;
      }
    }
    part->influence_begin.reserve(n + 1);
    part->influence_begin.push_back(0);
    for (auto& list : per_vertex) {
      double sum = 0;
      for (const auto& [bone, w] : list) sum += w;
      for (auto& [bone, w] : list) part->influences.emplace_back(bone, w / sum);
      part->influence_begin.push_back(static_cast<std::uint32_t>(part->influences.size()));
    }
  }
  // Morph targets (absolute positions in Assimp).
  for (unsigned a = 0; a < mesh.mNumAnimMeshes && mesh.mAnimMeshes != nullptr; ++a) {
    const aiAnimMesh* target = mesh.mAnimMeshes[a];
    std::vector<Vec3> positions;
    if (target != nullptr && target->mVertices != nullptr) {
      if (target->mNumVertices != n)
        return Status::error(ErrorCode::kConnectivityMismatch, "%s: mesh %d: morph target %u has %u vertices, not %u",
                             file.c_str(), mesh_index, a, target->mNumVertices, n);
      for (unsigned v = 0; v < n; ++v) {
        if (!finite(target->mVertices[v]))
          return Status::error(ErrorCode::kNonFiniteInput, "%s: mesh %d, morph target %u, vertex %u is not finite",
                               file.c_str(), mesh_index, a, v);
        positions.emplace_back(target->mVertices[v].x, target->mVertices[v].y, target->mVertices[v].z);
      }
    }
    part->targets.push_back(std::move(positions));
    part->target_names.push_back(target != nullptr && target->mName.length > 0 ? name_of(target->mName)
                                                                               : "target_" + std::to_string(a));
  }
  return Status::ok_status();
}

// Every node's global matrix at (animation, tick); -1: the nodes' own.
void node_globals(const AssimpModel& model, int animation, double tick, std::vector<Eigen::Matrix4d>* globals) {
  std::vector<Eigen::Matrix4d> locals(model.nodes.size());
  for (std::size_t i = 0; i < model.nodes.size(); ++i) locals[i] = model.nodes[i].local;
  if (animation >= 0) {
    for (const AssimpChannel& c : model.animations[static_cast<std::size_t>(animation)].channels) {
      Vec3 t, s;
      Eigen::Quaterniond r;
      decompose(model.nodes[static_cast<std::size_t>(c.node)].local, &t, &r, &s);
      t = sample(c.positions, tick, t);
      r = sample(c.rotations, tick, r);
      s = sample(c.scalings, tick, s);
      Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
      m.block<3, 3>(0, 0) = r.toRotationMatrix() * s.asDiagonal();
      m.block<3, 1>(0, 3) = t;
      locals[static_cast<std::size_t>(c.node)] = m;
    }
  }
  globals->resize(model.nodes.size());
  for (std::size_t i = 0; i < model.nodes.size(); ++i) {
    const int p = model.nodes[i].parent;
    (*globals)[i] = p < 0 ? locals[i] : Eigen::Matrix4d((*globals)[static_cast<std::size_t>(p)] * locals[i]);
  }
}

}  // namespace

std::size_t AssimpModel::vertex_count() const {
  std::size_t n = 0;
  for (const AssimpPart& p : parts) n += p.positions.size();
  return n;
}

Status copy_assimp_scene(const aiScene& scene, const std::string& file, AssimpModel* out) {
  AssimpModel model;
  if (scene.mRootNode == nullptr)
    return Status::error(ErrorCode::kInvalidArgument, "%s: the scene has no root node", file.c_str());
  // Nodes depth first, with an explicit stack (a deep file must not overflow
  // ours) and a bound on the count (a cycle must not loop).
  std::vector<std::pair<const aiNode*, int>> stack{{scene.mRootNode, -1}};
  std::vector<const aiNode*> ai_nodes;
  std::unordered_map<std::string, int> node_by_name;
  constexpr std::size_t kMaxNodes = 1 << 20;
  while (!stack.empty()) {
    const auto [node, parent] = stack.back();
    stack.pop_back();
    if (model.nodes.size() >= kMaxNodes)
      return Status::error(ErrorCode::kInvalidArgument, "%s: more than %zu nodes (a cycle?)", file.c_str(), kMaxNodes);
    AssimpNode copy;
    copy.name = name_of(node->mName);
    copy.parent = parent;
    copy.local = to_eigen(node->mTransformation);
    if (!finite(copy.local))
      return Status::error(ErrorCode::kNonFiniteInput, "%s: node \"%s\" has a non-finite transform", file.c_str(),
                           copy.name.c_str());
    const int index = static_cast<int>(model.nodes.size());
    node_by_name.emplace(copy.name, index);  // the first of equally named nodes wins
    model.nodes.push_back(std::move(copy));
    ai_nodes.push_back(node);
    for (unsigned c = node->mNumChildren; c-- > 0;)
      if (node->mChildren != nullptr && node->mChildren[c] != nullptr) stack.emplace_back(node->mChildren[c], index);
  }
  std::size_t dropped_faces = 0, empty_meshes = 0, unmoved_bones = 0, seams_unified = 0;
  for (std::size_t i = 0; i < ai_nodes.size(); ++i) {
    const aiNode* node = ai_nodes[i];
    for (unsigned k = 0; k < node->mNumMeshes && node->mMeshes != nullptr; ++k) {
      const unsigned m = node->mMeshes[k];
      if (m >= scene.mNumMeshes || scene.mMeshes == nullptr || scene.mMeshes[m] == nullptr)
        return Status::error(ErrorCode::kIndexOutOfRange, "%s: node \"%s\" shows mesh %u of %u", file.c_str(),
                             model.nodes[i].name.c_str(), m, scene.mNumMeshes);
      AssimpPart part;
      if (Status s = copy_part(*scene.mMeshes[m], static_cast<int>(i), static_cast<std::int32_t>(m),
                               node_by_name, file, model.nodes[i].name.empty() ? "node " + std::to_string(i)
                                                                              : model.nodes[i].name,
                               &part, &dropped_faces, &unmoved_bones, &seams_unified);
          !s.ok())
        return s;
      if (part.triangles.empty()) {
        ++empty_meshes;
        continue;
      }
      model.parts.push_back(std::move(part));
    }
  }
  if (dropped_faces > 0)
    model.notes.push_back("left out " + std::to_string(dropped_faces) + " points and lines (not triangles)");
  if (seams_unified > 0)
    model.notes.push_back(std::to_string(seams_unified) + " seam copies of a vertex had other bone weights than the "
                          "first copy: they pose as it, so that the seam stays closed");
  if (unmoved_bones > 0)
    model.notes.push_back(std::to_string(unmoved_bones) + " bones name no node of the scene: their vertices stay "
                          "with their mesh's node");
  if (empty_meshes > 0)
    model.notes.push_back("left out " + std::to_string(empty_meshes) + " meshes without triangles");
  for (unsigned a = 0; a < scene.mNumAnimations && scene.mAnimations != nullptr; ++a) {
    const aiAnimation* anim = scene.mAnimations[a];
    if (anim == nullptr) continue;
    AssimpAnimation copy;
    copy.name = anim->mName.length > 0 ? name_of(anim->mName) : "animation_" + std::to_string(a);
    copy.ticks_per_second = anim->mTicksPerSecond > 0 && std::isfinite(anim->mTicksPerSecond) ? anim->mTicksPerSecond
                                                                                               : 25.0;
    bool any_key = false;
    std::size_t unknown = 0;
    for (unsigned c = 0; c < anim->mNumChannels && anim->mChannels != nullptr; ++c) {
      const aiNodeAnim* ch = anim->mChannels[c];
      if (ch == nullptr) continue;
      const auto it = node_by_name.find(name_of(ch->mNodeName));
      if (it == node_by_name.end()) {
        ++unknown;
        continue;
      }
      AssimpChannel channel;
      channel.node = it->second;
      const int ci = static_cast<int>(c);
      if (Status s = copy_keys(ch->mPositionKeys, ch->mPositionKeys ? ch->mNumPositionKeys : 0, file, "position", ci,
                               &channel.positions);
          !s.ok())
        return s;
      if (Status s = copy_keys(ch->mRotationKeys, ch->mRotationKeys ? ch->mNumRotationKeys : 0, file, "rotation", ci,
                               &channel.rotations);
          !s.ok())
        return s;
      if (Status s = copy_keys(ch->mScalingKeys, ch->mScalingKeys ? ch->mNumScalingKeys : 0, file, "scaling", ci,
                               &channel.scalings);
          !s.ok())
        return s;
      for (const auto* keys : {&channel.positions, &channel.scalings})
        for (const auto& k : *keys) {
          copy.first_tick = any_key ? std::min(copy.first_tick, k.time) : k.time;
          copy.last_tick = any_key ? std::max(copy.last_tick, k.time) : k.time;
          any_key = true;
        }
      for (const auto& k : channel.rotations) {
        copy.first_tick = any_key ? std::min(copy.first_tick, k.time) : k.time;
        copy.last_tick = any_key ? std::max(copy.last_tick, k.time) : k.time;
        any_key = true;
      }
      copy.channels.push_back(std::move(channel));
    }
    if (unknown > 0)
      model.notes.push_back("animation \"" + copy.name + "\": " + std::to_string(unknown) +
                            " channels on nodes the scene lacks, left out");
    if (anim->mNumMorphMeshChannels > 0 || anim->mNumMeshChannels > 0)
      model.notes.push_back("animation \"" + copy.name + "\": its morph-weight channels are left out (the targets "
                            "themselves are examples)");
    if (!copy.channels.empty()) model.animations.push_back(std::move(copy));
  }
  double unit = 0, up = -1, up_sign = 1;
  if (metadata_number(scene, "UnitScaleFactor", &unit) && std::isfinite(unit) && unit > 0) model.unit_scale = unit / 100;
  if (metadata_number(scene, "UpAxis", &up) && (up == 0 || up == 1 || up == 2)) {
    model.up_axis = static_cast<int>(up);
    if (metadata_number(scene, "UpAxisSign", &up_sign) && up_sign < 0) model.up_sign = -1;
  }
  *out = std::move(model);
  return Status::ok_status();
}

Status pose_assimp_model(const AssimpModel& model, int animation, double seconds, int target,
                         std::vector<Vec3>* positions) {
  double tick = 0;
  if (animation >= 0) {
    if (static_cast<std::size_t>(animation) >= model.animations.size() || !std::isfinite(seconds))
      return Status::error(ErrorCode::kInvalidArgument, "no animation %d at time %g", animation, seconds);
    tick = seconds * model.animations[static_cast<std::size_t>(animation)].ticks_per_second;
  }
  std::vector<Eigen::Matrix4d> globals;
  node_globals(model, animation, tick, &globals);
  std::vector<Vec3> out;
  out.reserve(model.vertex_count());
  std::vector<Eigen::Matrix4d> skin;
  for (const AssimpPart& part : model.parts) {
    const std::vector<Vec3>* source = &part.positions;
    if (target >= 0 && static_cast<std::size_t>(target) < part.targets.size() &&
        !part.targets[static_cast<std::size_t>(target)].empty())
      source = &part.targets[static_cast<std::size_t>(target)];
    const Eigen::Matrix4d& own = globals[static_cast<std::size_t>(part.node)];
    skin.resize(part.bones.size());
    for (std::size_t b = 0; b < part.bones.size(); ++b)
      skin[b] = globals[static_cast<std::size_t>(part.bones[b].node)] * part.bones[b].offset;
    for (std::size_t v = 0; v < source->size(); ++v) {
      const Eigen::Vector4d p((*source)[v].x(), (*source)[v].y(), (*source)[v].z(), 1.0);
      Eigen::Vector4d q;
      if (!part.seam_leader.empty() && part.seam_leader[v] != v && source == &part.positions) {
        q = Eigen::Vector4d::Zero();
        q.head<3>() = out[out.size() - v + part.seam_leader[v]];  // the leader, already posed
      } else if (!part.influence_begin.empty() && part.influence_begin[v + 1] > part.influence_begin[v]) {
        q.setZero();
        for (std::uint32_t i = part.influence_begin[v]; i < part.influence_begin[v + 1]; ++i)
          q += part.influences[i].second * (skin[part.influences[i].first] * p);
      } else {
        q = own * p;  // unskinned part (or a vertex no bone weighs): its node carries it
      }
      if (!q.head<3>().allFinite())
        return Status::error(ErrorCode::kNonFiniteInput, "part \"%s\", vertex %zu: the pose is not finite",
                             part.name.c_str(), v);
      out.emplace_back(q.head<3>());
    }
  }
  *positions = std::move(out);
  return Status::ok_status();
}

}  // namespace shellik::baker::detail
