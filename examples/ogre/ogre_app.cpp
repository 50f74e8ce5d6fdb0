#include "ogre_app.h"

namespace shellik_ogre {
namespace {

const char* const kGroup = Ogre::RGN_DEFAULT;

// GLSL 1.50 (OpenGL 3.2 core, what GL3Plus asks Mesa for). OGRE binds the
// vertex streams by these attribute names: vertex, normal, uv0.
const char* const kVertexShader = R"(#version 150
in vec4 vertex;
in vec3 normal;
in vec2 uv0;
uniform mat4 world_view_proj;
uniform mat4 world;
out vec3 world_normal;
out vec3 world_position;
out vec2 uv;
void main() {
  gl_Position = world_view_proj * vertex;
  world_position = (world * vertex).xyz;
  world_normal = mat3(world) * normal;  // the node is a rotation and a translation
  uv = uv0;
}
)";

const char* const kFragmentShader = R"(#version 150
in vec3 world_normal;
in vec3 world_position;
in vec2 uv;
uniform vec3 albedo;
uniform vec3 to_light;
uniform vec3 camera_position;
out vec4 colour;
void main() {
  // Two-sided, no winding assumed: the normal turned towards the camera
  // (not gl_FrontFacing, which OGRE's flipped render textures invert).
  vec3 n = normalize(world_normal);
  if (dot(n, camera_position - world_position) < 0.0) n = -n;
  float lambert = max(dot(n, to_light), 0.0);
  float sky = 0.5 + 0.5 * n.y;
  vec2 cell = floor(uv * 12.0);
  float checker = mod(cell.x + cell.y, 2.0) < 1.0 ? 1.0 : 0.82;
  colour = vec4(albedo * checker * (0.22 * sky + 0.78 * lambert), 1.0);
}
)";

Ogre::HighLevelGpuProgramPtr program(const std::string& name, Ogre::GpuProgramType type, const char* source) {
  auto& manager = Ogre::HighLevelGpuProgramManager::getSingleton();
  if (Ogre::HighLevelGpuProgramPtr p = manager.getByName(name, kGroup)) return p;
  Ogre::HighLevelGpuProgramPtr p = manager.createProgram(name, kGroup, "glsl", type);
  p->setSource(source);
  p->load();  // compiles now, so that a broken shader fails here and names itself
  return p;
}

}  // namespace

const Ogre::ColourValue OgreApp::kBackground(0.62f, 0.72f, 0.85f);

OgreApp::~OgreApp() {
  texture_.reset();
  root_.reset();  // before the log manager it writes to
}

std::string OgreApp::start(int width, int height, const std::string& log_file) {
  // Our own log first, so that Root does not open Ogre.log in the working
  // directory nor echo everything to stdout.
  log_ = std::make_unique<Ogre::LogManager>();
  log_->createLog(log_file.empty() ? "ogre.log" : log_file, true, false, log_file.empty());
  root_ = std::make_unique<Ogre::Root>("", "", "");
  try {
    const std::string dir = SHELLIK_OGRE_PLUGIN_DIR;
    root_->loadPlugin(dir + "/RenderSystem_GL3Plus");
    root_->loadPlugin(dir + "/Codec_STBI");  // PNG out and back in
  } catch (const Ogre::Exception& e) {
    // GL3Plus opens the X display as it loads: without one it fails here.
    return std::string("cannot load OGRE's GL3Plus render system or STBI codec from ") + SHELLIK_OGRE_PLUGIN_DIR +
           " (is there an X display? run under xvfb-run -a): " + e.getDescription();
  }
  Ogre::RenderSystem* gl = root_->getRenderSystemByName("OpenGL 3+ Rendering Subsystem");
  if (!gl) return "OGRE has no \"OpenGL 3+ Rendering Subsystem\" after loading RenderSystem_GL3Plus";
  root_->setRenderSystem(gl);
  try {
    root_->initialise(false);
    // The window only carries the GL context (GLX: under xvfb-run without a
    // display); the frames go to the render texture.
    Ogre::NameValuePairList params;
    params["hidden"] = "true";
    params["vsync"] = "false";
    window_ = root_->createRenderWindow("shellik_ogre_sample", 64, 64, false, &params);
    window_->setAutoUpdated(false);
    texture_ = Ogre::TextureManager::getSingleton().createManual(
        "shellik_frame", kGroup, Ogre::TEX_TYPE_2D, static_cast<Ogre::uint>(width),
        static_cast<Ogre::uint>(height), 0, Ogre::PF_BYTE_RGBA, Ogre::TU_RENDERTARGET);
    target_ = texture_->getBuffer()->getRenderTarget();
  } catch (const Ogre::Exception& e) {
    return std::string("cannot start GL3Plus (is there an X display? run under xvfb-run -a): ") +
           e.getDescription();
  }
  scene_ = root_->createSceneManager();
  scene_->setAmbientLight(Ogre::ColourValue(0.3f, 0.3f, 0.3f));
  camera_ = scene_->createCamera("camera");
  camera_->setNearClipDistance(0.05f);
  camera_->setFarClipDistance(200.0f);
  camera_->setAutoAspectRatio(true);
  camera_->setFOVy(Ogre::Degree(40));
  camera_node_ = scene_->getRootSceneNode()->createChildSceneNode();
  camera_node_->attachObject(camera_);
  Ogre::Viewport* viewport = target_->addViewport(camera_);
  viewport->setBackgroundColour(kBackground);
  viewport->setOverlaysEnabled(false);
  return "";
}

Ogre::MaterialPtr OgreApp::make_material(const std::string& name, const Ogre::ColourValue& albedo) {
  Ogre::HighLevelGpuProgramPtr vs = program("shellik_lit_vs", Ogre::GPT_VERTEX_PROGRAM, kVertexShader);
  Ogre::HighLevelGpuProgramPtr fs = program("shellik_lit_fs", Ogre::GPT_FRAGMENT_PROGRAM, kFragmentShader);
  Ogre::MaterialPtr material = Ogre::MaterialManager::getSingleton().create(name, kGroup);
  Ogre::Pass* pass = material->getTechnique(0)->getPass(0);
  pass->setVertexProgram(vs->getName());
  pass->setFragmentProgram(fs->getName());
  pass->setCullingMode(Ogre::CULL_NONE);
  const Ogre::GpuProgramParametersSharedPtr v = pass->getVertexProgramParameters();
  v->setNamedAutoConstant("world_view_proj", Ogre::GpuProgramParameters::ACT_WORLDVIEWPROJ_MATRIX);
  v->setNamedAutoConstant("world", Ogre::GpuProgramParameters::ACT_WORLD_MATRIX);
  const Ogre::GpuProgramParametersSharedPtr f = pass->getFragmentProgramParameters();
  f->setNamedAutoConstant("camera_position", Ogre::GpuProgramParameters::ACT_CAMERA_POSITION);
  f->setNamedConstant("albedo", Ogre::Vector3(albedo.r, albedo.g, albedo.b));
  f->setNamedConstant("to_light", Ogre::Vector3(0.45f, 0.8f, 0.4f).normalisedCopy());
  material->load();
  return material;
}

void OgreApp::add_ground(float size) {
  const Ogre::Plane plane(Ogre::Vector3::UNIT_Y, 0.0f);
  Ogre::MeshManager::getSingleton().createPlane("ground", kGroup, plane, size, size, 1, 1, true, 1, 1.0f, 1.0f,
                                                Ogre::Vector3::UNIT_Z);
  Ogre::Entity* ground = scene_->createEntity("ground");
  ground->setMaterial(make_material("ground", Ogre::ColourValue(0.55f, 0.6f, 0.45f)));
  scene_->getRootSceneNode()->attachObject(ground);
}

}  // namespace shellik_ogre
