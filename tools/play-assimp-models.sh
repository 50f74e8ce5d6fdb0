#!/usr/bin/env bash
# Issue 23: every animated character of Assimp's own test corpus (Debian's
# assimp-testmodels, /usr/share/assimp/models) bakes and plays headless in the
# demo's preview, or is refused with a reason that names what it lacks. One
# line per file; exit 1 if any file does otherwise. The sibling of
# tools/play-shared-data.sh (the glTF characters); CTest runs it
# (AssimpModels.BakeAndPlay).
# Usage: tools/play-assimp-models.sh BUILD_DIR [MODELS_DIR] (needs a Vulkan
# driver, e.g. VK_DRIVER_FILES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json)
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:?usage: $0 BUILD_DIR [MODELS_DIR]}
models=${2:-/usr/share/assimp/models}
bake="$build/baker/shellik-bake"
demo="$build/demo/shellik-demo"
if [ ! -d "$models" ]; then
  echo "SKIPPED: no $models (Debian's assimp-testmodels)"
  exit 0
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# shellcheck source=lib/play_one.sh
source "$root/tools/lib/play_one.sh"
failed=0
play() { play_one "$1" "$models/$1" "${@:2}" || failed=1; }
refused() { refused_as "$1" "$models/$1" "$2" "${@:3}" || failed=1; }

# Skinned characters: bones and clips, sampled at 8 times per clip.
play X/Testwuson.X --mirror z   # written right-handed, mirrored by Assimp's LH to RH step
play X/BCN_Epileptic.X          # 3 meshes, 54 bones
play X/anim_test.x              # 2 of its bones name no node: noted, held at bind
play FBX/animation_with_skeleton.fbx
play FBX/huesitos.fbx
play BVH/01_01.bvh              # motion capture: Assimp's bone boxes as the mesh
play BVH/01_03.bvh
play BVH/Boxing_Toes.bvh
play Collada/box_nested_animation.dae
# Keyframe characters: the first frame of each named animation.
play MD2/sydney.md2
play MD2/faerie.md2
# Node animations (rigid parts), which the same sampling covers.
play ASE/MotionCaptureROM.ase
play Collada/anims_with_full_rotations_between_keys.DAE
play 3DS/RotatingCube.3DS
# No motion to learn from: refused with the reason (a --pose of the same
# connectivity bakes them; tests/test_import_assimp.cpp).
refused SMD/WusonSMD.smd "a static mesh"        # a reference SMD: one frame
refused SMD/holy_grailref.smd "a static mesh"
refused B3D/WusonBlitz.b3d "a static mesh"
refused MS3D/Wuson.ms3d "a static mesh"
refused FBX/spider.fbx "a static mesh"
refused BLEND/HUMAN.blend "a static mesh"
refused MD5/SimpleCube.md5mesh "a static mesh"  # its .md5anim is not in the corpus
refused CSM/ThomasFechten.csm "holds no mesh"    # motion-capture markers: points, no surface
exit $failed
