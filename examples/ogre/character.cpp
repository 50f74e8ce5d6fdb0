#include "character.h"

#include <cmath>
#include <numbers>

namespace shellik_ogre {
namespace {

std::string error(const std::string& who, const char* what, const shellik::Status& s) {
  return who + ": " + what + ": " + s.message() + " (" + shellik::to_string(s.code()) + ")";
}

// The scene node's world transform as shellik takes it: a rotation and a
// translation (the node carries no scale, as Instance::set_root_transform asks).
Eigen::Isometry3d world_from_model(const Ogre::SceneNode& node) {
  const Ogre::Quaternion q = node._getDerivedOrientation();
  const Ogre::Vector3 t = node._getDerivedPosition();
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.linear() = Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized().toRotationMatrix();
  m.translation() = Eigen::Vector3d(t.x, t.y, t.z);
  return m;
}

}  // namespace

std::string Character::create(const std::string& name, const shellik::Asset& asset, std::uint32_t level,
                              const FootTrack& track, const Path& path, Ogre::SceneManager& scene,
                              const std::string& material) {
  name_ = name;
  track_ = &track;
  path_ = path;
  shellik::InstanceConfig config;
  config.level = level;
  if (shellik::Status s = shellik::Instance::create(asset, config, &instance_); !s.ok())
    return error(name, "Instance::create", s);
  mesh_.create(name, asset, material);
  Ogre::Entity* entity = scene.createEntity(name, mesh_.mesh());
  node_ = scene.getRootSceneNode()->createChildSceneNode(name);
  node_->attachObject(entity);
  targets_.resize(track.channels().size());
  for (std::size_t c = 0; c < targets_.size(); ++c) targets_[c].handle = track.channels()[c].handle;
  job_.instance = instance_.get();
  job_.targets = targets_;
  // positions and normals stay empty: the job solves, and the upsampling
  // happens once the OGRE buffers are locked (upsample_into_mesh).
  return "";
}

std::string Character::solve(double time) {
  // Where the game puts the character this frame: its scene node.
  const double angle = path_.start_angle + path_.speed * time / path_.radius;
  node_->setPosition(path_.centre + Ogre::Vector3(static_cast<float>(path_.radius * std::cos(angle)), 0.0f,
                                                  static_cast<float>(-path_.radius * std::sin(angle))));
  // The model walks along +z; heading angle + pi is the circle's tangent.
  const auto heading = static_cast<float>(angle + std::numbers::pi);
  node_->setOrientation(Ogre::Quaternion(Ogre::Radian(heading), Ogre::Vector3::UNIT_Y));
  const Eigen::Isometry3d world = world_from_model(*node_);
  if (shellik::Status s = instance_->set_root_transform(world); !s.ok())
    return error(name_, "set_root_transform", s);

  // The feet's targets in world space: the animator's in-place track carried
  // along with the character (a game might snap them to the ground here).
  track_->evaluate(time + path_.track_phase, &feet_);
  for (std::size_t c = 0; c < targets_.size(); ++c) targets_[c].point = world * feet_[c];
  if (shellik::Status s = job_.run(); !s.ok()) return error(name_, "FrameJob::run", s);
  return "";
}

std::string Character::upsample_into_mesh() {
  const CharacterMesh::Mapped mapped = mesh_.lock();
  const shellik::Status s = instance_->upsample(mapped.positions, mapped.normals);
  mesh_.unlock();  // even after a failure: the buffer must not stay mapped
  if (!s.ok()) return error(name_, "Instance::upsample", s);
  return "";
}

}  // namespace shellik_ogre
