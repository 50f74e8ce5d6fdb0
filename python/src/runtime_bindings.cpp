// The runtime in Python: Asset, Instance, Targets, SolveSettings, SolveResult.
// Outputs are NumPy views of the runtime's own memory (kept alive by the
// object that owns it) or buffers the caller passes, written in place.
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "common.h"

namespace shellik::python {

InstanceUse::InstanceUse(InstanceHolder& holder) : holder_(holder) {
  if (holder_.busy.exchange(true, std::memory_order_acquire))
    raise(ErrorCode::kInvalidArgument, "this Instance is in use on another thread (one thread at a time per Instance)");
}
InstanceUse::~InstanceUse() { holder_.busy.store(false, std::memory_order_release); }

std::int32_t handle_index(const Asset& asset, const py::handle& key) {
  if (py::isinstance<py::str>(key)) {
    const std::string name = key.cast<std::string>();
    const std::int32_t h = asset.find_handle(name);
    if (h < 0) {
      std::string names;
      for (std::uint32_t i = 0; i < asset.handle_count(); ++i)
        names += (i ? ", " : "") + std::string(asset.handle_name(i));
      raise(ErrorCode::kInvalidArgument, "no handle named '" + name + "' (the asset has: " + names + ")");
    }
    return h;
  }
  if (py::isinstance<py::int_>(key) && !py::isinstance<py::bool_>(key)) {
    const long long h = key.cast<long long>();
    if (h < 0 || h >= static_cast<long long>(asset.handle_count()))
      raise(ErrorCode::kIndexOutOfRange, "handle " + std::to_string(h) + " is out of range (the asset has " +
                                             std::to_string(asset.handle_count()) + ")");
    return static_cast<std::int32_t>(h);
  }
  raise(ErrorCode::kInvalidArgument, "a handle is a name (str) or an index (int), not " +
                                         py::str(py::type::handle_of(key)).cast<std::string>());
}

AssetPtr open_asset(std::vector<std::byte> bytes) {
  auto holder = std::make_shared<AssetHolder>();
  holder->bytes = std::move(bytes);
  if (reinterpret_cast<std::uintptr_t>(holder->bytes.data()) % 16 != 0) {
    // operator new gives 16 bytes on every platform the module builds for;
    // this keeps the promise Asset::open needs if one did not.
    raise(ErrorCode::kInvalidArgument, "the asset's buffer is not 16-byte aligned");
  }
  check(Asset::open(holder->bytes, &holder->asset));
  return holder;
}

namespace {

AssetPtr asset_from_buffer(const py::buffer& data) {
  const py::buffer_info info = data.request();
  if (info.ndim != 1 && !(info.ndim == 0 && info.size == 0))
    raise(ErrorCode::kInvalidArgument, "an asset is a one-dimensional buffer of bytes");
  const std::size_t n = static_cast<std::size_t>(info.size * info.itemsize);
  std::vector<std::byte> bytes(n);
  if (info.strides.empty() || info.strides[0] == info.itemsize) {
    if (n) std::memcpy(bytes.data(), info.ptr, n);
  } else {
    raise(ErrorCode::kInvalidArgument, "an asset's buffer must be contiguous");
  }
  py::gil_scoped_release release;  // validation of a large asset takes a while
  return open_asset(std::move(bytes));
}

AssetPtr asset_from_file(const std::string& path) {
  std::vector<std::byte> bytes;
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) raise(ErrorCode::kInvalidArgument, "cannot read '" + path + "'");
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    in.seekg(0);
    if (size < 0) raise(ErrorCode::kInvalidArgument, "cannot read '" + path + "'");
    bytes.resize(static_cast<std::size_t>(size));
    in.read(reinterpret_cast<char*>(bytes.data()), size);
    if (!in) raise(ErrorCode::kInvalidArgument, "cannot read '" + path + "'");
  }
  py::gil_scoped_release release;
  try {
    return open_asset(std::move(bytes));
  } catch (StatusError& e) {
    e.message = path + ": " + e.message;
    throw;
  }
}

py::dict part_dict(const RenderPartView& p) {
  py::dict d;
  d["name"] = std::string(p.name);
  d["first_vertex"] = p.first_vertex;
  d["vertex_count"] = p.vertex_count;
  d["first_triangle"] = p.first_triangle;
  d["triangle_count"] = p.triangle_count;
  d["source_index"] = p.source_index;
  return d;
}

void check_level(const Asset& a, std::uint32_t level) {
  if (level >= a.level_count())
    raise(ErrorCode::kIndexOutOfRange, "level " + std::to_string(level) + " is out of range (the asset has " +
                                           std::to_string(a.level_count()) + ")");
}

// The (n, 3) float32 view of Float4 rows (x, y, z of each, w skipped).
py::array float4_xyz_view(std::span<const Float4> v, py::handle base) {
  return readonly_view(py::dtype::of<float>(), {static_cast<py::ssize_t>(v.size()), 3},
                       {static_cast<py::ssize_t>(sizeof(Float4)), static_cast<py::ssize_t>(sizeof(float))}, v.data(),
                       base);
}
py::array vec3_view(std::span<const Vec3> v, py::handle base) {
  return readonly_view(py::dtype::of<double>(), {static_cast<py::ssize_t>(v.size()), 3},
                       {static_cast<py::ssize_t>(sizeof(Vec3)), static_cast<py::ssize_t>(sizeof(double))}, v.data(),
                       base);
}
template <class T>
py::array flat_view(std::span<const T> v, py::handle base) {
  return readonly_view(py::dtype::of<T>(), {static_cast<py::ssize_t>(v.size())},
                       {static_cast<py::ssize_t>(sizeof(T))}, v.data(), base);
}
template <class T>
py::array rows_view(std::span<const T> v, py::ssize_t columns, py::handle base) {
  return readonly_view(py::dtype::of<T>(), {static_cast<py::ssize_t>(v.size()) / columns, columns},
                       {static_cast<py::ssize_t>(sizeof(T)) * columns, static_cast<py::ssize_t>(sizeof(T))}, v.data(),
                       base);
}

CpuUpsampler upsampler_of(const std::string& name) {
  if (name == "fast") return CpuUpsampler::kFast;
  if (name == "reference") return CpuUpsampler::kReference;
  raise(ErrorCode::kInvalidArgument, "upsampler must be 'fast' or 'reference', not '" + name + "'");
}
LinearSolver linear_solver_of(const std::string& name) {
  if (name == "block_cholesky") return LinearSolver::kBlockCholesky;
  if (name == "block_cholesky_portable") return LinearSolver::kBlockCholeskyPortable;
  if (name == "simplicial_ldlt") return LinearSolver::kSimplicialLDLT;
  raise(ErrorCode::kInvalidArgument,
        "linear_solver must be 'block_cholesky', 'block_cholesky_portable' or 'simplicial_ldlt', not '" + name + "'");
}

// A target from a Python value: a point (3 numbers), or a 3x4 / 4x4 matrix
// (a rigid transform of the handle's rest vertices), or a (value, weight) pair
// for a soft handle.
HandleTarget target_from(const Asset& asset, const py::handle& key, const py::handle& value) {
  HandleTarget t;
  t.handle = handle_index(asset, key);
  py::handle v = value;
  if (py::isinstance<py::tuple>(value) && py::len(value) == 2 && !py::isinstance<py::float_>(value[py::int_(0)]) &&
      !py::isinstance<py::int_>(value[py::int_(0)])) {
    const py::tuple pair = py::reinterpret_borrow<py::tuple>(value);
    v = pair[0];
    t.weight = pair[1].cast<double>();
  }
  const py::array a = py::array::ensure(v);
  if (a && a.ndim() == 2) {
    t.kind = HandleTarget::Kind::kTransform;
    t.transform = matrix34_input(v, "target transform");
  } else {
    const std::vector<double> p = double_input(v, "target point", 3);
    t.kind = HandleTarget::Kind::kPoint;
    t.point = Vec3(p[0], p[1], p[2]);
  }
  return t;
}

std::vector<HandleTarget> targets_from_dict(const Asset& asset, const py::dict& d) {
  std::vector<HandleTarget> out;
  out.reserve(d.size());
  for (const auto& [key, value] : d) out.push_back(target_from(asset, key, value));
  return out;
}

// Span of a Targets object or a dict {handle: value}; `scratch` holds the latter.
std::span<const HandleTarget> targets_arg(const Asset& asset, const py::handle& object,
                                          std::vector<HandleTarget>* scratch) {
  if (py::isinstance<Targets>(object)) return object.cast<const Targets&>().targets;
  if (py::isinstance<py::dict>(object)) {
    *scratch = targets_from_dict(asset, py::reinterpret_borrow<py::dict>(object));
    return *scratch;
  }
  raise(ErrorCode::kInvalidArgument, "targets are a shellik.Targets or a dict {handle: point or matrix}");
}

}  // namespace

void register_runtime(py::module_& m) {
  // --- Asset ---------------------------------------------------------------
  py::class_<AssetHolder, AssetPtr>(m, "Asset", py::buffer_protocol(),
                                    "A baked character (.shk), validated once and immutable. "
                                    "Asset(data) takes the bytes (copied once); Asset.load(path) reads a file. "
                                    "The asset stays alive as long as an Instance or a view of it does. "
                                    "memoryview(asset) gives its bytes.")
      .def(py::init(&asset_from_buffer), py::arg("data"))
      .def_static("load", &asset_from_file, py::arg("path"), "Reads and validates a .shk file.")
      .def_buffer([](AssetHolder& a) {
        return py::buffer_info(a.bytes.data(), 1, py::format_descriptor<std::uint8_t>::format(), 1,
                               {static_cast<py::ssize_t>(a.bytes.size())}, {py::ssize_t{1}}, /*readonly=*/true);
      })
      .def_property_readonly("size", [](const AssetHolder& a) { return a.bytes.size(); }, "bytes")
      .def_property_readonly("version", [](const AssetHolder& a) { return a.asset.version(); })
      .def_property_readonly("writer", [](const AssetHolder& a) { return std::string(a.asset.writer()); })
      .def_property_readonly("render_vertex_count", [](const AssetHolder& a) { return a.asset.render_vertex_count(); })
      .def_property_readonly("render_triangle_count",
                             [](const AssetHolder& a) { return a.asset.render_triangle_count(); })
      .def_property_readonly("shell_vertex_count", [](const AssetHolder& a) { return a.asset.shell_vertex_count(); })
      .def_property_readonly("example_count", [](const AssetHolder& a) { return a.asset.example_count(); })
      .def_property_readonly("level_count", [](const AssetHolder& a) { return a.asset.level_count(); })
      .def_property_readonly("handle_count", [](const AssetHolder& a) { return a.asset.handle_count(); })
      .def_property_readonly("bbox_diagonal", [](const AssetHolder& a) { return a.asset.bbox_diagonal(); })
      .def_property_readonly("example_names",
                             [](const AssetHolder& a) {
                               std::vector<std::string> names;
                               for (std::uint32_t i = 0; i < a.asset.example_count(); ++i)
                                 names.emplace_back(a.asset.example_name(i));
                               return names;
                             })
      .def_property_readonly("handle_names",
                             [](const AssetHolder& a) {
                               std::vector<std::string> names;
                               for (std::uint32_t i = 0; i < a.asset.handle_count(); ++i)
                                 names.emplace_back(a.asset.handle_name(i));
                               return names;
                             })
      .def(
          "find_handle", [](const AssetHolder& a, const std::string& name) { return a.asset.find_handle(name); },
          py::arg("name"), "The handle's index, or -1.")
      .def(
          "handle_frozen",
          [](const AssetHolder& a, const py::handle& h) {
            return a.asset.handle_kind(static_cast<std::uint32_t>(handle_index(a.asset, h))) == asset::HandleKind::kFrozen;
          },
          py::arg("handle"))
      .def(
          "handle_shell_vertices",
          [](py::object self, const py::handle& h) {
            const AssetHolder& a = self.cast<const AssetHolder&>();
            return flat_view(a.asset.handle_shell_vertices(static_cast<std::uint32_t>(handle_index(a.asset, h))), self);
          },
          py::arg("handle"), "The handle's shell vertices (a read-only view).")
      .def(
          "handle_render_vertices",
          [](const AssetHolder& a, const py::handle& h) {
            const auto shell = a.asset.handle_shell_vertices(static_cast<std::uint32_t>(handle_index(a.asset, h)));
            std::vector<std::uint32_t> out;
            const auto to_shell = a.asset.render_to_shell();
            for (std::uint32_t r = 0; r < to_shell.size(); ++r)
              for (std::uint32_t s : shell)
                if (to_shell[r] == s) out.push_back(r);
            return py::array_t<std::uint32_t>(static_cast<py::ssize_t>(out.size()), out.data());
          },
          py::arg("handle"), "The render vertices that are the handle's shell vertices (a copy).")
      .def(
          "handle_rest_centroid",
          [](const AssetHolder& a, const py::handle& h, std::uint32_t level) {
            check_level(a.asset, level);
            const std::int32_t handle = handle_index(a.asset, h);
            const AssetLevel& l = a.asset.level(level);
            const std::uint32_t first = a.asset.handle_first_vertex(static_cast<std::uint32_t>(handle));
            const std::size_t n = a.asset.handle_shell_vertices(static_cast<std::uint32_t>(handle)).size();
            Vec3 c = Vec3::Zero();
            for (std::size_t k = 0; k < n; ++k) c += l.model.rest_positions()[l.handle_vertices[first + k]];
            return Vec3(c / static_cast<double>(n));
          },
          py::arg("handle"), py::arg("level") = 0,
          "Where a point target puts the handle at rest: its vertices' rest centroid on that level (float64).")
      .def_property_readonly("render_part_count", [](const AssetHolder& a) { return a.asset.render_part_count(); })
      .def_property_readonly("render_parts",
                             [](const AssetHolder& a) {
                               py::list parts;
                               for (std::uint32_t p = 0; p < a.asset.render_part_count(); ++p)
                                 parts.append(part_dict(a.asset.render_part(p)));
                               return parts;
                             })
      .def_property_readonly(
          "render_rest", [](py::object self) { return float4_xyz_view(self.cast<const AssetHolder&>().asset.render_rest(), self); },
          "(render vertices, 3) float32, a read-only view")
      .def_property_readonly(
          "render_triangles",
          [](py::object self) { return rows_view(self.cast<const AssetHolder&>().asset.render_triangles(), 3, self); },
          "(render triangles, 3) uint32, a read-only view")
      .def_property_readonly(
          "render_to_shell",
          [](py::object self) { return flat_view(self.cast<const AssetHolder&>().asset.render_to_shell(), self); })
      .def(
          "level_vertex_count",
          [](const AssetHolder& a, std::uint32_t level) {
            check_level(a.asset, level);
            return a.asset.level(level).model.vertex_count();
          },
          py::arg("level"))
      .def(
          "level_region_count",
          [](const AssetHolder& a, std::uint32_t level) {
            check_level(a.asset, level);
            return a.asset.level(level).model.region_count();
          },
          py::arg("level"))
      .def(
          "level_rest_positions",
          [](py::object self, std::uint32_t level) {
            const AssetHolder& a = self.cast<const AssetHolder&>();
            check_level(a.asset, level);
            return vec3_view(a.asset.level(level).model.rest_positions(), self);
          },
          py::arg("level"), "(level vertices, 3) float64, a read-only view")
      .def(
          "level_shell_vertices",
          [](py::object self, std::uint32_t level) {
            const AssetHolder& a = self.cast<const AssetHolder&>();
            check_level(a.asset, level);
            return flat_view(a.asset.level(level).shell_vertex, self);
          },
          py::arg("level"), "per coarse vertex, its shell vertex (a read-only view)")
      .def("__repr__", [](const AssetHolder& a) {
        std::ostringstream s;
        s << "<shellik.Asset " << a.bytes.size() << " bytes: " << a.asset.render_vertex_count() << " render vertices, "
          << a.asset.example_count() << " examples, " << a.asset.handle_count() << " handles, levels";
        for (std::uint32_t l = 0; l < a.asset.level_count(); ++l) s << " " << a.asset.level(l).model.vertex_count();
        s << ">";
        return s.str();
      });

  // --- SolveSettings ---------------------------------------------------------
  py::class_<SolveSettings::Dynamics>(m, "Dynamics", "The dynamic mode (SolveSettings.dynamics; solver.h): mass 0 is off.")
      .def(py::init<>())
      .def_readwrite("mass", &SolveSettings::Dynamics::mass)
      .def_readwrite("time_step", &SolveSettings::Dynamics::time_step)
      .def_readwrite("damping", &SolveSettings::Dynamics::damping)
      .def_readwrite("gravity", &SolveSettings::Dynamics::gravity)
      .def_readwrite("max_step", &SolveSettings::Dynamics::max_step);

  py::class_<SolveSettings> settings_class(m, "SolveSettings",
                                     "A solve's settings (shellik/solver.h, every field and its range). "
                                     "SolveSettings() solves to convergence; frame_settings(n) is a game frame.");
  settings_class.def(py::init<>())
      .def(py::init([](const SolveSettings& s) { return s; }), py::arg("other"), "a copy")
      .def_readwrite("stretch_stiffness", &SolveSettings::stretch_stiffness)
      .def_readwrite("bend_stiffness", &SolveSettings::bend_stiffness)
      .def_readwrite("alpha_regularization", &SolveSettings::alpha_regularization)
      .def_readwrite("placement_anchor", &SolveSettings::placement_anchor)
      .def_readwrite("interpolation_anchor", &SolveSettings::interpolation_anchor)
      .def_readwrite("region_smoothness", &SolveSettings::region_smoothness)
      .def_readwrite("region_prior", &SolveSettings::region_prior)
      .def_readwrite("restart_from_blend", &SolveSettings::restart_from_blend)
      .def_readwrite("carry_warm_start", &SolveSettings::carry_warm_start)
      .def_readwrite("blend_ridge", &SolveSettings::blend_ridge)
      .def_readwrite("shadow_interval", &SolveSettings::shadow_interval)
      .def_readwrite("shadow_phase", &SolveSettings::shadow_phase)
      .def_readwrite("shadow_iterations", &SolveSettings::shadow_iterations)
      .def_readwrite("shadow_lifetime", &SolveSettings::shadow_lifetime)
      .def_readwrite("shadow_rest", &SolveSettings::shadow_rest)
      .def_readwrite("adopt_shadow", &SolveSettings::adopt_shadow)
      .def_readwrite("max_iterations", &SolveSettings::max_iterations)
      .def_readwrite("substeps", &SolveSettings::substeps)
      .def_readwrite("energy_tolerance", &SolveSettings::energy_tolerance)
      .def_readwrite("step_tolerance", &SolveSettings::step_tolerance)
      .def_readwrite("initial_damping", &SolveSettings::initial_damping)
      .def_readwrite("min_damping", &SolveSettings::min_damping)
      .def_readwrite("max_step_expansions", &SolveSettings::max_step_expansions)
      .def_readwrite("predict_motion", &SolveSettings::predict_motion)
      .def_readwrite("refactor_interval", &SolveSettings::refactor_interval)
      .def_readwrite("max_cg_iterations", &SolveSettings::max_cg_iterations)
      .def_readwrite("cg_tolerance", &SolveSettings::cg_tolerance)
      .def_readwrite("time_limit_ms", &SolveSettings::time_limit_ms)
      .def_readwrite("dynamics", &SolveSettings::dynamics)
      .def("validate", [](const SolveSettings& s) { check(Solver::validate_settings(s)); },
           "Raises shellik.Error for a value outside its range.");
  m.def("frame_settings", &frame_settings, py::arg("iterations") = 1,
        py::arg("tolerance") = SolveSettings{}.energy_tolerance,
        "A game frame's settings: warm started, at most `iterations` Gauss-Newton iterations, ending early once one "
        "lowers the energy by less than `tolerance` of it (FrameJob's default: 1).");

  // --- SolveResult -----------------------------------------------------------
  py::class_<SolveTimings>(m, "SolveTimings")
      .def_readonly("assembly_ms", &SolveTimings::assembly_ms)
      .def_readonly("factorization_ms", &SolveTimings::factorization_ms)
      .def_readonly("back_substitution_ms", &SolveTimings::back_substitution_ms)
      .def_readonly("line_search_ms", &SolveTimings::line_search_ms)
      .def_readonly("start_ms", &SolveTimings::start_ms)
      .def_readonly("shadow_ms", &SolveTimings::shadow_ms)
      .def_readonly("solve_ms", &SolveTimings::solve_ms)
      .def_readonly("frame_fit_ms", &SolveTimings::frame_fit_ms)
      .def_readonly("upsample_ms", &SolveTimings::upsample_ms)
      .def_readonly("factorizations", &SolveTimings::factorizations)
      .def_readonly("cg_iterations", &SolveTimings::cg_iterations);
  py::class_<SolveResult>(m, "SolveResult", "What a solve did (shellik/solver.h). A failed solve raises instead.")
      .def_readonly("converged", &SolveResult::converged)
      .def_readonly("time_limited", &SolveResult::time_limited)
      .def_readonly("stalled", &SolveResult::stalled)
      .def_readonly("iterations", &SolveResult::iterations)
      .def_readonly("initial_energy", &SolveResult::initial_energy)
      .def_readonly("energy", &SolveResult::energy)
      .def_readonly("stretch_energy", &SolveResult::stretch_energy)
      .def_readonly("bend_energy", &SolveResult::bend_energy)
      .def_readonly("soft_energy", &SolveResult::soft_energy)
      .def_readonly("regularizer_energy", &SolveResult::regularizer_energy)
      .def_readonly("anchor_energy", &SolveResult::anchor_energy)
      .def_readonly("region_energy", &SolveResult::region_energy)
      .def_readonly("inertia_energy", &SolveResult::inertia_energy)
      .def_readonly("teleported", &SolveResult::teleported)
      .def_readonly("max_handle_error", &SolveResult::max_handle_error)
      .def_readonly("damping", &SolveResult::damping)
      .def_readonly("blend_energy", &SolveResult::blend_energy)
      .def_readonly("restarted", &SolveResult::restarted)
      .def_readonly("far_above_blend", &SolveResult::far_above_blend)
      .def_readonly("reference_energy", &SolveResult::reference_energy)
      .def_readonly("far_above_reference", &SolveResult::far_above_reference)
      .def_readonly("took_shadow", &SolveResult::took_shadow)
      .def_readonly("shadow_iterations", &SolveResult::shadow_iterations)
      .def_readonly("timings", &SolveResult::timings)
      .def("__repr__", [](const SolveResult& r) {
        std::ostringstream s;
        s << "<shellik.SolveResult energy " << r.energy << ", " << r.iterations << " iterations"
          << (r.converged ? ", converged" : "") << (r.took_shadow ? ", took the shadow" : "") << ">";
        return s.str();
      });

  // --- Targets ---------------------------------------------------------------
  py::class_<Targets, TargetsPtr>(
      m, "Targets",
      "A fixed list of handle targets for set_targets, FrameJob and CrowdJob. points (n, 3), transforms (n, 3, 4) "
      "and weights (n,) are writable float64 NumPy views of the targets themselves: write them each frame, no copy "
      "is made. kinds says which each target is: 'point' (the handle's rest centroid goes to the point) or "
      "'transform' (each handle vertex goes to transform @ rest).")
      .def(py::init([](const AssetHolder& asset, const py::iterable& handles, const std::string& kind) {
             HandleTarget::Kind k = HandleTarget::Kind::kPoint;
             if (kind == "transform") k = HandleTarget::Kind::kTransform;
             else if (kind != "point") raise(ErrorCode::kInvalidArgument, "kind must be 'point' or 'transform', not '" + kind + "'");
             auto t = std::make_shared<Targets>();
             for (const py::handle h : handles) {
               HandleTarget target;
               target.handle = handle_index(asset.asset, h);
               target.kind = k;
               // Start at the handle's rest placement: a point at its rest
               // centroid on the finest level, an identity transform.
               const std::uint32_t first = asset.asset.handle_first_vertex(static_cast<std::uint32_t>(target.handle));
               const std::size_t n = asset.asset.handle_shell_vertices(static_cast<std::uint32_t>(target.handle)).size();
               const AssetLevel& l0 = asset.asset.level(0);
               Vec3 c = Vec3::Zero();
               for (std::size_t v = 0; v < n; ++v) c += l0.model.rest_positions()[l0.handle_vertices[first + v]];
               target.point = c / static_cast<double>(n);
               t->targets.push_back(target);
             }
             return t;
           }),
           py::arg("asset"), py::arg("handles"), py::arg("kind") = "point")
      .def("__len__", [](const Targets& t) { return t.targets.size(); })
      .def_property_readonly("handles",
                             [](const Targets& t) {
                               std::vector<std::int32_t> h;
                               for (const HandleTarget& x : t.targets) h.push_back(x.handle);
                               return h;
                             })
      .def_property_readonly(
          "points",
          [](py::object self) {
            Targets& t = self.cast<Targets&>();
            HandleTarget* base = t.targets.data();
            return writable_view(py::dtype::of<double>(), {static_cast<py::ssize_t>(t.targets.size()), 3},
                                 {static_cast<py::ssize_t>(sizeof(HandleTarget)), static_cast<py::ssize_t>(sizeof(double))},
                                 t.targets.empty() ? nullptr : base->point.data(), self);
          },
          "(n, 3) float64, writable view")
      .def_property_readonly(
          "transforms",
          [](py::object self) {
            Targets& t = self.cast<Targets&>();
            HandleTarget* base = t.targets.data();
            // Eigen's 3x4 is column-major: element (r, c) at (3c + r) doubles.
            return writable_view(py::dtype::of<double>(), {static_cast<py::ssize_t>(t.targets.size()), 3, 4},
                                 {static_cast<py::ssize_t>(sizeof(HandleTarget)), static_cast<py::ssize_t>(sizeof(double)),
                                  static_cast<py::ssize_t>(3 * sizeof(double))},
                                 t.targets.empty() ? nullptr : base->transform.data(), self);
          },
          "(n, 3, 4) float64 [R | t], writable view")
      .def_property_readonly(
          "weights",
          [](py::object self) {
            Targets& t = self.cast<Targets&>();
            HandleTarget* base = t.targets.data();
            return writable_view(py::dtype::of<double>(), {static_cast<py::ssize_t>(t.targets.size())},
                                 {static_cast<py::ssize_t>(sizeof(HandleTarget))},
                                 t.targets.empty() ? nullptr : &base->weight, self);
          },
          "(n,) float64, writable view: inf (shellik.HARD) for a hard handle, a finite weight >= 0 on a soft one")
      .def_property(
          "kinds",
          [](const Targets& t) {
            std::vector<std::string> k;
            for (const HandleTarget& x : t.targets) k.push_back(x.kind == HandleTarget::Kind::kPoint ? "point" : "transform");
            return k;
          },
          [](Targets& t, const std::vector<std::string>& kinds) {
            if (kinds.size() != t.targets.size())
              raise(ErrorCode::kInvalidArgument, "kinds: one per target (" + std::to_string(t.targets.size()) + ")");
            std::vector<HandleTarget::Kind> k;
            for (const std::string& s : kinds) {
              if (s == "point") k.push_back(HandleTarget::Kind::kPoint);
              else if (s == "transform") k.push_back(HandleTarget::Kind::kTransform);
              else raise(ErrorCode::kInvalidArgument, "a kind is 'point' or 'transform', not '" + s + "'");
            }
            for (std::size_t i = 0; i < k.size(); ++i) t.targets[i].kind = k[i];
          });
  m.attr("HARD") = HandleTarget::kHard;

  // --- Instance --------------------------------------------------------------
  py::class_<InstanceHolder, InstancePtr>(
      m, "Instance",
      "One character playing an Asset (shellik/instance.h). It keeps its asset alive. One thread at a time uses it "
      "(another is refused with shellik.Error); solves release the GIL.")
      .def(py::init([](AssetPtr asset, std::uint32_t level, bool solve_alpha, const std::string& upsampler,
                       const std::string& linear_solver, const py::iterable& soft_handles) {
             if (!asset) raise(ErrorCode::kInvalidArgument, "an Instance needs an Asset");
             auto h = std::make_shared<InstanceHolder>();
             h->asset = asset;
             for (const py::handle s : soft_handles) h->soft_handles.push_back(handle_index(asset->asset, s));
             InstanceConfig config;
             config.level = level;
             config.solve_alpha = solve_alpha;
             config.upsampler = upsampler_of(upsampler);
             config.linear_solver = linear_solver_of(linear_solver);
             config.soft_handles = h->soft_handles;
             check(Instance::create(asset->asset, config, &h->instance));
             return h;
           }),
           py::arg("asset"), py::arg("level") = 0, py::arg("solve_alpha") = true, py::arg("upsampler") = "fast",
           py::arg("linear_solver") = "block_cholesky", py::arg("soft_handles") = py::tuple())
      .def_property_readonly("asset", [](const InstanceHolder& h) { return h.asset; })
      .def_property_readonly("level", [](const InstanceHolder& h) { return h.instance->level(); })
      .def_property_readonly("render_vertex_count",
                             [](const InstanceHolder& h) { return h.asset->asset.render_vertex_count(); })
      .def_property_readonly("memory_bytes", [](const InstanceHolder& h) { return h.instance->memory_bytes(); })
      .def(
          "set_targets",
          [](InstanceHolder& h, const py::handle& targets) {
            std::vector<HandleTarget> scratch;
            const auto span = targets_arg(h.asset->asset, targets, &scratch);
            InstanceUse use(h);
            check(h.instance->set_targets(span));
          },
          py::arg("targets"),
          "Moves some handles' targets: a shellik.Targets, or a dict {handle: point (3,) | matrix (3x4, 4x4) | "
          "(value, weight)}. Refused targets change nothing.")
      .def(
          "validate_targets",
          [](InstanceHolder& h, const py::handle& targets) {
            std::vector<HandleTarget> scratch;
            check(h.instance->validate_targets(targets_arg(h.asset->asset, targets, &scratch)));
          },
          py::arg("targets"))
      .def(
          "solve",
          [](InstanceHolder& h, const SolveSettings* settings, const py::handle& alpha) {
            const SolveSettings s = settings ? *settings : SolveSettings{};
            std::vector<double> a;
            if (!alpha.is_none()) a = double_input(alpha, "alpha", h.asset->asset.example_count());
            InstanceUse use(h);
            check(h.instance->validate_solve(s, a));
            SolveResult r;
            {
              py::gil_scoped_release release;
              r = h.instance->solve(s, a);
            }
            check(r.status);
            return r;
          },
          py::arg("settings") = nullptr, py::arg("alpha") = py::none(),
          "Solves one frame (SolveSettings() by default: to convergence). alpha: fixed-alpha instances only.")
      .def(
          "upsample",
          [](InstanceHolder& h, const py::handle& positions, const py::handle& normals, bool compute_normals) {
            const std::size_t n = h.asset->asset.render_vertex_count();
            py::object pos_obj = py::reinterpret_borrow<py::object>(positions), nrm_obj = py::reinterpret_borrow<py::object>(normals);
            if (pos_obj.is_none()) pos_obj = py::array_t<float>({static_cast<py::ssize_t>(n), py::ssize_t{3}});
            if (nrm_obj.is_none() && compute_normals) nrm_obj = py::array_t<float>({static_cast<py::ssize_t>(n), py::ssize_t{3}});
            Float3Buffer p = float3_output(pos_obj, n, "positions");
            Float3Buffer q;
            if (!nrm_obj.is_none()) q = float3_output(nrm_obj, n, "normals");
            InstanceUse use(h);
            Status s;
            {
              py::gil_scoped_release release;
              s = h.instance->upsample(p.span, q.span);  // empty normals: positions only
            }
            check(s);
            return py::make_tuple(pos_obj, nrm_obj);
          },
          py::arg("positions") = py::none(), py::arg("normals") = py::none(), py::arg("compute_normals") = true,
          "Render-mesh positions and normals, written in place into the given float32 (n, 3) buffers (new NumPy "
          "arrays when None). Returns (positions, normals).")
      .def(
          "reset", [](InstanceHolder& h) {
            InstanceUse use(h);
            h.instance->reset();
          },
          "The next solve is a cold start.")
      .def(
          "pose_example",
          [](InstanceHolder& h, std::uint32_t example) {
            InstanceUse use(h);
            check(h.instance->pose_example(example));
          },
          py::arg("example"))
      .def(
          "start_from",
          [](InstanceHolder& h, InstanceHolder& coarser) {
            if (&h == &coarser) raise(ErrorCode::kInvalidArgument, "an instance cannot start from itself");
            InstanceUse use(h);
            check(h.instance->start_from(*coarser.instance));
          },
          py::arg("coarser"))
      .def_property(
          "root_transform",
          [](const InstanceHolder& h) { return Eigen::Matrix4d(h.instance->root_transform().matrix()); },
          [](InstanceHolder& h, const py::handle& matrix) {
            const Eigen::Matrix<double, 3, 4> t = matrix34_input(matrix, "root_transform");
            Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
            iso.linear() = t.leftCols<3>();
            iso.translation() = t.col(3);
            InstanceUse use(h);
            check(h.instance->set_root_transform(iso));
          },
          "world_from_model, 4x4 (set: a 3x4 or 4x4 rotation and translation)")
      .def_property_readonly("coarse_positions",
                             [](py::object self) {
                               return vec3_view(self.cast<const InstanceHolder&>().instance->coarse_positions(), self);
                             },
                             "(level vertices, 3) float64, a read-only live view")
      .def_property_readonly("velocities",
                             [](py::object self) {
                               return vec3_view(self.cast<const InstanceHolder&>().instance->velocities(), self);
                             })
      .def_property_readonly("alpha",
                             [](py::object self) { return flat_view(self.cast<const InstanceHolder&>().instance->alpha(), self); },
                             "(examples,) float64, a read-only live view")
      .def_property_readonly("region_count", [](const InstanceHolder& h) { return h.instance->region_count(); })
      .def_property_readonly("region_alpha",
                             [](py::object self) {
                               const InstanceHolder& h = self.cast<const InstanceHolder&>();
                               return rows_view(h.instance->region_alpha(),
                                                static_cast<py::ssize_t>(h.asset->asset.example_count()), self);
                             },
                             "(regions, examples) float64, a read-only live view")
      .def("__repr__", [](const InstanceHolder& h) {
        return "<shellik.Instance level " + std::to_string(h.instance->level()) + " (" +
               std::to_string(h.asset->asset.level(h.instance->level()).model.vertex_count()) + " vertices)>";
      });
}

}  // namespace shellik::python
