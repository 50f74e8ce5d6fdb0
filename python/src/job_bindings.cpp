// FrameJob, CrowdJob and the upsampler's ranges in Python. A job holds
// references to everything it points at (the instance, the targets, the
// output buffers), so nothing it reads can be freed under it, and run()
// releases the GIL: the frame itself is the C++ call.
#include <sstream>

#include <pybind11/stl.h>

#include "shellik/crowd_job.h"
#include "shellik/frame_job.h"
#include "common.h"

namespace shellik::python {

namespace {

// What a job's targets field holds: a Targets object (shared, its views
// written by the caller) or none.
struct HeldTargets {
  TargetsPtr targets;
  std::span<const HandleTarget> span() const {
    return targets ? std::span<const HandleTarget>(targets->targets) : std::span<const HandleTarget>{};
  }
};

TargetsPtr targets_of(const py::handle& object) {
  if (object.is_none()) return nullptr;
  if (!py::isinstance<Targets>(object))
    raise(ErrorCode::kInvalidArgument, "a job's targets are a shellik.Targets (or None)");
  return object.cast<TargetsPtr>();
}

struct PyFrameJob {
  InstancePtr instance;
  HeldTargets targets;
  std::vector<double> alpha;
  Float3Buffer positions, normals;
  FrameJob job;

  void set_positions(const py::handle& p) {
    if (p.is_none()) {
      positions = Float3Buffer{};
      job.positions = {};
      return;
    }
    Float3Buffer b = float3_output(p, instance->asset->asset.render_vertex_count(), "positions");
    job.positions = b.span;
    positions = std::move(b);
  }
  void set_normals(const py::handle& p) {
    if (p.is_none()) {
      normals = Float3Buffer{};
      job.normals = {};
      return;
    }
    Float3Buffer b = float3_output(p, instance->asset->asset.render_vertex_count(), "normals");
    job.normals = b.span;
    normals = std::move(b);
  }
  void set_alpha(const py::handle& a) {
    if (a.is_none()) alpha.clear();
    else alpha = double_input(a, "alpha", instance->asset->asset.example_count());
    job.alpha = alpha;
  }
  void set_targets(const py::handle& t) {
    targets.targets = targets_of(t);
    job.targets = targets.span();
  }
};

struct PyCrowdMember {
  InstancePtr instance;
  HeldTargets targets;
  Float3Buffer positions, normals;
  std::uint32_t update_interval = 1, phase = 0;
  bool solved = false;
  SolveResult result;
};
using CrowdMemberPtr = std::shared_ptr<PyCrowdMember>;

struct PyCrowdJob {
  std::vector<CrowdMemberPtr> members;
  std::vector<CrowdMember> cpp;  // rebuilt from members before each run
  CrowdJob job;

  void sync_in() {
    cpp.resize(members.size());
    for (std::size_t i = 0; i < members.size(); ++i) {
      const PyCrowdMember& p = *members[i];
      CrowdMember& c = cpp[i];
      c.instance = p.instance->instance.get();
      c.targets = p.targets.span();
      c.positions = p.positions.span;
      c.normals = p.normals.span;
      c.update_interval = p.update_interval;
      c.phase = p.phase;
    }
    job.members = cpp;
  }
  void sync_out(std::size_t first, std::size_t last) {
    for (std::size_t i = first; i < last && i < members.size(); ++i) {
      members[i]->solved = cpp[i].solved;
      members[i]->result = cpp[i].result;
    }
  }
};

// Marks every member's instance in use; releases them at the end.
class CrowdUse {
 public:
  explicit CrowdUse(const std::vector<CrowdMemberPtr>& members) {
    for (const CrowdMemberPtr& m : members) {
      if (!m->instance) raise(ErrorCode::kInvalidArgument, "a crowd member has no instance");
      uses_.push_back(std::make_unique<InstanceUse>(*m->instance));
    }
  }

 private:
  std::vector<std::unique_ptr<InstanceUse>> uses_;
};

}  // namespace

void register_jobs(py::module_& m) {
  py::class_<PyFrameJob>(m, "FrameJob",
                         "One character's whole frame (shellik/frame_job.h): targets, solve, frames, upsample into "
                         "positions and normals (float32 (n, 3) buffers written in place, or None). Fill it once, "
                         "write the targets' views each frame, run(). A refused job raises and changes nothing.")
      .def(py::init([](InstancePtr instance, const py::handle& targets, const SolveSettings* settings,
                       const py::handle& positions, const py::handle& normals, const py::handle& alpha,
                       bool prepare_ranges) {
             if (!instance) raise(ErrorCode::kInvalidArgument, "a FrameJob needs an Instance");
             auto j = std::make_unique<PyFrameJob>();
             j->instance = instance;
             j->job.instance = instance->instance.get();
             if (settings) j->job.settings = *settings;
             j->set_targets(targets);
             j->set_positions(positions);
             j->set_normals(normals);
             j->set_alpha(alpha);
             j->job.prepare_ranges = prepare_ranges;
             return j;
           }),
           py::arg("instance"), py::arg("targets") = py::none(), py::arg("settings") = nullptr,
           py::arg("positions") = py::none(), py::arg("normals") = py::none(), py::arg("alpha") = py::none(),
           py::arg("prepare_ranges") = false)
      .def_property_readonly("instance", [](const PyFrameJob& j) { return j.instance; })
      .def_property(
          "targets", [](const PyFrameJob& j) { return j.targets.targets; },
          [](PyFrameJob& j, const py::handle& t) { j.set_targets(t); })
      .def_property(
          "settings", [](const PyFrameJob& j) { return j.job.settings; },
          [](PyFrameJob& j, const SolveSettings& s) { j.job.settings = s; }, "a copy (set it to change it)")
      .def_property(
          "positions", [](const PyFrameJob& j) { return j.positions.owner; },
          [](PyFrameJob& j, const py::handle& p) { j.set_positions(p); })
      .def_property(
          "normals", [](const PyFrameJob& j) { return j.normals.owner; },
          [](PyFrameJob& j, const py::handle& p) { j.set_normals(p); })
      .def_property(
          "alpha", [](const PyFrameJob& j) { return j.alpha; }, [](PyFrameJob& j, const py::handle& a) { j.set_alpha(a); })
      .def_property(
          "prepare_ranges", [](const PyFrameJob& j) { return j.job.prepare_ranges; },
          [](PyFrameJob& j, bool v) { j.job.prepare_ranges = v; })
      .def_property_readonly("result", [](const PyFrameJob& j) { return j.job.result; })
      .def("validate", [](const PyFrameJob& j) { check(j.job.validate()); })
      .def(
          "run",
          [](PyFrameJob& j) {
            InstanceUse use(*j.instance);
            Status s;
            {
              py::gil_scoped_release release;
              s = j.job.run();
            }
            check(s);
            return j.job.result;
          },
          "Runs the frame (GIL released); returns its SolveResult, raises shellik.Error if refused.");

  py::class_<PyCrowdMember, CrowdMemberPtr>(m, "CrowdMember",
                                            "One character of a CrowdJob (shellik/crowd_job.h).")
      .def(py::init([](InstancePtr instance, const py::handle& targets, const py::handle& positions,
                       const py::handle& normals, std::uint32_t update_interval, std::uint32_t phase) {
             if (!instance) raise(ErrorCode::kInvalidArgument, "a CrowdMember needs an Instance");
             auto c = std::make_shared<PyCrowdMember>();
             c->instance = instance;
             c->targets.targets = targets_of(targets);
             const std::size_t n = instance->asset->asset.render_vertex_count();
             if (!positions.is_none()) c->positions = float3_output(positions, n, "positions");
             if (!normals.is_none()) c->normals = float3_output(normals, n, "normals");
             c->update_interval = update_interval;
             c->phase = phase;
             return c;
           }),
           py::arg("instance"), py::arg("targets") = py::none(), py::arg("positions") = py::none(),
           py::arg("normals") = py::none(), py::arg("update_interval") = 1, py::arg("phase") = 0)
      .def_property_readonly("instance", [](const PyCrowdMember& c) { return c.instance; })
      .def_property_readonly("targets", [](const PyCrowdMember& c) { return c.targets.targets; })
      .def_property_readonly("positions", [](const PyCrowdMember& c) { return c.positions.owner; })
      .def_property_readonly("normals", [](const PyCrowdMember& c) { return c.normals.owner; })
      .def_readwrite("update_interval", &PyCrowdMember::update_interval)
      .def_readwrite("phase", &PyCrowdMember::phase)
      .def_readonly("solved", &PyCrowdMember::solved)
      .def_readonly("result", &PyCrowdMember::result);

  py::class_<PyCrowdJob>(m, "CrowdJob",
                         "A crowd of one asset and level as ranges an engine's threads run (shellik/crowd_job.h): "
                         "validate() once a frame, then run_range(r) for r in range(range_count) on any threads "
                         "(the GIL is released), or run().")
      .def(py::init([](const std::vector<CrowdMemberPtr>& members, const SolveSettings* settings, std::uint64_t frame,
                       std::uint32_t members_per_range) {
             auto j = std::make_unique<PyCrowdJob>();
             j->members = members;
             for (const CrowdMemberPtr& c : members)
               if (!c) raise(ErrorCode::kInvalidArgument, "a crowd member is None");
             if (settings) j->job.settings = *settings;
             j->job.frame = frame;
             j->job.members_per_range = members_per_range;
             j->sync_in();
             return j;
           }),
           py::arg("members"), py::arg("settings") = nullptr, py::arg("frame") = 0, py::arg("members_per_range") = 1)
      .def_property_readonly("members", [](const PyCrowdJob& j) { return j.members; })
      .def_property(
          "settings", [](const PyCrowdJob& j) { return j.job.settings; },
          [](PyCrowdJob& j, const SolveSettings& s) { j.job.settings = s; })
      .def_property(
          "frame", [](const PyCrowdJob& j) { return j.job.frame; }, [](PyCrowdJob& j, std::uint64_t f) { j.job.frame = f; })
      .def_property(
          "members_per_range", [](const PyCrowdJob& j) { return j.job.members_per_range; },
          [](PyCrowdJob& j, std::uint32_t n) { j.job.members_per_range = n; })
      .def_property_readonly("range_count", [](PyCrowdJob& j) {
        j.sync_in();
        return j.job.range_count();
      })
      .def("validate",
           [](PyCrowdJob& j) {
             j.sync_in();
             check(j.job.validate());
           })
      .def(
          "run_range",
          [](PyCrowdJob& j, std::uint32_t range) {
            // The member list as validate() saw it: ranges on several threads
            // read it at once, so it is not rebuilt here.
            if (j.cpp.size() != j.members.size()) raise(ErrorCode::kInvalidArgument, "call validate() first");
            if (range >= j.job.range_count())
              raise(ErrorCode::kIndexOutOfRange, "range " + std::to_string(range) + " of " +
                                                     std::to_string(j.job.range_count()));
            const std::size_t first = static_cast<std::size_t>(range) * j.job.members_per_range;
            const std::size_t last = std::min(j.members.size(), first + j.job.members_per_range);
            std::vector<std::unique_ptr<InstanceUse>> uses;
            for (std::size_t i = first; i < last; ++i) uses.push_back(std::make_unique<InstanceUse>(*j.members[i]->instance));
            Status s;
            {
              py::gil_scoped_release release;
              s = j.job.run_range(range);
            }
            j.sync_out(first, last);
            check(s);
          },
          py::arg("range"))
      .def("run", [](PyCrowdJob& j) {
        j.sync_in();
        CrowdUse use(j.members);
        Status s;
        {
          py::gil_scoped_release release;
          s = j.job.run();
        }
        j.sync_out(0, j.members.size());
        check(s);
      });

  // The fast upsampler's ranges on an Instance (instance.h): prepare once,
  // then positions ranges, then normals ranges, on any threads.
  m.def(
      "prepare_upsample",
      [](InstanceHolder& h) {
        InstanceUse use(h);
        check(h.instance->prepare_upsample());
      },
      py::arg("instance"), "Phase 1 of the ranged fast upsampler (after a solve).");
  m.def(
      "upsample_positions_range",
      [](InstanceHolder& h, std::uint32_t begin, std::uint32_t end, const py::handle& positions) {
        Float3Buffer p = float3_output(positions, h.asset->asset.render_vertex_count(), "positions");
        UpsamplePositionsJob job = h.instance->upsample_positions_job(begin, end, p.span);
        Status s;
        {
          py::gil_scoped_release release;
          s = job.run();
        }
        check(s);
      },
      py::arg("instance"), py::arg("begin"), py::arg("end"), py::arg("positions"),
      "Phase 2: render vertices [begin, end) into positions (GIL released; disjoint ranges on any threads).");
  m.def(
      "upsample_normals_range",
      [](InstanceHolder& h, std::uint32_t begin, std::uint32_t end, const py::handle& normals) {
        Float3Buffer q = float3_output(normals, h.asset->asset.render_vertex_count(), "normals");
        UpsampleNormalsJob job = h.instance->upsample_normals_job(begin, end, q.span);
        Status s;
        {
          py::gil_scoped_release release;
          s = job.run();
        }
        check(s);
      },
      py::arg("instance"), py::arg("begin"), py::arg("end"), py::arg("normals"),
      "Phase 3, after every positions range: normals of [begin, end), from the positions the instance kept "
      "(outputs are write-only: the positions buffer is never read).");
}

}  // namespace shellik::python
