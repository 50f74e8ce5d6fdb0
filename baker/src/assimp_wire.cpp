#include "assimp_wire.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace shellik::baker::detail {
namespace {

// Version and magic of the bytes: the child and the parent are the same
// build, but a mismatch must still read as an error, never as data.
constexpr std::uint32_t kMagic = 0x57'4B'48'53;  // "SHKW"
constexpr std::uint32_t kWireVersion = 1;

class Writer {
 public:
  explicit Writer(std::vector<unsigned char>* out) : out_(out) {}
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* b = reinterpret_cast<const unsigned char*>(&v);
    out_->insert(out_->end(), b, b + sizeof v);
  }
  void count(std::size_t n) { put(static_cast<std::uint64_t>(n)); }
  // A count and then the elements' bytes, for element types without padding.
  template <class T>
  void array(const std::vector<T>& v) {
    count(v.size());
    const auto* b = static_cast<const unsigned char*>(static_cast<const void*>(v.data()));
    out_->insert(out_->end(), b, b + v.size() * sizeof(T));
  }
  void string(const std::string& s) {
    count(s.size());
    out_->insert(out_->end(), s.begin(), s.end());
  }
  void vec3(const Vec3& v) {
    for (int c = 0; c < 3; ++c) put(v[c]);
  }
  void matrix(const Eigen::Matrix4d& m) {
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) put(m(r, c));
  }
  void quaternion(const Eigen::Quaterniond& q) {
    put(q.w()), put(q.x()), put(q.y()), put(q.z());
  }

 private:
  std::vector<unsigned char>* out_;
};

class Reader {
 public:
  Reader(std::span<const unsigned char> bytes, const std::string& file) : bytes_(bytes), file_(file) {}
  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }

  template <class T>
  bool get(T* v, const char* what) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (!ok()) return false;
    if (bytes_.size() - at_ < sizeof(T)) return fail(what, "the bytes end");
    std::memcpy(v, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return true;
  }
  // A count of elements of at least `element_bytes` each: refused before
  // any allocation when the bytes left cannot hold that many.
  bool count(std::size_t element_bytes, std::size_t* n, const char* what) {
    std::uint64_t c = 0;
    if (!get(&c, what)) return false;
    if (c > (bytes_.size() - at_) / element_bytes) {
      char why[96];
      std::snprintf(why, sizeof why, "a count of %llu, %zu bytes left", static_cast<unsigned long long>(c),
                    bytes_.size() - at_);
      return fail(what, why);
    }
    *n = static_cast<std::size_t>(c);
    return true;
  }
  template <class T>
  bool array(std::vector<T>* v, const char* what) {
    std::size_t n = 0;
    if (!count(sizeof(T), &n, what)) return false;
    v->resize(n);
    if (n > 0) std::memcpy(static_cast<void*>(v->data()), bytes_.data() + at_, n * sizeof(T));
    at_ += n * sizeof(T);
    return true;
  }
  bool string(std::string* s, const char* what) {
    std::size_t n = 0;
    if (!count(1, &n, what)) return false;
    s->assign(reinterpret_cast<const char*>(bytes_.data() + at_), n);
    at_ += n;
    return true;
  }
  bool vec3(Vec3* v, const char* what) {
    for (int c = 0; c < 3; ++c)
      if (!get(&(*v)[c], what)) return false;
    return true;
  }
  bool matrix(Eigen::Matrix4d* m, const char* what) {
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        if (!get(&(*m)(r, c), what)) return false;
    return true;
  }
  bool quaternion(Eigen::Quaterniond* q, const char* what) {
    double w = 0, x = 0, y = 0, z = 0;
    if (!get(&w, what) || !get(&x, what) || !get(&y, what) || !get(&z, what)) return false;
    *q = Eigen::Quaterniond(w, x, y, z);
    return true;
  }
  bool at_end() {
    if (ok() && at_ != bytes_.size()) return fail("the end", "bytes follow it");
    return ok();
  }
  bool fail(const char* what, const char* why) {
    if (ok())
      status_ = Status::error(ErrorCode::kCorruptAsset, "%s: the importer's scene, %s at byte %zu: %s", file_.c_str(),
                              what, at_, why);
    return false;
  }

 private:
  std::span<const unsigned char> bytes_;
  const std::string& file_;
  std::size_t at_ = 0;
  Status status_;
};

constexpr std::size_t kVec3Bytes = 3 * sizeof(double);
// Arrays of these cross as their bytes (no padding in them).
// (Eigen's fixed-size Vector3d is three doubles; its copy is not formally
// trivial, so its bytes are copied through void*.)
static_assert(sizeof(Vec3) == kVec3Bytes && std::is_standard_layout_v<Vec3>);
static_assert(sizeof(Triangle) == 3 * sizeof(std::int32_t));
constexpr std::size_t kMatrixBytes = 16 * sizeof(double);

template <class T>
void write_keys(Writer& w, const std::vector<AssimpKey<T>>& keys) {
  w.count(keys.size());
  for (const auto& k : keys) {
    w.put(k.time);
    if constexpr (std::is_same_v<T, Vec3>)
      w.vec3(k.value);
    else
      w.quaternion(k.value);
  }
}

template <class T>
bool read_keys(Reader& r, std::vector<AssimpKey<T>>* keys, const char* what) {
  constexpr std::size_t kValueBytes = std::is_same_v<T, Vec3> ? kVec3Bytes : 4 * sizeof(double);
  std::size_t n = 0;
  if (!r.count(sizeof(double) + kValueBytes, &n, what)) return false;
  keys->resize(n);
  for (auto& k : *keys) {
    if (!r.get(&k.time, what)) return false;
    if constexpr (std::is_same_v<T, Vec3>) {
      if (!r.vec3(&k.value, what)) return false;
    } else {
      if (!r.quaternion(&k.value, what)) return false;
    }
  }
  return true;
}

bool read_part(Reader& r, AssimpPart* part) {
  std::size_t n = 0;
  if (!r.string(&part->name, "a part's name") || !r.get(&part->node, "a part's node") ||
      !r.get(&part->mesh_index, "a part's mesh index") || !r.array(&part->positions, "a part's positions") ||
      !r.array(&part->triangles, "a part's triangles"))
    return false;
  if (!r.count(sizeof(int) + kMatrixBytes, &n, "a part's bone count")) return false;
  part->bones.resize(n);
  for (AssimpBone& b : part->bones)
    if (!r.get(&b.node, "a bone's node") || !r.matrix(&b.offset, "a bone's offset")) return false;
  if (!r.array(&part->influence_begin, "a part's influence offsets")) return false;
  if (!r.count(sizeof(std::uint32_t) + sizeof(double), &n, "a part's influence count")) return false;
  part->influences.resize(n);
  for (auto& [bone, weight] : part->influences)
    if (!r.get(&bone, "an influence's bone") || !r.get(&weight, "an influence's weight")) return false;
  if (!r.array(&part->seam_leader, "a part's seam leaders")) return false;
  if (!r.count(sizeof(std::uint64_t), &n, "a part's morph target count")) return false;
  part->targets.resize(n);
  for (auto& target : part->targets)
    if (!r.array(&target, "a morph target's positions")) return false;
  if (!r.count(sizeof(std::uint64_t), &n, "a part's morph target names")) return false;
  part->target_names.resize(n);
  for (auto& name : part->target_names)
    if (!r.string(&name, "a morph target's name")) return false;
  return true;
}

bool read_animation(Reader& r, AssimpAnimation* a) {
  std::size_t n = 0;
  if (!r.string(&a->name, "an animation's name") || !r.get(&a->ticks_per_second, "ticks per second") ||
      !r.get(&a->first_tick, "an animation's first tick") || !r.get(&a->last_tick, "an animation's last tick") ||
      !r.count(sizeof(int) + 3 * sizeof(std::uint64_t), &n, "an animation's channel count"))
    return false;
  a->channels.resize(n);
  for (AssimpChannel& c : a->channels)
    if (!r.get(&c.node, "a channel's node") || !read_keys(r, &c.positions, "position keys") ||
        !read_keys(r, &c.scalings, "scaling keys") || !read_keys(r, &c.rotations, "rotation keys"))
      return false;
  return true;
}

template <class... Args>
Status bad(const std::string& file, const char* format, Args... args) {
  char what[200];
  std::snprintf(what, sizeof what, format, args...);
  return Status::error(ErrorCode::kCorruptAsset, "%s: the importer's scene: %s", file.c_str(), what);
}

template <class T>
bool all_finite(const std::vector<AssimpKey<T>>& keys) {
  for (const auto& k : keys) {
    if (!std::isfinite(k.time)) return false;
    if constexpr (std::is_same_v<T, Vec3>) {
      if (!k.value.allFinite()) return false;
    } else {
      if (!k.value.coeffs().allFinite()) return false;
    }
  }
  return true;
}

}  // namespace

void write_assimp_model(const AssimpModel& model, std::vector<unsigned char>* out) {
  Writer w(out);
  w.put(kMagic);
  w.put(kWireVersion);
  w.count(model.nodes.size());
  for (const AssimpNode& node : model.nodes) {
    w.string(node.name);
    w.put(node.parent);
    w.matrix(node.local);
  }
  w.count(model.parts.size());
  for (const AssimpPart& part : model.parts) {
    w.string(part.name);
    w.put(part.node);
    w.put(part.mesh_index);
    w.array(part.positions);
    w.array(part.triangles);
    w.count(part.bones.size());
    for (const AssimpBone& b : part.bones) {
      w.put(b.node);
      w.matrix(b.offset);
    }
    w.array(part.influence_begin);
    w.count(part.influences.size());
    for (const auto& [bone, weight] : part.influences) {
      w.put(bone);
      w.put(weight);
    }
    w.array(part.seam_leader);
    w.count(part.targets.size());
    for (const auto& target : part.targets) w.array(target);
    w.count(part.target_names.size());
    for (const std::string& name : part.target_names) w.string(name);
  }
  w.count(model.animations.size());
  for (const AssimpAnimation& a : model.animations) {
    w.string(a.name);
    w.put(a.ticks_per_second);
    w.put(a.first_tick);
    w.put(a.last_tick);
    w.count(a.channels.size());
    for (const AssimpChannel& c : a.channels) {
      w.put(c.node);
      write_keys(w, c.positions);
      write_keys(w, c.scalings);
      write_keys(w, c.rotations);
    }
  }
  w.count(model.notes.size());
  for (const std::string& note : model.notes) w.string(note);
  w.put(model.unit_scale);
  w.put(model.up_axis);
  w.put(model.up_sign);
}

Status read_assimp_model(std::span<const unsigned char> bytes, const std::string& file, AssimpModel* out) {
  Reader r(bytes, file);
  AssimpModel model;
  std::uint32_t magic = 0, version = 0;
  if (r.get(&magic, "the magic") && magic != kMagic) r.fail("the magic", "not the importer's scene");
  if (r.get(&version, "the version") && version != kWireVersion) r.fail("the version", "another build's");
  std::size_t n = 0;
  if (r.count(sizeof(std::uint64_t) + sizeof(int) + kMatrixBytes, &n, "the node count")) {
    model.nodes.resize(n);
    for (AssimpNode& node : model.nodes)
      if (!r.string(&node.name, "a node's name") || !r.get(&node.parent, "a node's parent") ||
          !r.matrix(&node.local, "a node's transform"))
        break;
  }
  // A part, an animation, a note: at least their counts' bytes each.
  if (r.count(8 * sizeof(std::uint64_t), &n, "the part count")) {
    model.parts.resize(n);
    for (AssimpPart& part : model.parts)
      if (!read_part(r, &part)) break;
  }
  if (r.count(4 * sizeof(std::uint64_t), &n, "the animation count")) {
    model.animations.resize(n);
    for (AssimpAnimation& a : model.animations)
      if (!read_animation(r, &a)) break;
  }
  if (r.count(sizeof(std::uint64_t), &n, "the note count")) {
    model.notes.resize(n);
    for (std::string& note : model.notes)
      if (!r.string(&note, "a note")) break;
  }
  r.get(&model.unit_scale, "the unit scale");
  r.get(&model.up_axis, "the up axis");
  r.get(&model.up_sign, "the up sign");
  if (!r.at_end()) return r.status();
  if (Status s = check_assimp_model(model, file); !s.ok()) return s;
  *out = std::move(model);
  return Status::ok_status();
}

Status check_assimp_model(const AssimpModel& model, const std::string& file) {
  const std::size_t nodes = model.nodes.size();
  for (std::size_t i = 0; i < nodes; ++i) {
    const int p = model.nodes[i].parent;
    if (p < -1 || p >= static_cast<int>(i)) return bad(file, "node %zu: parent %d is not an earlier node", i, p);
    if (!model.nodes[i].local.allFinite()) return bad(file, "node %zu: a non-finite transform", i);
  }
  for (std::size_t pi = 0; pi < model.parts.size(); ++pi) {
    const AssimpPart& part = model.parts[pi];
    const std::size_t n = part.positions.size();
    if (part.node < 0 || static_cast<std::size_t>(part.node) >= nodes)
      return bad(file, "part %zu: node %d of %zu", pi, part.node, nodes);
    for (const Vec3& p : part.positions)
      if (!p.allFinite()) return bad(file, "part %zu: a non-finite position", pi);
    for (const Triangle& t : part.triangles)
      for (std::int32_t v : t)
        if (v < 0 || static_cast<std::size_t>(v) >= n) return bad(file, "part %zu: triangle index %d of %zu", pi, v, n);
    for (const AssimpBone& b : part.bones)
      if (b.node < 0 || static_cast<std::size_t>(b.node) >= nodes || !b.offset.allFinite())
        return bad(file, "part %zu: a bone on node %d of %zu, or a non-finite offset", pi, b.node, nodes);
    if (!part.influence_begin.empty()) {
      if (part.influence_begin.size() != n + 1 || part.influence_begin.front() != 0 ||
          part.influence_begin.back() != part.influences.size())
        return bad(file, "part %zu: influence offsets do not span its %zu vertices", pi, n);
      for (std::size_t v = 0; v < n; ++v)
        if (part.influence_begin[v + 1] < part.influence_begin[v]) return bad(file, "part %zu: offsets decrease", pi);
    } else if (!part.influences.empty()) {
      return bad(file, "part %zu: influences without offsets", pi);
    }
    for (const auto& [bone, weight] : part.influences)
      if (bone >= part.bones.size() || !std::isfinite(weight))
        return bad(file, "part %zu: an influence of bone %u of %zu", pi, bone, part.bones.size());
    if (!part.seam_leader.empty() && part.seam_leader.size() != n)
      return bad(file, "part %zu: %zu seam leaders for %zu vertices", pi, part.seam_leader.size(), n);
    for (std::size_t v = 0; v < part.seam_leader.size(); ++v)
      if (part.seam_leader[v] > v) return bad(file, "part %zu: vertex %zu leads by a later one", pi, v);
    for (const auto& target : part.targets) {
      if (!target.empty() && target.size() != n)
        return bad(file, "part %zu: a morph target of %zu vertices, not %zu", pi, target.size(), n);
      for (const Vec3& p : target)
        if (!p.allFinite()) return bad(file, "part %zu: a non-finite morph target", pi);
    }
  }
  for (const AssimpAnimation& a : model.animations) {
    if (!(a.ticks_per_second > 0) || !std::isfinite(a.ticks_per_second) || !std::isfinite(a.first_tick) ||
        !std::isfinite(a.last_tick))
      return bad(file, "animation \"%s\": its ticks are not finite and positive", a.name.c_str());
    for (const AssimpChannel& c : a.channels)
      if (c.node < 0 || static_cast<std::size_t>(c.node) >= nodes || !all_finite(c.positions) ||
          !all_finite(c.scalings) || !all_finite(c.rotations))
        return bad(file, "animation \"%s\": a channel on node %d of %zu, or a non-finite key", a.name.c_str(), c.node,
                   nodes);
  }
  if (!(model.unit_scale > 0) || !std::isfinite(model.unit_scale) || model.up_axis < -1 || model.up_axis > 2 ||
      (model.up_sign != 1 && model.up_sign != -1))
    return bad(file, "unit scale %g, up axis %d, sign %d", model.unit_scale, model.up_axis, model.up_sign);
  return Status::ok_status();
}

}  // namespace shellik::baker::detail
