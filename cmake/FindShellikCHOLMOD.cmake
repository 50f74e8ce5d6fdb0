# Finds CHOLMOD (SuiteSparse), for the optional supernodal linear solver
# (LinearSolver::kCholmod, SHELLIK_WITH_CHOLMOD). Debian: libsuitesparse-dev.
# SuiteSparse 5 ships no CMake package, so this looks for the header and the
# library itself. Defines ShellikCHOLMOD_FOUND and the imported target
# ShellikCHOLMOD::CHOLMOD (named so as not to clash with an engine's own
# FindCHOLMOD). CHOLMOD_ROOT may point at another installation.
find_path(SHELLIK_CHOLMOD_INCLUDE_DIR cholmod.h HINTS "$ENV{CHOLMOD_ROOT}" "${CHOLMOD_ROOT}"
          PATH_SUFFIXES suitesparse include include/suitesparse)
find_library(SHELLIK_CHOLMOD_LIBRARY NAMES cholmod HINTS "$ENV{CHOLMOD_ROOT}" "${CHOLMOD_ROOT}" PATH_SUFFIXES lib)
mark_as_advanced(SHELLIK_CHOLMOD_INCLUDE_DIR SHELLIK_CHOLMOD_LIBRARY)

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(ShellikCHOLMOD REQUIRED_VARS SHELLIK_CHOLMOD_LIBRARY SHELLIK_CHOLMOD_INCLUDE_DIR)

if(ShellikCHOLMOD_FOUND AND NOT TARGET ShellikCHOLMOD::CHOLMOD)
  add_library(ShellikCHOLMOD::CHOLMOD UNKNOWN IMPORTED)
  set_target_properties(ShellikCHOLMOD::CHOLMOD PROPERTIES
    IMPORTED_LOCATION "${SHELLIK_CHOLMOD_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${SHELLIK_CHOLMOD_INCLUDE_DIR}")
endif()
