// One character's OGRE mesh, laid out for the CPU upsampler: shellik writes
// shellik::Float3 arrays (12 bytes a vertex, tightly packed), so positions
// are stream 0 and normals stream 1, each a buffer of its own with exactly
// that layout. Both are HBU_DYNAMIC_WRITE_ONLY_DISCARDABLE and locked with
// HBL_DISCARD every frame, the upsampler writing into the mapped memory:
// no staging copy. The UVs (stream 2) and the triangles never change.
// One SubMesh per render part of the asset (its glTF primitives), all
// sharing the vertex data.
#pragma once

#include <span>
#include <string>

#include <OGRE/Ogre.h>

#include "shellik/asset.h"
#include "shellik/upsample.h"

namespace shellik_ogre {

class CharacterMesh {
 public:
  // Builds mesh `name` for `asset`'s render mesh, every part with `material`,
  // its positions and normals the rest pose until the first frame.
  // Both dynamic streams are write-only mappings without shadow buffers:
  // the upsampler never reads what it writes (fast_upsample.h).
  void create(const std::string& name, const shellik::Asset& asset, const std::string& material);
  const Ogre::MeshPtr& mesh() const { return mesh_; }
  std::uint32_t vertex_count() const { return count_; }

  // The mapped streams between lock() and unlock(): write every vertex
  // (HBL_DISCARD gives fresh storage, the old contents are gone).
  struct Mapped {
    std::span<shellik::Float3> positions, normals;
  };
  Mapped lock();
  void unlock();

  // What the GPU buffers hold (glGetBufferSubData; --check only).
  void read_back(std::span<shellik::Float3> positions, std::span<shellik::Float3> normals) const;

 private:
  Ogre::MeshPtr mesh_;
  Ogre::HardwareVertexBufferSharedPtr positions_, normals_;
  std::uint32_t count_ = 0;
};

}  // namespace shellik_ogre
