# cmake -DFROM=dir -DTO=dir -P copy_small_files.cmake: copies FROM's .gltf and
# .glb files under 1 MB into TO (seeds from the shared data, when it is there).
if(NOT IS_DIRECTORY "${FROM}")
  return()
endif()
file(GLOB candidates "${FROM}/*.gltf" "${FROM}/*.glb")
foreach(f IN LISTS candidates)
  file(SIZE "${f}" size)
  if(size LESS 1000000)
    file(COPY "${f}" DESTINATION "${TO}" NO_SOURCE_PERMISSIONS)
  endif()
endforeach()
