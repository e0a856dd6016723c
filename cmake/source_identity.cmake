# Writes a header with the SHA-256 of the engine's source files (cpp/ and the build script), run at
# every build: results, H5MD files and checkpoints are keyed by it, so a rebuilt engine never
# silently reuses results of another one. The theory's C++ kernels (cpp/**/theory_*, export_theory.cpp)
# are not the engine: they are left out, so changing them keeps stored runs and checkpoints valid.
# The header is rewritten only when the identity changes.
# Inputs: SOURCE_DIR, OUTPUT.
file(GLOB_RECURSE _files RELATIVE "${SOURCE_DIR}"
     "${SOURCE_DIR}/cpp/*.hpp" "${SOURCE_DIR}/cpp/*.cpp" "${SOURCE_DIR}/cpp/*.h")
list(FILTER _files EXCLUDE REGEX "^cpp/tests/")  # the C++ tests are not the engine
list(FILTER _files EXCLUDE REGEX "^cpp/(include/vibrobed|src|bindings)/(export_)?theory[_.]")  # nor the theory's
list(APPEND _files CMakeLists.txt cmake/source_identity.cmake cmake/engine_identity.cmake)
list(SORT _files)
set(_all "")
foreach(_f IN LISTS _files)
  file(SHA256 "${SOURCE_DIR}/${_f}" _h)
  string(APPEND _all "${_f} ${_h}\n")
endforeach()
string(SHA256 _id "${_all}")
string(SUBSTRING "${_id}" 0 16 _short)
set(_text "#pragma once\n// Generated at build time by cmake/source_identity.cmake: do not edit.\n#define VIBROBED_SOURCE_IDENTITY \"${_short}\"\n")
if(EXISTS "${OUTPUT}")
  file(READ "${OUTPUT}" _old)
else()
  set(_old "")
endif()
if(NOT _old STREQUAL _text)
  file(WRITE "${OUTPUT}" "${_text}")
endif()
