// What the glTF importer must say when a GltfSelection (shellik-bake --mesh,
// --primitive) asks for what the file lacks; shared by the real-data and the
// generated-file tests. Header-only: only tests that link the baker include it.
#pragma once

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "shellik/baker/import.h"

namespace shellik::testing {

// A two-primitive file's wrong selections: an unknown mesh by name and by
// index, a primitive out of range or negative, one listed twice.
// `missing_index` is a mesh index the file lacks, `listed_twice` a primitive.
inline void expect_bad_selections_refused(const std::string& path, const std::string& file_name,
                                          const std::string& missing_index, std::int32_t listed_twice,
                                          const std::string& first_mesh_label) {
  using baker::GltfSelection;
  PoseSet set;
  set.names = {"untouched"};
  const std::string twice = "primitive " + std::to_string(listed_twice) + " is listed twice";
  const struct {
    GltfSelection selection;
    std::string expected;
  } cases[] = {
      {{"Nope", {}}, "no mesh 'Nope'"},
      {{missing_index, {}}, "no mesh '" + missing_index + "'"},
      {{"", {2}}, "primitives 0..1, not 2"},
      {{"", {-1}}, "not -1"},
      {{"", {listed_twice, listed_twice}}, twice},
  };
  for (const auto& c : cases) {
    const Status s = baker::import_pose_set_gltf(path, c.selection, &set, nullptr);
    EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument) << c.expected;
    EXPECT_NE(std::string(s.message()).find(c.expected), std::string::npos) << s.message();
    EXPECT_NE(std::string(s.message()).find(file_name), std::string::npos) << s.message();
  }
  const Status s = baker::import_pose_set_gltf(path, GltfSelection{"Nope", {}}, &set, nullptr);
  EXPECT_NE(std::string(s.message()).find(first_mesh_label), std::string::npos) << "lists the meshes there are";
  EXPECT_EQ(set.names, std::vector<std::string>{"untouched"}) << "the output is kept";
}

}  // namespace shellik::testing
