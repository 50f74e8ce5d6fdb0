# The OGRE 1.12 sample, end to end (issue 23): run by CTest as
#   cmake -DSOURCE_DIR=... -DWORK_DIR=... -DCONTENT_DIR=... -DGENERATOR=... -DCXX_COMPILER=...
#         -DC_COMPILER=... -DOGRE_DIR=... -P ogre_sample.cmake
#
# A runtime-only shared build of shellik in its own folder, `cmake --install`
# to a fresh prefix, examples/ogre built against that prefix alone
# (find_package(shellik CONFIG REQUIRED), with -Wall -Wextra -Werror), then
# 60 frames of the creature and five more of its herd under xvfb-run with
# --check: every frame the GL buffers bit-equal to Instance::upsample, every
# PNG not blank. Prints "SKIPPED: ..." (the test's skip pattern) without
# OGRE or xvfb-run. The runtime builds at -O0 (compile time matters here);
# the sample at its default, Release.
cmake_minimum_required(VERSION 3.25)

foreach(var SOURCE_DIR WORK_DIR CONTENT_DIR GENERATOR CXX_COMPILER C_COMPILER)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "ogre_sample.cmake: -D${var}=... is missing")
  endif()
endforeach()
if(NOT OGRE_DIR OR NOT EXISTS "${OGRE_DIR}/OGREConfig.cmake")
  message("SKIPPED: OGRE 1.12 was not found when the tree was configured (Debian: apt-get install libogre-1.12-dev)")
  return()
endif()
find_program(XVFB_RUN NAMES xvfb-run)
if(NOT XVFB_RUN)
  message("SKIPPED: xvfb-run not found (Debian: apt-get install xvfb xauth)")
  return()
endif()
foreach(file creature.shk creature.track.json)
  if(NOT EXISTS "${CONTENT_DIR}/${file}")
    message(FATAL_ERROR "ogre_sample.cmake: ${CONTENT_DIR}/${file} is missing (the shellik_content_assets target bakes it)")
  endif()
endforeach()
set(jobs 2)

include("${CMAKE_CURRENT_LIST_DIR}/../support/run_step.cmake")

set(build "${WORK_DIR}/shellik-build")
set(prefix "${WORK_DIR}/prefix")
set(sample "${WORK_DIR}/sample-build")
set(frames "${WORK_DIR}/frames")
file(REMOVE_RECURSE "${prefix}" "${sample}" "${frames}")

set(tools -G "${GENERATOR}" "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}" "-DCMAKE_C_COMPILER=${C_COMPILER}")
run_step("configure a shared runtime-only shellik" "${CMAKE_COMMAND}" -S "${SOURCE_DIR}" -B "${build}" ${tools}
         -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS=-O0 -DBUILD_SHARED_LIBS=ON -DSHELLIK_BUILD_VULKAN=OFF
         -DSHELLIK_BUILD_BAKER=OFF -DSHELLIK_BUILD_CONTENT=OFF -DSHELLIK_BUILD_DEMO=OFF -DSHELLIK_BUILD_TESTS=OFF
         -DSHELLIK_BUILD_BENCHMARKS=OFF "-DCMAKE_INSTALL_PREFIX=${prefix}" -DCMAKE_INSTALL_LIBDIR=lib)
run_step("build it" "${CMAKE_COMMAND}" --build "${build}" --parallel ${jobs})
run_step("install it" "${CMAKE_COMMAND}" --install "${build}")

# Only the prefix and OGRE: no path into this source tree or its build.
run_step("configure examples/ogre with find_package(shellik CONFIG REQUIRED) and find_package(OGRE)"
         "${CMAKE_COMMAND}" -S "${SOURCE_DIR}/examples/ogre" -B "${sample}" ${tools} "-DCMAKE_PREFIX_PATH=${prefix}"
         "-DOGRE_DIR=${OGRE_DIR}" "-DCMAKE_CXX_FLAGS=-Werror")
run_step("build the sample" "${CMAKE_COMMAND}" --build "${sample}" --parallel ${jobs})

run_step("shellik_ogre_sample --herd 6 --frames 60 --check under xvfb-run" "${XVFB_RUN}" -a
         "${sample}/shellik_ogre_sample" --asset "${CONTENT_DIR}/creature.shk"
         --track "${CONTENT_DIR}/creature.track.json" --herd 6 --frames 60 --out "${frames}" --check)
message(STATUS "${step_output}")
if(NOT step_output MATCHES "check passed: 60 frames")
  message(FATAL_ERROR "FAILED: the sample did not report a passed check of 60 frames")
endif()
file(GLOB pngs "${frames}/frame_*.png")
list(LENGTH pngs png_count)
if(NOT png_count EQUAL 60)
  message(FATAL_ERROR "FAILED: ${png_count} PNG frames in ${frames}, expected 60")
endif()
message(STATUS "ok: 60 PNG frames in ${frames}")

# Bad input is refused with a message and exit 2, before OGRE starts.
execute_process(COMMAND "${sample}/shellik_ogre_sample" --asset "${WORK_DIR}/no-such.shk"
                --track "${CONTENT_DIR}/creature.track.json" RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "cannot open the asset")
  message(FATAL_ERROR "FAILED: a missing asset gave exit ${rc}: ${err}")
endif()
file(WRITE "${WORK_DIR}/bad.track.json" "{\"handles\": {\"foot_fl\": [{\"t\": 0}]}}")
execute_process(COMMAND "${sample}/shellik_ogre_sample" --asset "${CONTENT_DIR}/creature.shk"
                --track "${WORK_DIR}/bad.track.json" RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "key 0")
  message(FATAL_ERROR "FAILED: a bad track gave exit ${rc}: ${err}")
endif()
message(STATUS "ok: a missing asset and a bad track are refused with exit 2")
