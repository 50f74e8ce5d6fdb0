// The project's own small skinned glTF: a strip of 10 vertices on 2 joints
// with one clip, laid out as the glTF tutorial's SimpleSkin (Khronos'
// "Simple Skin" tutorial) so that tests written against that well-known
// structure run without ../shared/data. Everything here is generated: the
// numbers come from the formulas below, the buffer is built and base64-encoded
// by this code. tests/test_import_skinned.cpp checks that the result imports
// exactly as the tutorial's file does where that file is present.
//
// The document, by index (the tests edit it by these indices):
//   nodes      0: the mesh node (mesh 0, skin 0), the root, no transform,
//                 children [1]
//              1: joint 0, translation (0, 1, 0), children [2]
//              2: joint 1, rotation (0, 0, 0, 1), animated
//   skin 0     joints [1, 2], inverseBindMatrices accessor 4
//   mesh 0     one TRIANGLES primitive: indices 0, POSITION 1, JOINTS_0 2,
//              WEIGHTS_0 3
//   accessors  0: 24 UNSIGNED_SHORT indices (8 triangles), view 0
//              1: 10 VEC3 float positions, view 1: vertex 2r + c at
//                 (c, r / 2, 0) for row r in [0, 4], column c in {0, 1}
//              2: 10 VEC4 UNSIGNED_SHORT joints (0, 1, 0, 0), view 2 at 0
//              3: 10 VEC4 float weights (1 - y/2, y/2, 0, 0), view 2 at 160
//                 (views 2 holds both, interleaved by a 16-byte stride)
//              4: 2 MAT4 inverse bind matrices, both T(-0.5, -1, 0), view 3
//              5: 12 SCALAR key times 0, 0.5, ..., 5.5, view 4 at 0
//              6: 12 VEC4 rotation keys, view 4 at 48
//   animation  0 (unnamed: the importer calls it "animation_0"): one LINEAR
//              rotation channel on node 2, sampler input 5, output 6.
// The keys turn joint 1 about +z by 0, 45, 90, 90, 45, 0, 0, -45, -90, -90,
// -45, 0 degrees; their components are rounded to three decimals (0.383,
// 0.924, 0.707), as the tutorial writes them, so that they are not quite unit
// quaternions and an importer must normalise them.
#pragma once

#include <filesystem>
#include <string>

namespace shellik::testing {

// The glTF JSON text, its one buffer embedded as a data: URI.
std::string simple_skin_gltf();

// Writes simple_skin_gltf() to `path` and returns it.
std::filesystem::path write_simple_skin_gltf(const std::filesystem::path& path);

}  // namespace shellik::testing
