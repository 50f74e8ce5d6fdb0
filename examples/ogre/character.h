// One character of the herd: its shellik::Instance (all of its per-character
// state), its OGRE mesh, entity and scene node, and where it walks. Every
// character plays the same Asset, which is read-only and shared.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <OGRE/Ogre.h>

#include "character_mesh.h"
#include "foot_track.h"
#include "shellik/frame_job.h"
#include "shellik/instance.h"

namespace shellik_ogre {

// A circle walked anticlockwise (seen from above) at the track's stance
// speed, so that planted feet stay put; each character has its own circle,
// start angle and phase of the foot track.
struct Path {
  Ogre::Vector3 centre = Ogre::Vector3::ZERO;
  double radius = 2, start_angle = 0, speed = 1;  // speed: model units per second
  double track_phase = 0;                         // seconds added to the track's clock
};

class Character {
 public:
  // Returns "" or the error (shellik's status message).
  std::string create(const std::string& name, const shellik::Asset& asset, std::uint32_t level,
                     const FootTrack& track, const Path& path, Ogre::SceneManager& scene,
                     const std::string& material);

  // The game side of a frame at `time` seconds: move the scene node along
  // the path, hand its transform to the instance, put the feet's targets in
  // world space and run the FrameJob (the solve, no upsampling yet).
  // Returns "" or the error.
  std::string solve(double time);
  // The fast CPU upsampler straight into the locked OGRE buffers.
  std::string upsample_into_mesh();

  shellik::Instance& instance() { return *instance_; }
  const CharacterMesh& mesh() const { return mesh_; }
  const shellik::SolveResult& result() const { return job_.result; }
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  std::unique_ptr<shellik::Instance> instance_;
  CharacterMesh mesh_;
  Ogre::SceneNode* node_ = nullptr;
  const FootTrack* track_ = nullptr;
  Path path_;
  std::vector<shellik::Vec3> feet_;              // the track's points, model space
  std::vector<shellik::HandleTarget> targets_;  // the same, world space
  shellik::FrameJob job_;
};

}  // namespace shellik_ogre
