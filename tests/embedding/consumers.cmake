# Engine embedding, end to end (issue 13): run by CTest as
#   cmake -DMODE=installed|subdirectory|fetchcontent -DSOURCE_DIR=... -DWORK_DIR=... [-DASSETS=a.shk|b.shk] ... -P consumers.cmake
#
# installed:    a runtime-only shared build of shellik (its own build folder),
#               `cmake --install` to a fresh prefix, then: the installed files,
#               the SONAME, the exported dynamic symbols (shk_* and shellik::
#               only: no Eigen, no std), examples/ built against the prefix with
#               find_package(shellik CONFIG REQUIRED) and run (C++ and C11),
#               and the C consumer built from shellik.pc alone.
# subdirectory: examples/ with add_subdirectory(shellik) and the consumer's
#               own Eigen3::Eigen target: no cache writes, nothing but the
#               runtime built, and the same consumers run.
# fetchcontent: examples/ with FetchContent from this clone's HEAD and the
#               baker, baking an asset through shellik_bake_asset() (rebaked
#               on edits, not otherwise) that the consumers then load.
# All build at -O0 (compile time, not speed, is what matters here).
cmake_minimum_required(VERSION 3.25)

foreach(var MODE SOURCE_DIR WORK_DIR GENERATOR CXX_COMPILER C_COMPILER)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "consumers.cmake: -D${var}=... is missing")
  endif()
endforeach()
string(REPLACE "|" ";" ASSETS "${ASSETS}")
set(jobs 2)

include("${CMAKE_CURRENT_LIST_DIR}/../support/run_step.cmake")

# expect(<what> <condition>...): the condition as if() takes it.
function(expect what)
  if(NOT (${ARGN}))
    message(FATAL_ERROR "FAILED: ${what}")
  endif()
  message(STATUS "ok: ${what}")
endfunction()

# Runs the two consumers: without an asset (version checks), then on each asset.
function(run_consumers bin_dir)
  foreach(exe shellik_cpp_consumer shellik_c_consumer)
    run_step("${exe} (version)" "${bin_dir}/${exe}")
    foreach(asset IN LISTS ASSETS)
      get_filename_component(name "${asset}" NAME)
      run_step("${exe} ${name}" "${bin_dir}/${exe}" "${asset}")
      string(STRIP "${step_output}" shown)
      message(STATUS "  ${shown}")
    endforeach()
  endforeach()
endfunction()

set(tools -G "${GENERATOR}" "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}" "-DCMAKE_C_COMPILER=${C_COMPILER}")
set(runtime_only -DSHELLIK_BUILD_VULKAN=OFF -DSHELLIK_BUILD_BAKER=OFF -DSHELLIK_BUILD_CONTENT=OFF
    -DSHELLIK_BUILD_DEMO=OFF -DSHELLIK_BUILD_TESTS=OFF -DSHELLIK_BUILD_BENCHMARKS=OFF)

if(MODE STREQUAL "installed")
  set(build "${WORK_DIR}/shellik-build")
  set(prefix "${WORK_DIR}/prefix")
  file(REMOVE_RECURSE "${prefix}" "${WORK_DIR}/consumer-build")
  run_step("configure a shared runtime-only shellik" "${CMAKE_COMMAND}" -S "${SOURCE_DIR}" -B "${build}" ${tools}
           -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS=-O0 -DBUILD_SHARED_LIBS=ON -DSHELLIK_WARNINGS_AS_ERRORS=ON
           ${runtime_only} "-DCMAKE_INSTALL_PREFIX=${prefix}" -DCMAKE_INSTALL_LIBDIR=lib)
  run_step("build it" "${CMAKE_COMMAND}" --build "${build}" --parallel ${jobs})
  run_step("install it" "${CMAKE_COMMAND}" --install "${build}")

  foreach(file include/shellik/shellik_c.h include/shellik/export.h include/shellik/version.h
          include/shellik/instance.h include/shellik/frame_job.h lib/libshellik.so.0.1.0 lib/libshellik.so.0.1
          lib/libshellik.so lib/cmake/shellik/shellikConfig.cmake lib/cmake/shellik/shellikConfigVersion.cmake
          lib/cmake/shellik/shellikTargets.cmake lib/pkgconfig/shellik.pc share/doc/shellik/LICENSE
          share/doc/shellik/THIRD_PARTY_LICENSES.md)
    expect("installed ${file}" EXISTS "${prefix}/${file}")
  endforeach()
  foreach(file include/shellik/block_cholesky.h include/shellik/normal_equations.h bin)
    expect("not installed: ${file}" NOT EXISTS "${prefix}/${file}")
  endforeach()
  file(READ "${prefix}/include/shellik/version.h" version_h)
  expect("version.h carries project(VERSION)" version_h MATCHES "SHELLIK_VERSION_MINOR 1")

  # The SONAME names major.minor while the major version is 0 (docs/DECISIONS.md).
  find_program(OBJDUMP NAMES objdump REQUIRED)
  run_step("objdump -p libshellik.so" "${OBJDUMP}" -p "${prefix}/lib/libshellik.so")
  expect("SONAME libshellik.so.0.1" step_output MATCHES "SONAME +libshellik\\.so\\.0\\.1\n")

  # Exported dynamic symbols: the C API and the shellik:: C++ API, nothing else.
  find_program(NM NAMES nm REQUIRED)
  run_step("nm -D libshellik.so" "${NM}" -D --defined-only -C "${prefix}/lib/libshellik.so")
  string(REPLACE "\n" ";" lines "${step_output}")
  set(c_count 0)
  set(cxx_count 0)
  set(bad "")
  foreach(line IN LISTS lines)
    if(NOT line MATCHES "^[0-9a-fA-F]+ [A-Za-z] (.*)$")
      continue()
    endif()
    set(name "${CMAKE_MATCH_1}")
    if(name MATCHES "^shk_[a-z_0-9]+$")
      math(EXPR c_count "${c_count} + 1")
    elseif(name MATCHES "^shellik::" AND NOT name MATCHES "^shellik::(detail|internal)::")
      math(EXPR cxx_count "${cxx_count} + 1")
    else()
      list(APPEND bad "${name}")
    endif()
  endforeach()
  list(LENGTH bad bad_count)
  if(bad_count GREATER 0)
    list(JOIN bad "\n  " bad_text)
    message("exported symbols that are neither shk_* nor shellik:: API:\n  ${bad_text}")
  endif()
  expect("exported symbols: ${c_count} shk_*, ${cxx_count} shellik::, ${bad_count} others" bad_count EQUAL 0)
  # Every function shellik_c.h declares, and only those.
  file(STRINGS "${prefix}/include/shellik/shellik_c.h" declarations REGEX "^SHELLIK_API ")
  set(declared 0)
  foreach(declaration IN LISTS declarations)
    if(declaration MATCHES " (shk_[a-z_0-9]+)\\(")
      math(EXPR declared "${declared} + 1")
      expect("exported: ${CMAKE_MATCH_1}" step_output MATCHES " ${CMAKE_MATCH_1}\n")
    endif()
  endforeach()
  expect("the whole C API is exported (${c_count} shk_* functions, ${declared} declared)" c_count EQUAL ${declared})
  expect("the C++ API is exported (shellik::Instance::create)" step_output MATCHES shellik::Instance::create)
  expect("internals stay hidden (no BlockCholesky, no pimpl Impl members)"
         NOT step_output MATCHES "BlockCholesky|::Impl::")

  set(consumer "${WORK_DIR}/consumer-build")
  run_step("configure examples/ with find_package(shellik CONFIG REQUIRED)" "${CMAKE_COMMAND}"
           -S "${SOURCE_DIR}/examples" -B "${consumer}" ${tools} -DCMAKE_BUILD_TYPE=None
           "-DCMAKE_PREFIX_PATH=${prefix}" "-DCMAKE_C_FLAGS=-Wall -Wextra -Wpedantic -Werror"
           "-DCMAKE_CXX_FLAGS=-Wall -Wextra -Werror")
  run_step("build the consumers" "${CMAKE_COMMAND}" --build "${consumer}" --parallel ${jobs})
  run_consumers("${consumer}")

  find_program(PKG_CONFIG NAMES pkg-config pkgconf)
  if(PKG_CONFIG)
    set(ENV{PKG_CONFIG_PATH} "${prefix}/lib/pkgconfig")
    run_step("pkg-config --cflags --libs shellik" "${PKG_CONFIG}" --cflags --libs shellik)
    string(STRIP "${step_output}" flags)
    separate_arguments(flags UNIX_COMMAND "${flags}")
    run_step("cc -std=c11 c_consumer.c $(pkg-config shellik)" "${C_COMPILER}" -std=c11 -Wall -Wextra -Werror
             "${SOURCE_DIR}/examples/c_consumer.c" -o "${consumer}/c_consumer_pkgconfig" ${flags}
             "-Wl,-rpath,${prefix}/lib" -lm)
    run_step("c_consumer_pkgconfig (version)" "${consumer}/c_consumer_pkgconfig")
  else()
    message(STATUS "pkg-config not found: the shellik.pc check is not run")
  endif()

elseif(MODE STREQUAL "subdirectory")
  set(consumer "${WORK_DIR}/subdirectory-build")
  if(NOT EIGEN_INCLUDE_DIR)
    message(FATAL_ERROR "consumers.cmake: -DEIGEN_INCLUDE_DIR=... is missing")
  endif()
  file(REMOVE_RECURSE "${consumer}")
  # No CMAKE_BUILD_TYPE: the consumer's choice (none) must survive shellik.
  run_step("configure examples/ with add_subdirectory(shellik) and its own Eigen3::Eigen" "${CMAKE_COMMAND}"
           -S "${SOURCE_DIR}/examples" -B "${consumer}" ${tools} "-DSHELLIK_SOURCE_DIR=${SOURCE_DIR}"
           "-DSHELLIK_CONSUMER_OWN_EIGEN=${EIGEN_INCLUDE_DIR}" -DCMAKE_CXX_FLAGS=-O0 -DSHELLIK_WARNINGS_AS_ERRORS=ON)
  file(READ "${consumer}/CMakeCache.txt" cache)
  expect("the consumer's CMAKE_BUILD_TYPE stays empty" cache MATCHES "\nCMAKE_BUILD_TYPE:STRING=\n")
  foreach(entry Eigen3_DIR Vulkan_INCLUDE_DIR GTest_DIR TinyGLTF_DIR benchmark_DIR glfw3_DIR CLI11_DIR
          SHELLIK_INSTALL_CMAKEDIR SHELLIK_TEST_DATA_DIR SHELLIK_SHARED_DATA_DIR)
    expect("no ${entry} in the consumer's cache" NOT cache MATCHES "\n${entry}:")
  endforeach()
  foreach(option VULKAN BAKER CONTENT DEMO TESTS BENCHMARKS INSTALL)
    expect("SHELLIK_*${option} defaults to OFF in a subproject"
           cache MATCHES "\nSHELLIK_(BUILD_)?${option}:BOOL=OFF\n")
  endforeach()
  run_step("build the consumers" "${CMAKE_COMMAND}" --build "${consumer}" --parallel ${jobs})
  file(GLOB_RECURSE built LIST_DIRECTORIES false RELATIVE "${consumer}" "${consumer}/*.a" "${consumer}/*.so*")
  expect("only the runtime was built (${built})" built STREQUAL shellik/runtime/libshellik.a)
  run_consumers("${consumer}")
elseif(MODE STREQUAL "fetchcontent")
  # FetchContent from this clone at its HEAD commit (what CI's clean clone
  # is; a working tree's uncommitted edits are not in it), with the baker,
  # and an asset baked by the consumer's build through shellik_bake_asset().
  foreach(var BAKE_INPUT BAKE_DESCRIPTION)
    if(NOT EXISTS "${${var}}")
      message(FATAL_ERROR "consumers.cmake: -D${var}=... is missing or does not exist ('${${var}}')")
    endif()
  endforeach()
  find_program(GIT NAMES git REQUIRED)
  # A clone owned by another user (CI runs as root) must still be readable.
  set(ENV{GIT_CONFIG_COUNT} 1)
  set(ENV{GIT_CONFIG_KEY_0} safe.directory)
  set(ENV{GIT_CONFIG_VALUE_0} *)
  run_step("git rev-parse HEAD" "${GIT}" -C "${SOURCE_DIR}" rev-parse HEAD)
  string(STRIP "${step_output}" head)
  run_step("git status" "${GIT}" -C "${SOURCE_DIR}" status --porcelain --untracked-files=no)
  if(NOT step_output STREQUAL "")
    message(STATUS "note: the working tree has uncommitted edits; FetchContent takes the commit ${head}")
  endif()
  set(consumer "${WORK_DIR}/fetchcontent-build")
  set(inputs "${WORK_DIR}/fetchcontent-inputs")
  file(REMOVE_RECURSE "${consumer}" "${inputs}")
  file(MAKE_DIRECTORY "${inputs}")
  file(COPY_FILE "${BAKE_INPUT}" "${inputs}/mesh.glb")
  file(COPY_FILE "${BAKE_DESCRIPTION}" "${inputs}/mesh.bake.json")
  run_step("configure examples/ with FetchContent(shellik ${head}) and the baker" "${CMAKE_COMMAND}"
           -S "${SOURCE_DIR}/examples" -B "${consumer}" ${tools} "-DSHELLIK_FETCH_REPOSITORY=${SOURCE_DIR}"
           "-DSHELLIK_FETCH_TAG=${head}" -DCMAKE_CXX_FLAGS=-O0 -DSHELLIK_WARNINGS_AS_ERRORS=ON
           "-DSHELLIK_CONSUMER_BAKE_INPUT=${inputs}/mesh.glb"
           "-DSHELLIK_CONSUMER_BAKE_DESCRIPTION=${inputs}/mesh.bake.json")
  run_step("build the consumers, the baker and consumer_asset.shk" "${CMAKE_COMMAND}" --build "${consumer}"
           --parallel ${jobs})
  expect("shellik_bake_asset baked consumer_asset.shk" step_output MATCHES "Baking consumer_asset.shk")
  expect("consumer_asset.shk exists" EXISTS "${consumer}/consumer_asset.shk")
  run_step("build again, nothing touched" "${CMAKE_COMMAND}" --build "${consumer}" --parallel ${jobs})
  expect("an untouched asset is not rebaked" NOT step_output MATCHES "Baking consumer_asset.shk")
  file(TOUCH "${inputs}/mesh.bake.json")
  run_step("build after touching the description" "${CMAKE_COMMAND}" --build "${consumer}" --parallel ${jobs})
  expect("an edited description rebakes the asset" step_output MATCHES "Baking consumer_asset.shk")
  file(TOUCH "${inputs}/mesh.glb")
  run_step("build after touching the mesh" "${CMAKE_COMMAND}" --build "${consumer}" --parallel ${jobs})
  expect("an edited mesh rebakes the asset" step_output MATCHES "Baking consumer_asset.shk")
  list(APPEND ASSETS "${consumer}/consumer_asset.shk")
  run_consumers("${consumer}")
else()
  message(FATAL_ERROR "consumers.cmake: MODE must be installed, subdirectory or fetchcontent, not '${MODE}'")
endif()
