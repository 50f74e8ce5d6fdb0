# Turns a SPIR-V binary into a C++ header holding it as an array of 32-bit
# words (SPIR-V is a little-endian word stream). Run as a script:
#   cmake -DINPUT=x.spv -DOUTPUT=x.spv.h -DNAME=kXSpirv -P embed_spirv.cmake
# The header declares `inline constexpr std::uint32_t NAME[]` in
# namespace shellik::gpu::spirv.
foreach(var INPUT OUTPUT NAME)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "embed_spirv.cmake: ${var} is not set")
  endif()
endforeach()

file(READ "${INPUT}" hex HEX)
string(LENGTH "${hex}" hex_length)
math(EXPR remainder "${hex_length} % 8")
if(hex_length EQUAL 0 OR NOT remainder EQUAL 0)
  message(FATAL_ERROR "embed_spirv.cmake: ${INPUT} is not a whole number of 32-bit words")
endif()

# Each 8-digit group is one word's bytes in file order (b0 b1 b2 b3); the word
# is b3 b2 b1 b0.
string(REGEX MATCHALL "........" groups "${hex}")
set(body "")
set(column 0)
foreach(g IN LISTS groups)
  string(SUBSTRING "${g}" 0 2 b0)
  string(SUBSTRING "${g}" 2 2 b1)
  string(SUBSTRING "${g}" 4 2 b2)
  string(SUBSTRING "${g}" 6 2 b3)
  string(APPEND body "0x${b3}${b2}${b1}${b0}u,")
  math(EXPR column "${column} + 1")
  if(column EQUAL 8)
    string(APPEND body "\n")
    set(column 0)
  else()
    string(APPEND body " ")
  endif()
endforeach()

get_filename_component(source_name "${INPUT}" NAME)
set(text "// Generated from ${source_name} by shaders/embed_spirv.cmake; do not edit.
#pragma once

#include <cstdint>

namespace shellik::gpu::spirv {

inline constexpr std::uint32_t ${NAME}[] = {
${body}};

}  // namespace shellik::gpu::spirv
")
# Rewrite only on change, so dependants rebuild only when the shader changed.
set(old "")
if(EXISTS "${OUTPUT}")
  file(READ "${OUTPUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUTPUT}" "${text}")
endif()
