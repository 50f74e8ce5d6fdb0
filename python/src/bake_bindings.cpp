// The baker in Python: bake() from arrays, bake_file() from a file with the
// command line's options (shellik-bake, baker/cli/shellik_bake.cpp), and the
// importers and the glTF writer a pipeline needs around them. The same input
// and options give the same bytes as shellik-bake (tests/python/test_bake.py).
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "shellik/baker/asset_writer.h"
#include "shellik/baker/bake.h"
#include "shellik/baker/export_gltf.h"
#include "shellik/baker/import.h"
#include "shellik/baker/import_assimp.h"
#include "shellik/baker/import_extras.h"
#include "shellik/baker/import_skinned.h"
#include "common.h"

namespace shellik::python {

namespace {

using baker::BakeDescription;
using baker::BakeExtras;
using baker::HandleSpec;

std::string path_of(const py::handle& p) {
  return py::str(py::module_::import("os").attr("fspath")(p)).cast<std::string>();
}

std::string read_text(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) raise(ErrorCode::kInvalidArgument, std::string("cannot read the ") + what + " '" + path + "'");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A description: a path to a JSON file (str or os.PathLike), or a dict in
// the same format (README, "Bake description"). None: the defaults.
BakeDescription description_of(const py::handle& d) {
  BakeDescription out;
  if (d.is_none()) return out;
  if (py::isinstance<py::dict>(d)) {
    const std::string text = py::module_::import("json").attr("dumps")(d).cast<std::string>();
    check(baker::parse_bake_description(text, "description", &out));
    return out;
  }
  const std::string path = path_of(d);
  check(baker::parse_bake_description(read_text(path, "description"), path, &out));
  return out;
}

// The handles a flag (or keyword) gives override the description's of that name.
void add_handle(BakeDescription* d, HandleSpec spec) {
  for (HandleSpec& h : d->handles)
    if (h.name == spec.name) {
      h = std::move(spec);
      return;
    }
  d->handles.push_back(std::move(spec));
}

// The keyword options shared by bake() and bake_file(), applied over the
// description in the command line's order: index handles, frozen regions,
// node handles, attribute handles.
struct BakeOptions {
  py::object description = py::none();
  py::object levels = py::none();
  py::object handles = py::none(), frozen = py::none(), handle_nodes = py::none(), handle_attributes = py::none();
  py::object stiffness_attribute = py::none(), inertia_attribute = py::none();
  py::object regions = py::none(), region_method = py::none(), region_blend_rings = py::none();
  py::object bend_drop_margin = py::none(), exclude_examples = py::none(), register_examples = py::none();
  py::object max_influences = py::none(), threads = py::none(), glue_stiffness = py::none();
};

HandleSpec index_handle(const py::handle& name, const py::handle& vertices, bool frozen) {
  HandleSpec spec;
  spec.name = name.cast<std::string>();
  spec.vertices = index_input(vertices, ("handle '" + spec.name + "'").c_str(), 0);
  spec.frozen = frozen;
  if (spec.vertices.empty()) raise(ErrorCode::kInvalidArgument, "handle '" + spec.name + "' has no vertices");
  return spec;
}

BakeDescription description_with(const BakeOptions& o) {
  BakeDescription d = description_of(o.description);
  if (!o.levels.is_none()) d.levels = index_input(o.levels, "levels", 0);
  if (!o.stiffness_attribute.is_none()) d.stiffness_attribute = o.stiffness_attribute.cast<std::string>();
  if (!o.inertia_attribute.is_none()) d.inertia_attribute = o.inertia_attribute.cast<std::string>();
  if (!o.regions.is_none()) d.regions = o.regions.cast<std::int32_t>();
  if (!o.region_method.is_none()) d.region_method = o.region_method.cast<std::string>();
  if (!o.region_blend_rings.is_none()) d.region_blend_rings = o.region_blend_rings.cast<std::int32_t>();
  if (!o.bend_drop_margin.is_none()) d.bend_drop_margin = o.bend_drop_margin.cast<double>();
  if (!o.exclude_examples.is_none())
    for (const py::handle e : o.exclude_examples) d.exclude_examples.push_back(e.cast<std::string>());
  if (!o.register_examples.is_none()) d.register_examples = o.register_examples.cast<bool>();
  if (!o.max_influences.is_none()) d.max_influences = o.max_influences.cast<std::uint32_t>();
  if (!o.threads.is_none()) d.threads = o.threads.cast<std::int32_t>();
  if (!o.glue_stiffness.is_none()) d.glue_stiffness = o.glue_stiffness.cast<double>();
  auto dict = [](const py::object& x, const char* what) {
    if (!py::isinstance<py::dict>(x)) raise(ErrorCode::kInvalidArgument, std::string(what) + ": expected a dict {name: ...}");
    return py::reinterpret_borrow<py::dict>(x);
  };
  if (!o.handles.is_none())
    for (const auto& [name, v] : dict(o.handles, "handles")) add_handle(&d, index_handle(name, v, false));
  if (!o.frozen.is_none())
    for (const auto& [name, v] : dict(o.frozen, "frozen")) add_handle(&d, index_handle(name, v, true));
  if (!o.handle_nodes.is_none())
    for (const auto& [name, v] : dict(o.handle_nodes, "handle_nodes")) {
      HandleSpec spec;
      spec.name = name.cast<std::string>();
      if (py::isinstance<py::tuple>(v) && py::len(v) == 2) {
        spec.node = v[py::int_(0)].cast<std::string>();
        spec.node_vertex_count = v[py::int_(1)].cast<std::int32_t>();
      } else {
        spec.node = v.cast<std::string>();
      }
      add_handle(&d, std::move(spec));
    }
  if (!o.handle_attributes.is_none())
    for (const auto& [name, v] : dict(o.handle_attributes, "handle_attributes")) {
      HandleSpec spec;
      spec.name = name.cast<std::string>();
      spec.attribute = v.cast<std::string>();
      add_handle(&d, std::move(spec));
    }
  return d;
}

// Progress from the bake (its own thread, the GIL released) to a Python
// callable(step, fraction). An exception the callable raises stops nothing
// mid-step; it is raised when the bake returns (and no asset is returned).
struct Progress {
  py::object callable;
  std::mutex mutex;
  std::unique_ptr<py::error_already_set> error;

  baker::ProgressFn fn() {
    if (callable.is_none()) return {};
    return [this](const char* step, double fraction) {
      py::gil_scoped_acquire gil;
      std::lock_guard<std::mutex> lock(mutex);
      if (error) return;
      try {
        callable(step, fraction);
      } catch (py::error_already_set& e) {
        error = std::make_unique<py::error_already_set>(std::move(e));
      }
    };
  }
  void rethrow() {
    if (error) {
      py::error_already_set e = std::move(*error);
      error.reset();
      throw e;
    }
  }
};

struct BakeResult {
  py::bytes data;
  py::object report;
  std::vector<std::string> notes;
};

BakeResult run_bake(const PoseSet& poses, const BakeExtras& extras, const BakeDescription& description,
                    const py::object& progress_callable) {
  Progress progress;
  progress.callable = progress_callable;
  std::vector<std::byte> bytes;
  baker::BakeReport report;
  Status s;
  {
    py::gil_scoped_release release;
    s = baker::bake(poses, extras, description, &bytes, &report, progress.fn());
  }
  progress.rethrow();
  check(s);
  BakeResult r;
  r.data = py::bytes(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  r.report = py::module_::import("json").attr("loads")(baker::report_to_json(report));
  return r;
}

void write_atomically(const std::string& path, std::span<const std::byte> bytes) {
  Status s;
  {
    py::gil_scoped_release release;
    s = baker::write_file_atomically(path, bytes);
  }
  check(s);
}

std::span<const std::byte> bytes_of(const py::bytes& b) {
  char* data = nullptr;
  Py_ssize_t size = 0;
  PyBytes_AsStringAndSize(b.ptr(), &data, &size);
  return {reinterpret_cast<const std::byte*>(data), static_cast<std::size_t>(size)};
}

// Examples: a list of (n, 3) arrays or one (k, n, 3) array.
std::vector<std::vector<Vec3>> examples_input(const py::handle& examples, std::size_t n) {
  std::vector<std::vector<Vec3>> out;
  if (examples.is_none()) return out;
  const py::array a = py::array::ensure(examples);
  if (a && a.ndim() == 3) {
    for (py::ssize_t i = 0; i < a.shape(0); ++i)
      out.push_back(vec3_input(a[py::int_(i)], ("example " + std::to_string(i)).c_str(), static_cast<std::ptrdiff_t>(n)));
    return out;
  }
  std::size_t i = 0;
  for (const py::handle e : examples) {
    out.push_back(vec3_input(e, ("example " + std::to_string(i)).c_str(), static_cast<std::ptrdiff_t>(n)));
    ++i;
  }
  return out;
}

PoseSet pose_set_input(const py::handle& rest, const py::handle& triangles, const py::handle& examples,
                       const py::handle& names) {
  PoseSet p;
  p.rest = vec3_input(rest, "rest");
  const std::vector<std::int32_t> t = index_input(triangles, "triangles", 3);
  p.triangles.resize(t.size() / 3);
  for (std::size_t i = 0; i < p.triangles.size(); ++i) p.triangles[i] = {t[3 * i], t[3 * i + 1], t[3 * i + 2]};
  p.examples = examples_input(examples, p.rest.size());
  if (!names.is_none())
    for (const py::handle n : names) p.names.push_back(n.cast<std::string>());
  if (!p.names.empty() && p.names.size() != p.examples.size())
    raise(ErrorCode::kInvalidArgument, "example_names: " + std::to_string(p.names.size()) + " names for " +
                                           std::to_string(p.examples.size()) + " examples");
  return p;
}

py::array vec3_array(const std::vector<Vec3>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  double* d = a.mutable_data();
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int c = 0; c < 3; ++c) d[3 * i + static_cast<std::size_t>(c)] = v[i][c];
  return a;
}

py::dict pose_set_dict(const PoseSet& p) {
  py::dict d;
  d["rest"] = vec3_array(p.rest);
  py::array_t<std::int32_t> t({static_cast<py::ssize_t>(p.triangles.size()), py::ssize_t{3}});
  for (std::size_t i = 0; i < p.triangles.size(); ++i)
    for (int c = 0; c < 3; ++c) t.mutable_data()[3 * i + static_cast<std::size_t>(c)] = p.triangles[i][static_cast<std::size_t>(c)];
  d["triangles"] = t;
  py::list examples;
  for (const auto& e : p.examples) examples.append(vec3_array(e));
  d["examples"] = examples;
  d["names"] = p.names;
  py::list parts;
  for (const RenderPart& r : p.parts) {
    py::dict x;
    x["name"] = r.name;
    x["first_vertex"] = r.first_vertex;
    x["vertex_count"] = r.vertex_count;
    x["first_triangle"] = r.first_triangle;
    x["triangle_count"] = r.triangle_count;
    x["source_index"] = r.source_index;
    parts.append(x);
  }
  d["parts"] = parts;
  return d;
}

std::vector<RenderPart> parts_input(const py::handle& parts) {
  std::vector<RenderPart> out;
  if (parts.is_none()) return out;
  for (const py::handle h : parts) {
    const py::dict d = py::reinterpret_borrow<py::dict>(h);
    RenderPart r;
    r.name = d.contains("name") ? d["name"].cast<std::string>() : std::string();
    r.first_vertex = d["first_vertex"].cast<std::uint32_t>();
    r.vertex_count = d["vertex_count"].cast<std::uint32_t>();
    r.first_triangle = d["first_triangle"].cast<std::uint32_t>();
    r.triangle_count = d["triangle_count"].cast<std::uint32_t>();
    r.source_index = d.contains("source_index") ? d["source_index"].cast<std::int32_t>() : -1;
    out.push_back(r);
  }
  return out;
}

// The import of a file as shellik-bake does it (baker/cli/shellik_bake.cpp):
// Assimp formats, OBJ with pose files, glTF morph targets (mesh and
// primitive selection), or a skinned glTF's clips.
struct FileInput {
  std::string input;
  std::vector<std::string> pose_files;
  std::vector<baker::ClipSample> clips;
  std::vector<int> keyframes;
  std::string up, mirror, mesh;
  std::vector<std::int32_t> primitives;
  bool uses_glTF_only_options = false;  // node or attribute handles, painted attributes
};

baker::ClipSample clip_of(const py::handle& c) {
  baker::ClipSample s;
  if (py::isinstance<py::str>(c)) {
    s.clip = c.cast<std::string>();
    return s;
  }
  if (py::isinstance<py::tuple>(c) && py::len(c) == 2) {
    s.clip = c[py::int_(0)].cast<std::string>();
    const py::handle second = c[py::int_(1)];
    if (py::isinstance<py::int_>(second)) s.every_n_frames = second.cast<int>();
    else s.times = double_input(second, "clip times");
    if (s.every_n_frames < 0) raise(ErrorCode::kInvalidArgument, "clip '" + s.clip + "': a frame step must be > 0");
    return s;
  }
  raise(ErrorCode::kInvalidArgument,
        "a clip is NAME, (NAME, [seconds, ...]) or (NAME, every_n_frames)");
}

void import_file(const FileInput& in, PoseSet* poses, BakeExtras* extras, std::vector<std::string>* notes) {
  const std::string extension = std::filesystem::path(in.input).extension().string();
  const bool through_assimp = baker::is_assimp_input(in.input);
  if ((!in.keyframes.empty() || !in.up.empty() || !in.mirror.empty()) && !through_assimp)
    raise(ErrorCode::kInvalidArgument, "keyframes, up and mirror are for the formats read through Assimp (not glTF or OBJ)");
  Status s;
  if (through_assimp) {
    if (!in.mesh.empty() || !in.primitives.empty() || in.uses_glTF_only_options)
      raise(ErrorCode::kInvalidArgument, "mesh, primitives, node and attribute handles and painted attributes read glTF; for " +
                                             extension + " give handles by vertex index");
    baker::AssimpImportOptions options;
    options.samples = in.clips;
    options.keyframes = in.keyframes;
    options.pose_files = in.pose_files;
    options.up = in.up;
    options.mirror = in.mirror;
    s = baker::import_pose_set_assimp(in.input, options, poses, notes);
  } else if (extension == ".obj" || extension == ".OBJ") {
    if (!in.mesh.empty() || !in.primitives.empty()) raise(ErrorCode::kInvalidArgument, "mesh and primitives are for glTF input");
    s = baker::import_pose_set_obj(in.input, in.pose_files, poses);
  } else {
    if (!in.pose_files.empty()) raise(ErrorCode::kInvalidArgument, "poses are for OBJ input only");
    const baker::GltfSelection selection{in.mesh, in.primitives};
    const bool selects = !in.mesh.empty() || !in.primitives.empty();
    if (selects && !in.clips.empty())
      raise(ErrorCode::kInvalidArgument, "mesh and primitives choose a morph-target mesh; a skinned file's clips read the "
                                         "first mesh with a skin");
    baker::SkinnedImportOptions skinned;
    skinned.samples = in.clips;
    baker::ExtrasMesh posed = baker::ExtrasMesh::kFirstMesh;
    if (!in.clips.empty()) {
      s = baker::import_pose_set_skinned(in.input, skinned, poses);
      posed = baker::ExtrasMesh::kSkinnedMesh;
    } else {
      s = baker::import_pose_set_gltf(in.input, selection, poses, notes);
      if (s.ok() && poses->examples.empty() && !selects) {
        PoseSet sampled;
        if (baker::import_pose_set_skinned(in.input, skinned, &sampled).ok()) {
          *poses = std::move(sampled);
          posed = baker::ExtrasMesh::kSkinnedMesh;
        }
      }
    }
    if (s.ok() && extras) s = baker::import_gltf_extras(in.input, posed, selection, extras);
  }
  if (!s.ok()) throw StatusError{s.code(), in.input + ": " + s.message()};
}

FileInput file_input(const py::handle& input, const py::handle& poses, const py::handle& clips,
                     const py::handle& keyframes, const py::handle& up, const py::handle& mirror,
                     const py::handle& mesh, const py::handle& primitives) {
  FileInput in;
  in.input = path_of(input);
  if (!poses.is_none())
    for (const py::handle p : poses) in.pose_files.push_back(path_of(p));
  if (!clips.is_none()) {
    if (py::isinstance<py::str>(clips)) in.clips.push_back(clip_of(clips));
    else
      for (const py::handle c : clips) in.clips.push_back(clip_of(c));
  }
  if (!keyframes.is_none()) {
    const std::vector<std::int32_t> k = index_input(keyframes, "keyframes", 0);
    in.keyframes.assign(k.begin(), k.end());
  }
  if (!up.is_none()) in.up = up.cast<std::string>();
  if (!mirror.is_none()) in.mirror = mirror.cast<std::string>();
  if (!mesh.is_none()) in.mesh = py::str(mesh).cast<std::string>();
  if (!primitives.is_none()) in.primitives = index_input(primitives, "primitives", 0);
  return in;
}

}  // namespace

void register_bake(py::module_& m) {
  py::class_<BakeResult>(m, "BakeResult", "A bake's asset bytes (data), its report (a dict) and the importer's notes.")
      .def_readonly("data", &BakeResult::data)
      .def_readonly("report", &BakeResult::report)
      .def_readonly("notes", &BakeResult::notes)
      .def(
          "write",
          [](const BakeResult& r, const py::handle& path) { write_atomically(path_of(path), bytes_of(r.data)); },
          py::arg("path"), "Writes the asset atomically (a temporary file and a rename; never half a file).")
      .def(
          "asset",
          [](const BakeResult& r) {
            const auto b = bytes_of(r.data);
            return open_asset(std::vector<std::byte>(b.begin(), b.end()));
          },
          "The asset, opened (shellik.Asset).");

#define SHELLIK_BAKE_OPTION_ARGS                                                                                  \
  py::arg("description") = py::none(), py::arg("levels") = py::none(), py::arg("handles") = py::none(),          \
      py::arg("frozen") = py::none(), py::arg("handle_nodes") = py::none(),                                      \
      py::arg("handle_attributes") = py::none(), py::arg("stiffness_attribute") = py::none(),                    \
      py::arg("inertia_attribute") = py::none(), py::arg("regions") = py::none(),                                \
      py::arg("region_method") = py::none(), py::arg("region_blend_rings") = py::none(),                         \
      py::arg("bend_drop_margin") = py::none(), py::arg("exclude_examples") = py::none(),                        \
      py::arg("register_examples") = py::none(), py::arg("max_influences") = py::none(),                         \
      py::arg("threads") = py::none(), py::arg("glue_stiffness") = py::none(), py::arg("progress") = py::none()

  m.def(
      "bake",
      [](const py::handle& rest, const py::handle& triangles, const py::handle& examples, const py::handle& example_names,
         const py::handle& stiffness, const py::handle& inertia, const py::handle& attributes, const py::handle& nodes,
         const py::handle& parts, py::object description, py::object levels, py::object handles, py::object frozen,
         py::object handle_nodes, py::object handle_attributes, py::object stiffness_attribute,
         py::object inertia_attribute, py::object regions, py::object region_method, py::object region_blend_rings,
         py::object bend_drop_margin, py::object exclude_examples, py::object register_examples,
         py::object max_influences, py::object threads, py::object glue_stiffness, py::object progress) {
        PoseSet poses = pose_set_input(rest, triangles, examples, example_names);
        poses.parts = parts_input(parts);
        BakeExtras extras;
        const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(poses.rest.size());
        if (!attributes.is_none())
          for (const auto& [name, values] : py::reinterpret_borrow<py::dict>(attributes)) {
            const std::string key = name.cast<std::string>();
            extras.vertex_attributes.emplace_back(key, float_input(values, ("attribute '" + key + "'").c_str(), n));
          }
        if (!nodes.is_none())
          for (const auto& [name, p] : py::reinterpret_borrow<py::dict>(nodes)) {
            const std::vector<double> v = double_input(p, "node position", 3);
            extras.node_positions.emplace_back(name.cast<std::string>(), Vec3(v[0], v[1], v[2]));
          }
        BakeOptions o{description,       levels,          handles,          frozen,           handle_nodes,
                      handle_attributes, stiffness_attribute, inertia_attribute, regions,  region_method,
                      region_blend_rings, bend_drop_margin, exclude_examples, register_examples, max_influences,
                      threads,           glue_stiffness};
        // Painted arrays: the attributes the description then names.
        if (!stiffness.is_none()) {
          extras.vertex_attributes.emplace_back("_STIFFNESS", float_input(stiffness, "stiffness", n));
          if (o.stiffness_attribute.is_none()) o.stiffness_attribute = py::str("_STIFFNESS");
        }
        if (!inertia.is_none()) {
          extras.vertex_attributes.emplace_back("_INERTIA", float_input(inertia, "inertia", n));
          if (o.inertia_attribute.is_none()) o.inertia_attribute = py::str("_INERTIA");
        }
        const BakeDescription d = description_with(o);
        return run_bake(poses, extras, d, progress);
      },
      py::arg("rest"), py::arg("triangles"), py::arg("examples"), py::kw_only(), py::arg("example_names") = py::none(),
      py::arg("stiffness") = py::none(), py::arg("inertia") = py::none(), py::arg("attributes") = py::none(),
      py::arg("nodes") = py::none(), py::arg("parts") = py::none(), SHELLIK_BAKE_OPTION_ARGS,
      R"(Bakes a mesh and its example poses into an asset (BakeResult).

rest (n, 3) and triangles (m, 3) are the render mesh, examples a list of (n, 3)
arrays (or one (k, n, 3) array) with example_names. Painted per-vertex arrays:
stiffness (> 0) and inertia ([0, 1]), or any attributes={name: (n,)} that
handle_attributes, stiffness_attribute or inertia_attribute name; nodes={name:
(3,)} for handle_nodes. The other options are shellik-bake's (the description
first, the keywords over it): levels=[500, 150], handles={name: [vertex, ...]},
frozen={name: [...]}, regions, exclude_examples, ... progress(step, fraction)
is called between the bake's steps.)");

  m.def(
      "bake_file",
      [](const py::handle& input, const py::handle& output, const py::handle& report, const py::handle& poses,
         const py::handle& clips, const py::handle& keyframes, const py::handle& up, const py::handle& mirror,
         const py::handle& mesh, const py::handle& primitives, py::object description, py::object levels,
         py::object handles, py::object frozen, py::object handle_nodes, py::object handle_attributes,
         py::object stiffness_attribute, py::object inertia_attribute, py::object regions, py::object region_method,
         py::object region_blend_rings, py::object bend_drop_margin, py::object exclude_examples,
         py::object register_examples, py::object max_influences, py::object threads, py::object glue_stiffness,
         py::object progress) {
        FileInput in = file_input(input, poses, clips, keyframes, up, mirror, mesh, primitives);
        in.uses_glTF_only_options = !handle_nodes.is_none() || !handle_attributes.is_none() ||
                                    !stiffness_attribute.is_none() || !inertia_attribute.is_none();
        const BakeOptions o{description,       levels,          handles,          frozen,           handle_nodes,
                            handle_attributes, stiffness_attribute, inertia_attribute, regions,  region_method,
                            region_blend_rings, bend_drop_margin, exclude_examples, register_examples, max_influences,
                            threads,           glue_stiffness};
        const BakeDescription d = description_with(o);
        PoseSet pose_set;
        BakeExtras extras;
        std::vector<std::string> notes;
        {
          py::gil_scoped_release release;
          import_file(in, &pose_set, &extras, &notes);
        }
        BakeResult r = run_bake(pose_set, extras, d, progress);
        r.notes = notes;
        if (!output.is_none()) write_atomically(path_of(output), bytes_of(r.data));
        if (!report.is_none()) {
          const std::string json = py::module_::import("json").attr("dumps")(r.report, py::arg("indent") = 2).cast<std::string>();
          write_atomically(path_of(report), std::as_bytes(std::span(json.data(), json.size())));
        }
        return r;
      },
      py::arg("input"), py::arg("output") = py::none(), py::kw_only(), py::arg("report") = py::none(),
      py::arg("poses") = py::none(), py::arg("clips") = py::none(), py::arg("keyframes") = py::none(),
      py::arg("up") = py::none(), py::arg("mirror") = py::none(), py::arg("mesh") = py::none(),
      py::arg("primitives") = py::none(), SHELLIK_BAKE_OPTION_ARGS,
      R"(Bakes a file as shellik-bake does (the same bytes for the same input and options).

input: glTF/GLB (morph targets, or a skinned character's clips), a reference OBJ
with poses=[...], or any format Assimp reads. output: the .shk to write
(atomically; None: not written). The options are shellik-bake's: description
(a JSON path or a dict), levels, handles={name: [vertex, ...]}, frozen,
handle_nodes={name: node or (node, count)}, handle_attributes={name: attribute},
clips=[name, (name, [seconds]), (name, every_n_frames)], keyframes, up, mirror,
mesh, primitives, regions, ... report: a path for the JSON report.)");
#undef SHELLIK_BAKE_OPTION_ARGS

  m.def(
      "import_pose_set",
      [](const py::handle& input, const py::handle& poses, const py::handle& clips, const py::handle& keyframes,
         const py::handle& up, const py::handle& mirror, const py::handle& mesh, const py::handle& primitives) {
        const FileInput in = file_input(input, poses, clips, keyframes, up, mirror, mesh, primitives);
        PoseSet pose_set;
        BakeExtras extras;
        std::vector<std::string> notes;
        const bool gltf = !baker::is_assimp_input(in.input) &&
                          std::filesystem::path(in.input).extension().string() != ".obj" &&
                          std::filesystem::path(in.input).extension().string() != ".OBJ";
        {
          py::gil_scoped_release release;
          import_file(in, &pose_set, gltf ? &extras : nullptr, &notes);
        }
        py::dict d = pose_set_dict(pose_set);
        py::dict attributes;
        for (const auto& [name, values] : extras.vertex_attributes)
          attributes[py::str(name)] = py::array_t<float>(static_cast<py::ssize_t>(values.size()), values.data());
        d["attributes"] = attributes;
        py::dict nodes;
        for (const auto& [name, p] : extras.node_positions) nodes[py::str(name)] = Vec3(p);
        d["nodes"] = nodes;
        d["notes"] = notes;
        return d;
      },
      py::arg("input"), py::kw_only(), py::arg("poses") = py::none(), py::arg("clips") = py::none(),
      py::arg("keyframes") = py::none(), py::arg("up") = py::none(), py::arg("mirror") = py::none(),
      py::arg("mesh") = py::none(), py::arg("primitives") = py::none(),
      "What bake_file reads from a file: a dict of rest (n, 3), triangles (m, 3), examples [(n, 3)], names, parts, "
      "attributes {name: (n,)}, nodes {name: (3,)} and notes; bake(**it) bakes the same bytes.");

  m.def(
      "export_glb",
      [](const py::handle& path, const py::handle& rest, const py::handle& triangles, const py::handle& examples,
         const py::handle& example_names, const py::handle& attributes) {
        const PoseSet poses = pose_set_input(rest, triangles, examples, example_names);
        std::vector<baker::PaintedAttribute> painted;
        if (!attributes.is_none())
          for (const auto& [name, values] : py::reinterpret_borrow<py::dict>(attributes)) {
            const std::string key = name.cast<std::string>();
            painted.emplace_back(key, float_input(values, ("attribute '" + key + "'").c_str(),
                                                  static_cast<std::ptrdiff_t>(poses.rest.size())));
          }
        const std::string p = path_of(path);
        Status s;
        {
          py::gil_scoped_release release;
          s = baker::export_pose_set_glb(poses, painted, p);
        }
        check(s);
      },
      py::arg("path"), py::arg("rest"), py::arg("triangles"), py::arg("examples"), py::kw_only(),
      py::arg("example_names") = py::none(), py::arg("attributes") = py::none(),
      "Writes a mesh and its poses as a .glb the baker reads (morph targets; painted attributes, names from '_'), "
      "atomically. Positions are stored as float32: quantize_for_gltf gives what reading the file back gives.");

  m.def(
      "quantize_for_gltf",
      [](const py::handle& rest, const py::handle& examples) {
        PoseSet p;
        p.rest = vec3_input(rest, "rest");
        p.examples = examples_input(examples, p.rest.size());
        const PoseSet q = baker::quantize_pose_set_for_gltf(p);
        py::list ex;
        for (const auto& e : q.examples) ex.append(vec3_array(e));
        return py::make_tuple(vec3_array(q.rest), ex);
      },
      py::arg("rest"), py::arg("examples"),
      "(rest, examples) as export_glb stores them and the importer reads them back, bit for bit.");
}

}  // namespace shellik::python
