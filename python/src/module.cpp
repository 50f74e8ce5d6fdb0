// The Python module `shellik`: the baker and the runtime for pipeline
// scripts and the Blender add-on (docs/python_and_blender.md).
#include "shellik/asset_schema.h"
#include "shellik/version.h"
#include "common.h"

PYBIND11_MODULE(shellik, m) {
  namespace py = pybind11;
  using namespace shellik::python;
  m.doc() =
      "shellik: pose characters by example on discrete shells. bake()/bake_file() make an asset (.shk); Asset, "
      "Instance, Targets and FrameJob play it; outputs are NumPy arrays written in place. Errors raise "
      "shellik.Error with .code and .message, and change nothing.";
  m.attr("__version__") = shellik::version();
  m.attr("ASSET_FORMAT_VERSION") = shellik::asset::kFormatVersion;
  register_errors(m);
  register_runtime(m);
  register_jobs(m);
  register_bake(m);
}
