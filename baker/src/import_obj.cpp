// Wavefront OBJ pose-set import: one reference file and one file per pose,
// all with the same vertex count and face list.
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "file_io.h"
#include "shellik/baker/import.h"

namespace shellik::baker {
namespace {

using detail::display_name;

struct ObjMesh {
  std::vector<Vec3> vertices;
  // Polygons as resolved 0-based vertex indices, flattened; face f spans
  // [face_start[f], face_start[f + 1]).
  std::vector<std::int32_t> face_vertices;
  std::vector<std::size_t> face_start{0};
  std::vector<std::size_t> face_line;  // 1-based line number of each face
};

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// Splits a line into whitespace-separated tokens (views into the line).
void tokenize(std::string_view line, std::vector<std::string_view>* tokens) {
  tokens->clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (i > start) tokens->push_back(line.substr(start, i - start));
  }
}

bool parse_double(std::string_view token, double* value) {
  const char* first = token.data();
  const char* last = token.data() + token.size();
  if (first != last && *first == '+') ++first;  // from_chars rejects a leading '+'
  const auto result = std::from_chars(first, last, *value);
  return result.ec == std::errc() && result.ptr == last;
}

// The vertex part of a face item ("7", "7/2", "7/2/5", "7//5").
bool parse_face_index(std::string_view item, long long* index) {
  const std::size_t slash = item.find('/');
  std::string_view head = item.substr(0, slash);
  const char* first = head.data();
  const char* last = head.data() + head.size();
  if (first != last && *first == '+') ++first;
  const auto result = std::from_chars(first, last, *index);
  if (result.ec != std::errc() || result.ptr != last || first == last) return false;
  if (slash == std::string_view::npos) return true;
  // The texture and normal parts must be empty or integers; they are not used.
  std::string_view rest = item.substr(slash + 1);
  for (int part = 0; part < 2; ++part) {
    const std::size_t next = rest.find('/');
    const std::string_view field = rest.substr(0, next);
    if (!field.empty()) {
      long long ignored = 0;
      const char* f0 = field.data();
      const char* f1 = field.data() + field.size();
      const auto r = std::from_chars(f0, f1, ignored);
      if (r.ec != std::errc() || r.ptr != f1) return false;
    }
    if (next == std::string_view::npos) return true;
    rest = rest.substr(next + 1);
  }
  return false;  // more than three parts
}

Status parse_obj(const std::string& path, ObjMesh* mesh) {
  const std::string file = display_name(path);
  std::vector<unsigned char> bytes;
  Status s = detail::read_whole_file(path, &bytes);
  if (!s.ok()) return s;
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());

  ObjMesh out;
  std::vector<std::string_view> tokens;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    const std::size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    tokenize(line, &tokens);
    if (tokens.empty()) continue;

    if (tokens[0] == "v") {
      double xyz[3] = {0.0, 0.0, 0.0};
      if (tokens.size() < 4 || !parse_double(tokens[1], &xyz[0]) ||
          !parse_double(tokens[2], &xyz[1]) || !parse_double(tokens[3], &xyz[2])) {
        return Status::error(ErrorCode::kInvalidArgument,
                             "%s:%zu: malformed vertex line (expected v x y z)", file.c_str(),
                             line_no);
      }
      if (!std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) || !std::isfinite(xyz[2])) {
        return Status::error(ErrorCode::kNonFiniteInput, "%s:%zu: vertex %zu is (%g, %g, %g)",
                             file.c_str(), line_no, out.vertices.size(), xyz[0], xyz[1], xyz[2]);
      }
      out.vertices.emplace_back(xyz[0], xyz[1], xyz[2]);
    } else if (tokens[0] == "f") {
      if (tokens.size() < 4) {
        return Status::error(ErrorCode::kInvalidArgument,
                             "%s:%zu: face %zu has %zu vertices, at least 3 are needed",
                             file.c_str(), line_no, out.face_line.size(), tokens.size() - 1);
      }
      for (std::size_t k = 1; k < tokens.size(); ++k) {
        long long index = 0;
        if (!parse_face_index(tokens[k], &index)) {
          return Status::error(ErrorCode::kInvalidArgument,
                               "%s:%zu: face %zu: malformed vertex reference '%.*s'", file.c_str(),
                               line_no, out.face_line.size(), static_cast<int>(tokens[k].size()),
                               tokens[k].data());
        }
        // Positive indices are 1-based; negative ones count back from the
        // last vertex read so far; 0 is invalid.
        const auto so_far = static_cast<long long>(out.vertices.size());
        const long long resolved = index > 0 ? index - 1 : so_far + index;
        if (index == 0 || resolved < 0 || resolved > std::numeric_limits<std::int32_t>::max()) {
          return Status::error(ErrorCode::kIndexOutOfRange,
                               "%s:%zu: face %zu: vertex index %lld is out of range (%lld "
                               "vertices read so far)",
                               file.c_str(), line_no, out.face_line.size(), index, so_far);
        }
        out.face_vertices.push_back(static_cast<std::int32_t>(resolved));
      }
      out.face_start.push_back(out.face_vertices.size());
      out.face_line.push_back(line_no);
    }
    // Every other statement (vt, vn, g, o, s, usemtl, mtllib, l, p, ...) is ignored.
  }

  // Positive indices may point forward; check them against the final count.
  const auto vertex_count = static_cast<std::int64_t>(out.vertices.size());
  for (std::size_t f = 0; f + 1 < out.face_start.size(); ++f) {
    for (std::size_t k = out.face_start[f]; k < out.face_start[f + 1]; ++k) {
      if (out.face_vertices[k] >= vertex_count) {
        return Status::error(ErrorCode::kIndexOutOfRange,
                             "%s:%zu: face %zu: vertex index %d is out of range (the file has "
                             "%lld vertices)",
                             file.c_str(), out.face_line[f], f, out.face_vertices[k] + 1,
                             static_cast<long long>(vertex_count));
      }
    }
  }
  *mesh = std::move(out);
  return Status::ok_status();
}

std::vector<Triangle> fan_triangulate(const ObjMesh& mesh) {
  std::vector<Triangle> tris;
  for (std::size_t f = 0; f + 1 < mesh.face_start.size(); ++f) {
    const std::size_t first = mesh.face_start[f];
    for (std::size_t k = first + 1; k + 1 < mesh.face_start[f + 1]; ++k) {
      tris.push_back({mesh.face_vertices[first], mesh.face_vertices[k], mesh.face_vertices[k + 1]});
    }
  }
  return tris;
}

}  // namespace

Status import_pose_set_obj(const std::string& reference_obj, std::span<const std::string> pose_objs,
                           PoseSet* out) {
  const std::string ref_file = display_name(reference_obj);
  if (out == nullptr) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: output PoseSet is null", ref_file.c_str());
  }
  ObjMesh reference;
  Status s = parse_obj(reference_obj, &reference);
  if (!s.ok()) return s;
  if (reference.vertices.empty()) {
    return Status::error(ErrorCode::kEmptyMesh, "%s: no vertices", ref_file.c_str());
  }
  if (reference.vertices.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: %zu vertices is too many",
                         ref_file.c_str(), reference.vertices.size());
  }
  if (reference.face_line.empty()) {
    return Status::error(ErrorCode::kEmptyMesh, "%s: no faces", ref_file.c_str());
  }

  PoseSet set;
  set.triangles = fan_triangulate(reference);
  set.examples.reserve(pose_objs.size());
  set.names.reserve(pose_objs.size());
  for (const std::string& pose_path : pose_objs) {
    const std::string file = display_name(pose_path);
    ObjMesh pose;
    s = parse_obj(pose_path, &pose);
    if (!s.ok()) return s;
    if (pose.vertices.size() != reference.vertices.size()) {
      return Status::error(ErrorCode::kConnectivityMismatch,
                           "%s: %zu vertices, the reference %s has %zu", file.c_str(),
                           pose.vertices.size(),
                           std::filesystem::path(reference_obj).filename().string().c_str(),
                           reference.vertices.size());
    }
    if (pose.face_line.size() != reference.face_line.size()) {
      return Status::error(ErrorCode::kConnectivityMismatch,
                           "%s: %zu faces, the reference %s has %zu", file.c_str(),
                           pose.face_line.size(),
                           std::filesystem::path(reference_obj).filename().string().c_str(),
                           reference.face_line.size());
    }
    for (std::size_t f = 0; f < reference.face_line.size(); ++f) {
      const std::size_t b0 = reference.face_start[f];
      const std::size_t e0 = reference.face_start[f + 1];
      const std::size_t b1 = pose.face_start[f];
      const std::size_t e1 = pose.face_start[f + 1];
      bool same = (e0 - b0) == (e1 - b1);
      for (std::size_t k = 0; same && k < e0 - b0; ++k) {
        same = reference.face_vertices[b0 + k] == pose.face_vertices[b1 + k];
      }
      if (!same) {
        return Status::error(ErrorCode::kConnectivityMismatch,
                             "%s:%zu: face %zu differs from the reference %s (line %zu)",
                             file.c_str(), pose.face_line[f], f,
                             std::filesystem::path(reference_obj).filename().string().c_str(),
                             reference.face_line[f]);
      }
    }
    set.examples.push_back(std::move(pose.vertices));
    set.names.push_back(std::filesystem::path(pose_path).stem().string());
  }
  set.rest = std::move(reference.vertices);
  *out = std::move(set);
  return Status::ok_status();
}

}  // namespace shellik::baker
