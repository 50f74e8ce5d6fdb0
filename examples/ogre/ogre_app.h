// The OGRE side of the sample, set up in code the way a headless engine tool
// would: no plugins.cfg, no config dialog, no resource files. GL3Plus (core
// profile: no fixed function, so the materials carry their own small GLSL
// programs), a hidden window for the GL context, and a render texture the
// frames are drawn into and saved from as PNG.
#pragma once

#include <memory>
#include <string>

#include <OGRE/Ogre.h>

namespace shellik_ogre {

class OgreApp {
 public:
  ~OgreApp();
  // Loads the plugins, starts GL3Plus, makes the window, the render texture
  // (width x height), the scene manager and the camera. `log_file`: OGRE's
  // log ("" for none). Returns "" or the error.
  std::string start(int width, int height, const std::string& log_file);

  Ogre::Root& root() { return *root_; }
  Ogre::SceneManager& scene() { return *scene_; }
  Ogre::RenderTarget& target() { return *target_; }
  Ogre::Camera& camera() { return *camera_; }
  Ogre::SceneNode& camera_node() { return *camera_node_; }
  static const Ogre::ColourValue kBackground;

  // A lit material of one colour (two-sided Lambert and a faint checker on
  // the UVs, so that the deformation shows), made from the GLSL pair below.
  Ogre::MaterialPtr make_material(const std::string& name, const Ogre::ColourValue& albedo);
  // A ground plane at y = 0, `size` wide, centred on the origin.
  void add_ground(float size);

 private:
  std::unique_ptr<Ogre::LogManager> log_;
  std::unique_ptr<Ogre::Root> root_;
  Ogre::RenderWindow* window_ = nullptr;
  Ogre::TexturePtr texture_;
  Ogre::RenderTarget* target_ = nullptr;
  Ogre::SceneManager* scene_ = nullptr;
  Ogre::Camera* camera_ = nullptr;
  Ogre::SceneNode* camera_node_ = nullptr;
};

}  // namespace shellik_ogre
