// The bake description file (JSON) and the --report output.
#include <nlohmann/json.hpp>

#include "shellik/baker/bake.h"

#include <cmath>

namespace shellik::baker {
namespace {

using Json = nlohmann::json;

Status bad(const std::string& file, const std::string& where, const std::string& what) {
  return Status::error(ErrorCode::kInvalidArgument, "%s: %s: %s", file.c_str(), where.c_str(), what.c_str());
}

Status check_keys(const Json& object, std::initializer_list<const char*> allowed, const std::string& file,
                  const std::string& where) {
  for (auto it = object.begin(); it != object.end(); ++it) {
    bool known = false;
    for (const char* key : allowed) known = known || it.key() == key;
    if (!known) return bad(file, where, "unknown key '" + it.key() + "' (a typo?)");
  }
  return Status::ok_status();
}

}  // namespace

Status parse_bake_description(const std::string& json_text, const std::string& file, BakeDescription* out) {
  const Json root = Json::parse(json_text, nullptr, /*allow_exceptions=*/false);
  if (root.is_discarded()) return bad(file, "document", "not valid JSON");
  if (!root.is_object()) return bad(file, "document", "the top level must be an object");
  if (Status s = check_keys(root,
                            {"levels", "handles", "stiffness_attribute", "inertia_attribute", "bend_drop_margin", "exclude_examples", "register_examples",
                             "max_influences", "threads", "glue_stiffness", "regions", "region_method"},
                            file, "document");
      !s.ok())
    return s;
  BakeDescription d = *out;
  if (root.contains("levels")) {
    const Json& levels = root["levels"];
    if (!levels.is_array()) return bad(file, "levels", "must be an array of vertex counts");
    d.levels.clear();
    for (const Json& l : levels) {
      if (!l.is_number_integer() || l.get<std::int64_t>() < 4 || l.get<std::int64_t>() > 10'000'000)
        return bad(file, "levels", "each level is a vertex count >= 4");
      d.levels.push_back(l.get<std::int32_t>());
    }
  }
  if (root.contains("glue_stiffness")) {
    if (!root["glue_stiffness"].is_number() || !(root["glue_stiffness"].get<double>() > 0) ||
        !std::isfinite(root["glue_stiffness"].get<double>()))
      return bad(file, "glue_stiffness", "must be a number > 0");
    d.glue_stiffness = root["glue_stiffness"].get<double>();
  }
  if (root.contains("regions")) {
    const Json& r = root["regions"];
    if (!r.is_number_integer() || r.get<std::int64_t>() < 1 || r.get<std::int64_t>() > 64)
      return bad(file, "regions", "must be an integer in 1..64 (1: the examples mixed over the whole body)");
    d.regions = r.get<std::int32_t>();
  }
  if (root.contains("region_method")) {
    const Json& r = root["region_method"];
    if (!r.is_string() || (r.get<std::string>() != "motion" && r.get<std::string>() != "rest"))
      return bad(file, "region_method", "must be \"motion\" or \"rest\"");
    d.region_method = r.get<std::string>();
  }
  if (root.contains("bend_drop_margin")) {
    if (!root["bend_drop_margin"].is_number()) return bad(file, "bend_drop_margin", "must be a number (radians)");
    d.bend_drop_margin = root["bend_drop_margin"].get<double>();
  }
  if (root.contains("max_influences")) {
    const Json& k = root["max_influences"];
    if (!k.is_number_integer() || k.get<std::int64_t>() < 1 || k.get<std::int64_t>() > 8)
      return bad(file, "max_influences", "must be an integer in 1..8");
    d.max_influences = k.get<std::uint32_t>();
  }
  if (root.contains("threads")) {
    const Json& k = root["threads"];
    if (!k.is_number_integer() || k.get<std::int64_t>() < 1 || k.get<std::int64_t>() > 256)
      return bad(file, "threads", "must be an integer in 1..256");
    d.threads = k.get<std::int32_t>();
  }
  if (root.contains("stiffness_attribute")) {
    if (!root["stiffness_attribute"].is_string()) return bad(file, "stiffness_attribute", "must be a string");
    d.stiffness_attribute = root["stiffness_attribute"].get<std::string>();
  }
  if (root.contains("inertia_attribute")) {
    if (!root["inertia_attribute"].is_string()) return bad(file, "inertia_attribute", "must be a string");
    d.inertia_attribute = root["inertia_attribute"].get<std::string>();
  }
  if (root.contains("register_examples")) {
    if (!root["register_examples"].is_boolean()) return bad(file, "register_examples", "must be true or false");
    d.register_examples = root["register_examples"].get<bool>();
  }
  if (root.contains("exclude_examples")) {
    const Json& list = root["exclude_examples"];
    if (!list.is_array()) return bad(file, "exclude_examples", "must be an array of example names");
    for (const Json& name : list) {
      if (!name.is_string()) return bad(file, "exclude_examples", "must be an array of example names");
      d.exclude_examples.push_back(name.get<std::string>());
    }
  }
  if (root.contains("handles")) {
    const Json& handles = root["handles"];
    if (!handles.is_array()) return bad(file, "handles", "must be an array of objects");
    for (std::size_t i = 0; i < handles.size(); ++i) {
      const Json& h = handles[i];
      const std::string where = "handles[" + std::to_string(i) + "]";
      if (!h.is_object()) return bad(file, where, "must be an object");
      if (Status s = check_keys(h, {"name", "vertices", "node", "node_vertex_count", "attribute", "frozen"}, file, where);
          !s.ok())
        return s;
      HandleSpec spec;
      if (!h.contains("name") || !h["name"].is_string() || h["name"].get<std::string>().empty())
        return bad(file, where, "needs a non-empty \"name\"");
      spec.name = h["name"].get<std::string>();
      int sources = 0;
      if (h.contains("vertices")) {
        ++sources;
        if (!h["vertices"].is_array() || h["vertices"].empty())
          return bad(file, where + ".vertices", "must be a non-empty array of vertex indices");
        for (const Json& v : h["vertices"]) {
          if (!v.is_number_integer() || v.get<std::int64_t>() < 0 || v.get<std::int64_t>() > INT32_MAX)
            return bad(file, where + ".vertices", "each entry must be a vertex index >= 0");
          spec.vertices.push_back(v.get<std::int32_t>());
        }
      }
      if (h.contains("node")) {
        ++sources;
        if (!h["node"].is_string()) return bad(file, where + ".node", "must be a node name");
        spec.node = h["node"].get<std::string>();
      }
      if (h.contains("node_vertex_count")) {
        if (!h["node_vertex_count"].is_number_integer() || h["node_vertex_count"].get<std::int64_t>() < 1 ||
            h["node_vertex_count"].get<std::int64_t>() > INT32_MAX)
          return bad(file, where + ".node_vertex_count", "must be an integer >= 1");
        spec.node_vertex_count = h["node_vertex_count"].get<std::int32_t>();
      }
      if (h.contains("attribute")) {
        ++sources;
        if (!h["attribute"].is_string()) return bad(file, where + ".attribute", "must be an attribute name");
        spec.attribute = h["attribute"].get<std::string>();
      }
      if (sources != 1) return bad(file, where, "give exactly one of \"vertices\", \"node\" or \"attribute\"");
      if (h.contains("frozen")) {
        if (!h["frozen"].is_boolean()) return bad(file, where + ".frozen", "must be true or false");
        spec.frozen = h["frozen"].get<bool>();
      }
      d.handles.push_back(std::move(spec));
    }
  }
  *out = std::move(d);
  return Status::ok_status();
}

std::string report_to_json(const BakeReport& r) {
  Json j;
  j["render"] = {{"vertices", r.render_vertices}, {"triangles", r.render_triangles}};
  j["shell"] = {{"vertices", r.shell_vertices},
                {"triangles", r.shell_triangles},
                {"triangles_dropped_by_welding", r.welded_triangles_dropped}};
  j["shell_repair"] = {{"path", r.shell_repair.path},
                       {"cut_edges", r.shell_repair.cut_edges},
                       {"split_vertices", r.shell_repair.split_vertices},
                       {"added_vertices", r.shell_repair.added_vertices},
                       {"components", r.shell_repair.components},
                       {"glued_parts", r.shell_repair.glued_parts}};
  j["examples"] = r.example_names;
  j["render_parts"] = Json::array();
  for (const RenderPart& part : r.render_parts)
    j["render_parts"].push_back({{"name", part.name}, {"primitive", part.source_index},
                                 {"first_vertex", part.first_vertex}, {"vertices", part.vertex_count},
                                 {"first_triangle", part.first_triangle}, {"triangles", part.triangle_count}});
  j["handles"] = r.handles;
  Json levels = Json::array();
  for (const LevelReport& l : r.levels)
    levels.push_back({{"requested_vertices", l.requested_vertices},
                      {"vertices", l.vertices},
                      {"triangles", l.triangles},
                      {"edges", l.edges},
                      {"bend_terms", l.bend_terms},
                      {"dropped_edges", l.dropped_edges},
                      {"regions", l.regions},
                      {"components", l.components},
                      {"glued_parts", l.glued_parts},
                      {"glue_edges", l.glue_edges},
                      {"copy_glue_edges", l.copy_glue_edges},
                      {"decimation_error_per_pose", l.pose_error},
                      {"max_detail_in_bbox_diagonals", l.max_detail}});
  j["levels"] = levels;
  Json timings = Json::object();
  for (const auto& [step, ms] : r.timings_ms) timings[step] = ms;
  j["timings_ms"] = timings;
  Json sections = Json::object();
  for (const auto& [kind, bytes] : r.section_bytes) sections[kind] = bytes;
  j["asset_bytes"] = r.asset_bytes;
  j["asset_bytes_by_section"] = sections;
  // Names come from files (OBJ stems, glTF strings): never let a byte that is
  // not UTF-8 abort the report.
  return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

}  // namespace shellik::baker
