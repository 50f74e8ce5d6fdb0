// Bounds-checked glTF reading shared by the importers; see gltf_read.h.
#include "gltf_read.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cstdlib>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "shellik/baker/import.h"

#include "file_io.h"

namespace shellik::baker::detail {
namespace {

constexpr std::size_t kMaxByteStride = 252;  // glTF 2.0, bufferView.byteStride

std::uint32_t read_u32_le(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

// Checks the GLB container (header, JSON chunk, optional BIN chunk) strictly,
// so that tinygltf only ever sees a well-formed container.
Status check_glb_container(const std::vector<unsigned char>& bytes, const std::string& file) {
  const std::size_t size = bytes.size();
  if (size < 20) {
    return Status::error(ErrorCode::kInvalidArgument,
                         "%s: truncated GLB: %zu bytes, the header and JSON chunk header need 20",
                         file.c_str(), size);
  }
  const std::uint32_t version = read_u32_le(bytes.data() + 4);
  const std::uint32_t length = read_u32_le(bytes.data() + 8);
  const std::uint32_t json_length = read_u32_le(bytes.data() + 12);
  const std::uint32_t json_type = read_u32_le(bytes.data() + 16);
  if (version != 2) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: GLB version %u, only 2 is supported",
                         file.c_str(), version);
  }
  if (length > size) {
    return Status::error(ErrorCode::kInvalidArgument,
                         "%s: truncated GLB: the header declares %u bytes, the file has %zu",
                         file.c_str(), length, size);
  }
  if (json_type != 0x4E4F534Au) {
    return Status::error(ErrorCode::kInvalidArgument,
                         "%s: GLB chunk 0 has type 0x%08x, expected JSON", file.c_str(), json_type);
  }
  const std::uint64_t json_end = 20ull + json_length;
  if (json_length == 0 || json_end > length) {
    return Status::error(ErrorCode::kInvalidArgument,
                         "%s: GLB JSON chunk of %u bytes does not fit the declared %u bytes",
                         file.c_str(), json_length, length);
  }
  if (json_end < length) {
    if (json_end + 8 > length) {
      return Status::error(ErrorCode::kInvalidArgument,
                           "%s: GLB chunk 1 header at byte %llu is truncated", file.c_str(),
                           static_cast<unsigned long long>(json_end));
    }
    const std::uint32_t bin_length = read_u32_le(bytes.data() + json_end);
    const std::uint32_t bin_type = read_u32_le(bytes.data() + json_end + 4);
    if (bin_type != 0x004E4942u) {
      return Status::error(ErrorCode::kInvalidArgument,
                           "%s: GLB chunk 1 has type 0x%08x, expected BIN", file.c_str(), bin_type);
    }
    if (json_end + 8 + bin_length > length) {
      return Status::error(ErrorCode::kInvalidArgument,
                           "%s: truncated GLB: BIN chunk of %u bytes at byte %llu overruns the "
                           "declared %u bytes",
                           file.c_str(), bin_length, static_cast<unsigned long long>(json_end + 8),
                           length);
    }
  }
  return Status::ok_status();
}

// Locates `count` elements of `element_size` bytes, `byte_offset` bytes into
// buffer view `view_index`, spaced by the view's byteStride (when
// `allow_stride`) or tightly packed. Checks every bound first.
Status locate_elements(const tinygltf::Model& model, int view_index, std::size_t byte_offset,
                       std::size_t count, std::size_t element_size, bool allow_stride,
                       const Where& where, const unsigned char** base, std::size_t* stride) {
  const char* file = where.file.c_str();
  const char* element = where.element.c_str();
  if (view_index < 0 || static_cast<std::size_t>(view_index) >= model.bufferViews.size()) {
    return Status::error(ErrorCode::kInvalidArgument,
                         "%s: %s: bufferView %d does not exist (the file has %zu)", file, element,
                         view_index, model.bufferViews.size());
  }
  const tinygltf::BufferView& view = model.bufferViews[static_cast<std::size_t>(view_index)];
  if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= model.buffers.size()) {
    return Status::error(ErrorCode::kInvalidArgument,
                         "%s: %s: bufferView %d names buffer %d, which does not exist", file,
                         element, view_index, view.buffer);
  }
  const std::vector<unsigned char>& data = model.buffers[static_cast<std::size_t>(view.buffer)].data;
  if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset) {
    return Status::error(ErrorCode::kInvalidArgument,
                         "%s: %s: bufferView %d (offset %zu, length %zu) overruns buffer %d "
                         "(%zu bytes)",
                         file, element, view_index, view.byteOffset, view.byteLength, view.buffer,
                         data.size());
  }
  std::size_t step = element_size;
  if (allow_stride && view.byteStride != 0) {
    if (view.byteStride < element_size || view.byteStride > kMaxByteStride) {
      return Status::error(ErrorCode::kInvalidArgument,
                           "%s: %s: bufferView %d byteStride %zu is invalid for %zu-byte "
                           "elements (allowed: element size to %zu)",
                           file, element, view_index, view.byteStride, element_size,
                           kMaxByteStride);
    }
    step = view.byteStride;
  }
  if (count > 0) {
    const std::size_t available = byte_offset <= view.byteLength ? view.byteLength - byte_offset : 0;
    if (available < element_size || (count - 1) > (available - element_size) / step) {
      return Status::error(ErrorCode::kInvalidArgument,
                           "%s: %s: %zu elements of %zu bytes (stride %zu) from byte %zu overrun "
                           "bufferView %d (%zu bytes)",
                           file, element, count, element_size, step, byte_offset, view_index,
                           view.byteLength);
    }
  }
  *base = data.data() + view.byteOffset + byte_offset;
  *stride = step;
  return Status::ok_status();
}

std::size_t total_buffer_bytes(const tinygltf::Model& model) {
  std::size_t total = 0;
  for (const tinygltf::Buffer& b : model.buffers) total += b.data.size();
  return total;
}

}  // namespace

std::size_t component_size(int component_type) {
  switch (component_type) {
    case kByte:
    case kUnsignedByte:
      return 1;
    case kShort:
    case kUnsignedShort:
      return 2;
    case kUnsignedInt:
    case kFloat:
      return 4;
    default:
      return 0;
  }
}

std::size_t component_count(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
      return 4;
    case TINYGLTF_TYPE_MAT2:
      return 4;
    case TINYGLTF_TYPE_MAT3:
      return 9;
    case TINYGLTF_TYPE_MAT4:
      return 16;
    default:
      return 0;
  }
}

const char* component_name(int component_type) {
  switch (component_type) {
    case kByte:
      return "BYTE";
    case kUnsignedByte:
      return "UNSIGNED_BYTE";
    case kShort:
      return "SHORT";
    case kUnsignedShort:
      return "UNSIGNED_SHORT";
    case kUnsignedInt:
      return "UNSIGNED_INT";
    case kFloat:
      return "FLOAT";
    default:
      return "invalid";
  }
}

const char* type_name(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return "SCALAR";
    case TINYGLTF_TYPE_VEC2:
      return "VEC2";
    case TINYGLTF_TYPE_VEC3:
      return "VEC3";
    case TINYGLTF_TYPE_VEC4:
      return "VEC4";
    case TINYGLTF_TYPE_MAT2:
      return "MAT2";
    case TINYGLTF_TYPE_MAT3:
      return "MAT3";
    case TINYGLTF_TYPE_MAT4:
      return "MAT4";
    default:
      return "invalid";
  }
}

double read_component(const unsigned char* p, int component_type) {
  switch (component_type) {
    case kByte: {
      std::int8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case kUnsignedByte:
      return *p;
    case kShort: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case kUnsignedShort: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case kUnsignedInt: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case kFloat: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    default:
      return 0.0;
  }
}

// Reads an accessor into count * components doubles, applying sparse
// substitution. The caller has checked the accessor's type and component type.
Status read_accessor(const tinygltf::Model& model, const tinygltf::Accessor& accessor,
                     const Where& where, std::vector<double>* values) {
  const char* file = where.file.c_str();
  const char* element = where.element.c_str();
  const std::size_t comps = component_count(accessor.type);
  const std::size_t csize = component_size(accessor.componentType);
  if (comps == 0 || csize == 0) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: %s: invalid type %d / componentType %d",
                         file, element, accessor.type, accessor.componentType);
  }
  const std::size_t element_size = comps * csize;
  const std::size_t count = accessor.count;

  const unsigned char* base = nullptr;
  std::size_t stride = 0;
  if (accessor.bufferView >= 0) {
    Status s = locate_elements(model, accessor.bufferView, accessor.byteOffset, count, element_size,
                               true, where, &base, &stride);
    if (!s.ok()) return s;
  } else if (count > total_buffer_bytes(model) + 1024) {
    // An accessor without a bufferView is all zeros (plus sparse values); a
    // count far beyond the file's data is a malformed (or hostile) file, not
    // a mesh, and must not make us allocate without bound.
    return Status::error(ErrorCode::kInvalidArgument,
                         "%s: %s: count %zu with no bufferView is implausible for a file with "
                         "%zu bytes of buffers",
                         file, element, count, total_buffer_bytes(model));
  }

  std::vector<double> out(count * comps, 0.0);
  if (base != nullptr) {
    for (std::size_t i = 0; i < count; ++i) {
      const unsigned char* p = base + i * stride;
      for (std::size_t c = 0; c < comps; ++c) {
        out[i * comps + c] = read_component(p + c * csize, accessor.componentType);
      }
    }
  }

  if (accessor.sparse.isSparse) {
    const auto& sparse = accessor.sparse;
    if (sparse.count < 0 || static_cast<std::size_t>(sparse.count) > count) {
      return Status::error(ErrorCode::kInvalidArgument,
                           "%s: %s: sparse count %d is outside 0..%zu", file, element, sparse.count,
                           count);
    }
    const int itype = sparse.indices.componentType;
    if (itype != kUnsignedByte && itype != kUnsignedShort && itype != kUnsignedInt) {
      return Status::error(ErrorCode::kInvalidArgument,
                           "%s: %s: sparse indices componentType %d is not an unsigned integer",
                           file, element, itype);
    }
    if (sparse.indices.byteOffset < 0 || sparse.values.byteOffset < 0) {
      return Status::error(ErrorCode::kInvalidArgument, "%s: %s: negative sparse byteOffset", file,
                           element);
    }
    const auto scount = static_cast<std::size_t>(sparse.count);
    const Where index_where{where.file, where.element + " sparse indices"};
    const Where value_where{where.file, where.element + " sparse values"};
    const unsigned char* ibase = nullptr;
    const unsigned char* vbase = nullptr;
    std::size_t istride = 0;
    std::size_t vstride = 0;
    Status s = locate_elements(model, sparse.indices.bufferView,
                               static_cast<std::size_t>(sparse.indices.byteOffset), scount,
                               component_size(itype), false, index_where, &ibase, &istride);
    if (!s.ok()) return s;
    s = locate_elements(model, sparse.values.bufferView,
                        static_cast<std::size_t>(sparse.values.byteOffset), scount, element_size,
                        false, value_where, &vbase, &vstride);
    if (!s.ok()) return s;
    for (std::size_t k = 0; k < scount; ++k) {
      const double index_value = read_component(ibase + k * istride, itype);
      if (index_value >= static_cast<double>(count)) {
        return Status::error(ErrorCode::kIndexOutOfRange,
                             "%s: %s: sparse index %zu is %.0f, the accessor has %zu elements",
                             file, element, k, index_value, count);
      }
      const auto target = static_cast<std::size_t>(index_value);
      for (std::size_t c = 0; c < comps; ++c) {
        out[target * comps + c] = read_component(vbase + k * vstride + c * csize,
                                                 accessor.componentType);
      }
    }
  }
  *values = std::move(out);
  return Status::ok_status();
}

// Looks up accessor `index` and checks it holds FLOAT VEC3 data.
Status vec3_accessor(const tinygltf::Model& model, int index, const Where& where,
                     const tinygltf::Accessor** out) {
  if (index < 0 || static_cast<std::size_t>(index) >= model.accessors.size()) {
    return Status::error(ErrorCode::kInvalidArgument,
                         "%s: %s: does not exist (the file has %zu accessors)",
                         where.file.c_str(), where.element.c_str(), model.accessors.size());
  }
  const tinygltf::Accessor& a = model.accessors[static_cast<std::size_t>(index)];
  if (a.type != TINYGLTF_TYPE_VEC3 || a.componentType != kFloat) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: %s: is %s %s, expected FLOAT VEC3",
                         where.file.c_str(), where.element.c_str(),
                         component_name(a.componentType), type_name(a.type));
  }
  *out = &a;
  return Status::ok_status();
}

Status check_finite(const std::vector<double>& xyz, const Where& where) {
  for (std::size_t i = 0; i < xyz.size(); ++i) {
    if (!std::isfinite(xyz[i])) {
      const std::size_t v = i / 3;
      return Status::error(ErrorCode::kNonFiniteInput, "%s: %s: vertex %zu is (%g, %g, %g)",
                           where.file.c_str(), where.element.c_str(), v, xyz[3 * v],
                           xyz[3 * v + 1], xyz[3 * v + 2]);
    }
  }
  return Status::ok_status();
}

std::string accessor_element(const std::string& prefix, int index) {
  return prefix + " accessor " + std::to_string(index);
}

Status load_model(const std::string& path, const std::string& file, tinygltf::Model* model) {
  std::vector<unsigned char> bytes;
  Status s = detail::read_whole_file(path, &bytes);
  if (!s.ok()) return s;
  if (bytes.size() > std::numeric_limits<std::uint32_t>::max()) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: %zu bytes, glTF files are limited to 4 GiB",
                         file.c_str(), bytes.size());
  }
  const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  if (binary) {
    s = check_glb_container(bytes, file);
    if (!s.ok()) return s;
  } else if (bytes.empty()) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: empty file", file.c_str());
  }

  std::string base_dir = std::filesystem::path(path).parent_path().string();
  if (base_dir.empty()) base_dir = ".";
  tinygltf::TinyGLTF loader;
  // Pose sets need no textures: skip image decoding (and its failure modes).
  loader.SetImageLoader(
      [](tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*,
         int, void*) { return true; },
      nullptr);
  std::string err;
  std::string warn;
  bool ok = false;
  try {
    const auto size = static_cast<unsigned int>(bytes.size());
    ok = binary ? loader.LoadBinaryFromMemory(model, &err, &warn, bytes.data(), size, base_dir)
                : loader.LoadASCIIFromString(model, &err, &warn,
                                             reinterpret_cast<const char*>(bytes.data()), size,
                                             base_dir);
  } catch (const std::exception& e) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: glTF parse failed: %s", file.c_str(),
                         e.what());
  } catch (...) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: glTF parse failed", file.c_str());
  }
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
    return Status::error(ErrorCode::kInvalidArgument, "%s: not a valid %s file: %s", file.c_str(),
                         binary ? "GLB" : "glTF", err.empty() ? "unknown error" : err.c_str());
  }
  return Status::ok_status();
}

Status read_triangles(const tinygltf::Model& model, const tinygltf::Primitive& prim,
                      const std::string& file, const std::string& prim_name,
                      std::size_t vertex_count, std::vector<Triangle>* out) {
  std::vector<Triangle> triangles;
  if (prim.indices >= 0) {
    const Where idx_where{file, accessor_element(prim_name + " indices", prim.indices)};
    if (static_cast<std::size_t>(prim.indices) >= model.accessors.size()) {
      return Status::error(ErrorCode::kInvalidArgument,
                           "%s: %s: does not exist (the file has %zu accessors)", file.c_str(),
                           idx_where.element.c_str(), model.accessors.size());
    }
    const tinygltf::Accessor& ia = model.accessors[static_cast<std::size_t>(prim.indices)];
    if (ia.type != TINYGLTF_TYPE_SCALAR ||
        (ia.componentType != kUnsignedByte && ia.componentType != kUnsignedShort &&
         ia.componentType != kUnsignedInt)) {
      return Status::error(ErrorCode::kInvalidArgument,
                           "%s: %s: is %s %s, expected an unsigned integer SCALAR", file.c_str(),
                           idx_where.element.c_str(), component_name(ia.componentType),
                           type_name(ia.type));
    }
    if (ia.count % 3 != 0) {
      return Status::error(ErrorCode::kInvalidArgument,
                           "%s: %s: %zu indices is not a multiple of 3", file.c_str(),
                           idx_where.element.c_str(), ia.count);
    }
    std::vector<double> idx;
    Status s = read_accessor(model, ia, idx_where, &idx);
    if (!s.ok()) return s;
    triangles.resize(idx.size() / 3);
    for (std::size_t i = 0; i < idx.size(); ++i) {
      if (idx[i] >= static_cast<double>(vertex_count)) {
        return Status::error(ErrorCode::kIndexOutOfRange,
                             "%s: %s: index %zu (triangle %zu) is %.0f, POSITION has %zu vertices",
                             file.c_str(), idx_where.element.c_str(), i, i / 3, idx[i],
                             vertex_count);
      }
      triangles[i / 3][i % 3] = static_cast<std::int32_t>(idx[i]);
    }
  } else {
    if (vertex_count % 3 != 0) {
      return Status::error(ErrorCode::kInvalidArgument,
                           "%s: %s: no indices and %zu vertices is not a multiple of 3",
                           file.c_str(), prim_name.c_str(), vertex_count);
    }
    triangles.resize(vertex_count / 3);
    for (std::size_t t = 0; t < triangles.size(); ++t) {
      const auto v = static_cast<std::int32_t>(3 * t);
      triangles[t] = {v, v + 1, v + 2};
    }
  }
  *out = std::move(triangles);
  return Status::ok_status();
}

RenderPart primitive_part(const tinygltf::Model& model, const tinygltf::Primitive& primitive, std::size_t index,
                          std::size_t first_vertex, std::size_t vertex_count, std::size_t first_triangle,
                          std::size_t triangle_count) {
  RenderPart part;
  const int material = primitive.material;
  if (material >= 0 && static_cast<std::size_t>(material) < model.materials.size())
    part.name = model.materials[static_cast<std::size_t>(material)].name;
  if (part.name.empty()) part.name = "primitive " + std::to_string(index);
  part.first_vertex = static_cast<std::uint32_t>(first_vertex);
  part.vertex_count = static_cast<std::uint32_t>(vertex_count);
  part.first_triangle = static_cast<std::uint32_t>(first_triangle);
  part.triangle_count = static_cast<std::uint32_t>(triangle_count);
  part.source_index = static_cast<std::int32_t>(index);
  return part;
}

Status select_mesh(const tinygltf::Model& model, const GltfSelection& selection, const std::string& file,
                   int* mesh, std::vector<std::size_t>* primitives) {
  if (model.meshes.empty()) return Status::error(ErrorCode::kInvalidArgument, "%s: no meshes", file.c_str());
  auto list_meshes = [&] {
    std::string names;
    for (std::size_t m = 0; m < model.meshes.size() && m < 16; ++m)
      names += (m ? ", " : "") + std::to_string(m) +
               (model.meshes[m].name.empty() ? std::string() : " '" + model.meshes[m].name + "'");
    if (model.meshes.size() > 16) names += ", ...";
    return names;
  };
  int chosen = 0;
  if (!selection.mesh.empty()) {
    chosen = -1;
    for (std::size_t m = 0; m < model.meshes.size(); ++m)
      if (model.meshes[m].name == selection.mesh) {
        chosen = static_cast<int>(m);
        break;
      }
    const bool digits = std::all_of(selection.mesh.begin(), selection.mesh.end(),
                                    [](char c) { return c >= '0' && c <= '9'; });
    if (chosen < 0 && digits && selection.mesh.size() < 10) {
      const long index = std::strtol(selection.mesh.c_str(), nullptr, 10);
      if (index < static_cast<long>(model.meshes.size())) chosen = static_cast<int>(index);
    }
    if (chosen < 0)
      return Status::error(ErrorCode::kInvalidArgument, "%s: no mesh '%s' (by name or index); the file has %zu: %s",
                           file.c_str(), selection.mesh.c_str(), model.meshes.size(), list_meshes().c_str());
  }
  const tinygltf::Mesh& m = model.meshes[static_cast<std::size_t>(chosen)];
  if (m.primitives.empty())
    return Status::error(ErrorCode::kInvalidArgument, "%s: mesh %d has no primitives", file.c_str(), chosen);
  std::vector<std::size_t> list;
  if (selection.primitives.empty()) {
    for (std::size_t p = 0; p < m.primitives.size(); ++p) list.push_back(p);
  } else {
    for (std::int32_t p : selection.primitives) {
      if (p < 0 || static_cast<std::size_t>(p) >= m.primitives.size())
        return Status::error(ErrorCode::kInvalidArgument, "%s: mesh %d has primitives 0..%zu, not %d", file.c_str(),
                             chosen, m.primitives.size() - 1, p);
      if (std::find(list.begin(), list.end(), static_cast<std::size_t>(p)) != list.end())
        return Status::error(ErrorCode::kInvalidArgument, "%s: primitive %d is listed twice", file.c_str(), p);
      list.push_back(static_cast<std::size_t>(p));
    }
  }
  *mesh = chosen;
  *primitives = std::move(list);
  return Status::ok_status();
}

std::vector<std::size_t> triangle_primitives(const tinygltf::Mesh& mesh, const GltfSelection& selection,
                                             const std::vector<std::size_t>& chosen) {
  if (!selection.primitives.empty()) return chosen;
  std::vector<std::size_t> kept;
  for (const std::size_t p : chosen)
    if (is_triangle_primitive(mesh.primitives[p])) kept.push_back(p);
  return kept.empty() ? chosen : kept;
}

Eigen::Matrix4d node_local_matrix(const tinygltf::Node& node) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (node.matrix.size() == 16) {
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m(r, c) = node.matrix[static_cast<std::size_t>(4 * c + r)];  // column-major
    return m;
  }
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  if (node.translation.size() == 3) t.translate(Eigen::Vector3d(node.translation[0], node.translation[1], node.translation[2]));
  if (node.rotation.size() == 4)
    t.rotate(Eigen::Quaterniond(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]).normalized());
  if (node.scale.size() == 3) t.scale(Eigen::Vector3d(node.scale[0], node.scale[1], node.scale[2]));
  return t.matrix();
}

namespace {

void visit_world(const tinygltf::Model& model, int index, const Eigen::Matrix4d& parent, std::vector<std::uint8_t>* seen,
                 std::vector<Eigen::Matrix4d>* world) {
  if (index < 0 || static_cast<std::size_t>(index) >= model.nodes.size() || (*seen)[static_cast<std::size_t>(index)])
    return;  // out of range, or a cycle (invalid glTF): ignore rather than recurse forever
  (*seen)[static_cast<std::size_t>(index)] = 1;
  const tinygltf::Node& node = model.nodes[static_cast<std::size_t>(index)];
  (*world)[static_cast<std::size_t>(index)] = parent * node_local_matrix(node);
  for (int child : node.children) visit_world(model, child, (*world)[static_cast<std::size_t>(index)], seen, world);
}

}  // namespace

std::vector<int> scene_roots(const tinygltf::Model& model) {
  std::vector<int> roots;
  const int scene = model.defaultScene >= 0 ? model.defaultScene : 0;
  if (static_cast<std::size_t>(scene) < model.scenes.size()) {
    roots = model.scenes[static_cast<std::size_t>(scene)].nodes;
  } else {
    std::vector<std::uint8_t> is_child(model.nodes.size(), 0);
    for (const auto& n : model.nodes)
      for (int c : n.children)
        if (c >= 0 && static_cast<std::size_t>(c) < is_child.size()) is_child[static_cast<std::size_t>(c)] = 1;
    for (std::size_t i = 0; i < model.nodes.size(); ++i)
      if (!is_child[i]) roots.push_back(static_cast<int>(i));
  }
  return roots;
}

std::vector<Eigen::Matrix4d> node_world_matrices(const tinygltf::Model& model, std::vector<std::uint8_t>* reached) {
  std::vector<Eigen::Matrix4d> world(model.nodes.size(), Eigen::Matrix4d::Identity());
  std::vector<std::uint8_t> seen(model.nodes.size(), 0);
  for (int r : scene_roots(model)) visit_world(model, r, Eigen::Matrix4d::Identity(), &seen, &world);
  if (reached != nullptr) *reached = std::move(seen);
  return world;
}

std::vector<std::string> target_names(const tinygltf::Mesh& mesh) {
  std::vector<std::string> names;
  if (!mesh.extras.IsObject() || !mesh.extras.Has("targetNames")) return names;
  const tinygltf::Value& list = mesh.extras.Get("targetNames");
  if (!list.IsArray()) return names;
  for (std::size_t i = 0; i < list.ArrayLen(); ++i) {
    const tinygltf::Value& name = list.Get(static_cast<int>(i));
    if (!name.IsString()) return {};
    names.push_back(name.Get<std::string>());
  }
  return names;
}

std::vector<SharedMesh> meshes_sharing_targets(const tinygltf::Model& model, const GltfSelection& selection,
                                               int selected_mesh) {
  std::vector<SharedMesh> shared;
  if (!selection.mesh.empty() || !selection.primitives.empty() || selected_mesh < 0 ||
      static_cast<std::size_t>(selected_mesh) >= model.meshes.size())
    return shared;
  std::vector<std::uint8_t> reached;
  const std::vector<Eigen::Matrix4d> world = node_world_matrices(model, &reached);
  // The nodes that show mesh m in the scene, in node order; else its first
  // node at all; else none (-1: the mesh's own frame).
  auto nodes_of = [&](int mesh) {
    std::vector<int> nodes;
    for (std::size_t n = 0; n < model.nodes.size(); ++n)
      if (model.nodes[n].mesh == mesh && reached[n]) nodes.push_back(static_cast<int>(n));
    if (nodes.empty())
      for (std::size_t n = 0; n < model.nodes.size() && nodes.empty(); ++n)
        if (model.nodes[n].mesh == mesh) nodes.push_back(static_cast<int>(n));
    if (nodes.empty()) nodes.push_back(-1);
    return nodes;
  };
  auto frame = [&](int node) { return node < 0 ? Eigen::Matrix4d(Eigen::Matrix4d::Identity()) : world[static_cast<std::size_t>(node)]; };
  const std::vector<int> selected_nodes = nodes_of(selected_mesh);
  const Eigen::Matrix4d first = frame(selected_nodes.front());
  if (!first.allFinite() || !(std::abs(first.determinant()) > 1e-300)) return shared;
  const Eigen::Matrix4d into_first = first.inverse();
  auto add = [&](int mesh, int node) {
    const Eigen::Matrix4d to_first = into_first * frame(node);
    if (to_first.allFinite()) shared.push_back({mesh, node, to_first});
  };
  // Further instances of the selected mesh (a second node showing it) share its targets by definition.
  for (std::size_t k = 1; k < selected_nodes.size(); ++k) add(selected_mesh, selected_nodes[k]);
  // Only names that fit the selected mesh's own targets identify them.
  const tinygltf::Mesh& selected = model.meshes[static_cast<std::size_t>(selected_mesh)];
  const std::vector<std::string> names = target_names(selected);
  if (names.empty() || selected.primitives.empty() || selected.primitives[0].targets.size() != names.size()) return shared;
  for (std::size_t m = 0; m < model.meshes.size(); ++m) {
    if (static_cast<int>(m) == selected_mesh) continue;
    const tinygltf::Mesh& mesh = model.meshes[m];
    if (target_names(mesh) != names) continue;
    bool every_primitive = true;
    for (const auto& p : mesh.primitives) every_primitive = every_primitive && p.targets.size() == names.size();
    if (!every_primitive) continue;
    for (const int node : nodes_of(static_cast<int>(m))) add(static_cast<int>(m), node);
  }
  return shared;
}

}  // namespace shellik::baker::detail
