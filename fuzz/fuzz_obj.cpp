// OBJ import: the input is split at the first "\n#POSE\n" line into the
// reference and one pose (no marker: the reference is its own pose).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_support.h"
#include "shellik/baker/import.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  constexpr std::string_view kMarker = "\n#POSE\n";
  const std::size_t split = text.find(kMarker);
  const std::string_view reference = text.substr(0, split);
  const std::string_view pose = split == std::string_view::npos ? text : text.substr(split + kMarker.size());
  const std::string ref_path = shellik::fuzz::write_scratch(data, reference.size(), "-ref.obj");
  const std::string pose_path = shellik::fuzz::write_scratch(reinterpret_cast<const std::uint8_t*>(pose.data()),
                                                             pose.size(), "-pose.obj");
  shellik::PoseSet set;
  const std::string poses[] = {pose_path};
  (void)shellik::baker::import_pose_set_obj(ref_path, poses, &set);
  return 0;
}
