#include "character_mesh.h"

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace shellik_ogre {
namespace {

static_assert(sizeof(shellik::Float3) == 3 * sizeof(float), "the streams are tightly packed float3");

// A mapped pointer seen as Float3s: GL mappings are at least 16-byte aligned,
// checked rather than assumed, since the upsampler stores floats through it.
std::span<shellik::Float3> as_float3(void* p, std::uint32_t count) {
  if (reinterpret_cast<std::uintptr_t>(p) % alignof(shellik::Float3) != 0)
    throw std::runtime_error("OGRE mapped a vertex buffer at a misaligned address");
  return {static_cast<shellik::Float3*>(p), count};
}

// Static UVs for the checker: a planar projection of the rest pose (side
// view), so that the pattern rides on the skin as it deforms.
std::vector<float> planar_uvs(const shellik::Asset& asset) {
  const auto rest = asset.render_rest();
  float lo[3] = {rest[0].x, rest[0].y, rest[0].z}, hi[3] = {lo[0], lo[1], lo[2]};
  for (const shellik::Float4& p : rest) {
    const float v[3] = {p.x, p.y, p.z};
    for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], v[c]), hi[c] = std::max(hi[c], v[c]);
  }
  const float extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-6f});
  std::vector<float> uv;
  uv.reserve(2 * rest.size());
  for (const shellik::Float4& p : rest) {
    uv.push_back((p.z - lo[2]) / extent + 0.5f * (p.x - lo[0]) / extent);
    uv.push_back((p.y - lo[1]) / extent);
  }
  return uv;
}

}  // namespace

void CharacterMesh::create(const std::string& name, const shellik::Asset& asset, const std::string& material) {
  count_ = asset.render_vertex_count();
  auto& buffers = Ogre::HardwareBufferManager::getSingleton();
  mesh_ = Ogre::MeshManager::getSingleton().createManual(name, Ogre::RGN_DEFAULT);

  auto* vertices = new Ogre::VertexData();  // the mesh owns it
  mesh_->sharedVertexData = vertices;
  vertices->vertexCount = count_;
  Ogre::VertexDeclaration* declaration = vertices->vertexDeclaration;
  declaration->addElement(0, 0, Ogre::VET_FLOAT3, Ogre::VES_POSITION);
  declaration->addElement(1, 0, Ogre::VET_FLOAT3, Ogre::VES_NORMAL);
  declaration->addElement(2, 0, Ogre::VET_FLOAT2, Ogre::VES_TEXTURE_COORDINATES, 0);
  // No shadow buffers: the upsampler's stores are the upload, and it never
  // reads them back (its outputs are write-only).
  positions_ = buffers.createVertexBuffer(sizeof(shellik::Float3), count_,
                                          Ogre::HardwareBuffer::HBU_DYNAMIC_WRITE_ONLY_DISCARDABLE, false);
  normals_ = buffers.createVertexBuffer(sizeof(shellik::Float3), count_,
                                        Ogre::HardwareBuffer::HBU_DYNAMIC_WRITE_ONLY_DISCARDABLE, false);
  const std::vector<float> uv = planar_uvs(asset);
  Ogre::HardwareVertexBufferSharedPtr uvs =
      buffers.createVertexBuffer(2 * sizeof(float), count_, Ogre::HardwareBuffer::HBU_STATIC_WRITE_ONLY, false);
  uvs->writeData(0, uvs->getSizeInBytes(), uv.data(), true);
  vertices->vertexBufferBinding->setBinding(0, positions_);
  vertices->vertexBufferBinding->setBinding(1, normals_);
  vertices->vertexBufferBinding->setBinding(2, uvs);

  // The rest pose until the first frame: positions from the asset, normals
  // pointing up (the first frame overwrites both before anything is drawn).
  const auto rest = asset.render_rest();
  const Mapped m = lock();
  for (std::uint32_t v = 0; v < count_; ++v) {
    m.positions[v] = {rest[v].x, rest[v].y, rest[v].z};
    m.normals[v] = {0, 1, 0};
  }
  unlock();

  const auto triangles = asset.render_triangles();
  for (std::uint32_t part = 0; part < asset.render_part_count(); ++part) {
    const shellik::RenderPartView view = asset.render_part(part);
    const std::size_t index_count = 3 * std::size_t{view.triangle_count};
    Ogre::SubMesh* sub = mesh_->createSubMesh();
    sub->useSharedVertices = true;
    sub->indexData->indexCount = index_count;
    sub->indexData->indexBuffer =
        buffers.createIndexBuffer(Ogre::HardwareIndexBuffer::IT_32BIT, index_count,
                                  Ogre::HardwareBuffer::HBU_STATIC_WRITE_ONLY);
    // The asset's triangles index the whole render mesh, as the shared vertex data does.
    sub->indexData->indexBuffer->writeData(0, index_count * sizeof(std::uint32_t),
                                           triangles.data() + 3 * std::size_t{view.first_triangle}, true);
    sub->setMaterialName(material);
  }

  // The bounds must hold every pose the feet can pull the mesh into: the
  // rest box grown by one diagonal each way (culling only, never drawn).
  Ogre::AxisAlignedBox box;
  for (const shellik::Float4& p : rest) box.merge(Ogre::Vector3(p.x, p.y, p.z));
  const auto grow = static_cast<float>(asset.bbox_diagonal());
  box.setExtents(box.getMinimum() - Ogre::Vector3(grow), box.getMaximum() + Ogre::Vector3(grow));
  mesh_->_setBounds(box, false);
  mesh_->_setBoundingSphereRadius(box.getHalfSize().length());
  mesh_->load();
}

CharacterMesh::Mapped CharacterMesh::lock() {
  void* p = positions_->lock(Ogre::HardwareBuffer::HBL_DISCARD);
  void* n = normals_->lock(Ogre::HardwareBuffer::HBL_DISCARD);
  return {as_float3(p, count_), as_float3(n, count_)};
}

void CharacterMesh::unlock() {
  normals_->unlock();
  positions_->unlock();
}

void CharacterMesh::read_back(std::span<shellik::Float3> positions, std::span<shellik::Float3> normals) const {
  positions_->readData(0, positions_->getSizeInBytes(), positions.data());
  normals_->readData(0, normals_->getSizeInBytes(), normals.data());
}

}  // namespace shellik_ogre
