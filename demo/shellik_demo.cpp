// shellik-demo (console edition): poses the project's own bar by example.
// It plays ten frames of an IK target moving the bar's top ring into a bend,
// solving for positions and example weights together, and prints per frame
// what the solver did. The windowed player replaces this (issue 4).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <numbers>

#include "shellik/content/deformers.h"
#include "shellik/content/selection.h"
#include "shellik/content/shapes.h"
#include "shellik/solver.h"

namespace {

int run(int frames) {
  using namespace shellik;
  const content::BarParams params;
  const PoseSet bar = content::make_bar_pose_set(params);
  ShellModel model;
  if (Status s = ShellModel::build(bar, &model); !s.ok()) {
    std::fprintf(stderr, "shellik-demo: bar: %s\n", s.message());
    return 1;
  }
  const double half_ring = 0.5 * params.length / (params.rings - 1);
  const auto bottom = content::vertices_with_axis_coord_below(bar.rest, Vec3::UnitZ(), half_ring);
  const auto top = content::vertices_with_axis_coord_above(bar.rest, Vec3::UnitZ(), params.length - half_ring);
  SolverConfig config;
  config.frozen = bottom;
  config.hard_handles = top;
  config.solve_alpha = true;
  std::unique_ptr<Solver> solver;
  if (Status s = Solver::create(model, config, &solver); !s.ok()) {
    std::fprintf(stderr, "shellik-demo: solver: %s\n", s.message());
    return 1;
  }
  std::printf("bar: %d vertices, %d edges, %zu bending terms, %d examples (", model.vertex_count(),
              model.edge_count(), model.bend_edges().size(), model.example_count());
  for (std::size_t i = 0; i < bar.names.size(); ++i) std::printf("%s%s", i ? ", " : "", bar.names[i].c_str());
  std::printf(")\nhandles: top ring (%zu vertices), frozen: bottom ring (%zu vertices); solver state %zu bytes\n",
              top.size(), bottom.size(), solver->memory_bytes());
  std::printf("target: the top ring of a bar bent by 135 degrees, reached over %d frames\n\n", frames);
  std::printf("frame  iters  energy      stretch     bend        alpha (per example)              time ms\n");
  std::vector<Vec3> targets(top.size());
  for (int frame = 1; frame <= frames; ++frame) {
    const double angle = 135.0 * std::numbers::pi / 180.0 * frame / frames;
    const auto bent = content::bend(bar.rest, Vec3::Zero(), Vec3::UnitZ(), Vec3::UnitX(), angle,
                                    0.25 * params.length, 0.75 * params.length);
    for (std::size_t h = 0; h < top.size(); ++h) targets[h] = bent[static_cast<std::size_t>(top[h])];
    SolveInput input;
    input.handle_targets = targets;
    SolveSettings settings;
    settings.max_iterations = 20;
    const SolveResult r = solver->solve(input, settings);
    if (!r.status.ok()) {
      std::fprintf(stderr, "shellik-demo: frame %d: %s\n", frame, r.status.message());
      return 1;
    }
    const double ms = r.timings.assembly_ms + r.timings.factorization_ms +
                      r.timings.back_substitution_ms + r.timings.line_search_ms;
    std::printf("%5d  %5d  %-10.4g  %-10.4g  %-10.4g ", frame, r.iterations, r.energy,
                r.stretch_energy, r.bend_energy);
    for (double a : solver->alpha()) std::printf(" %6.3f", a);
    std::printf("   %7.2f\n", ms);
  }
  std::printf("\nThe bend example takes the weight (bend_90 and bend_180 share it beyond 90 degrees);\n"
              "the twist and stretch examples stay near zero.\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 10;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--frames") == 0 && i + 1 < argc) {
      frames = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--help") == 0) {
      std::printf("usage: shellik-demo [--frames N]\n");
      return 0;
    } else {
      std::fprintf(stderr, "shellik-demo: unknown argument '%s' (try --help)\n", argv[i]);
      return 1;
    }
  }
  if (frames < 1 || frames > 100000) {
    std::fprintf(stderr, "shellik-demo: --frames must be between 1 and 100000\n");
    return 1;
  }
  return run(frames);
}
