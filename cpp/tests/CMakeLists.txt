# Standalone project: the engine sources (../src) and the C++ tests of this directory, built with
# AddressSanitizer and UndefinedBehaviorSanitizer. Driven by .ci/sanitizers:
#   cmake -S cpp/tests -B build-sanitizers && cmake --build build-sanitizers -j2 && ctest --test-dir build-sanitizers
cmake_minimum_required(VERSION 3.18)
project(vibrobed_sanitizer_tests LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
get_filename_component(VIBROBED_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

set(SANITIZE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all -O1 -g)

# The engine library exactly as the package builds it (same sources), but sanitized.
file(GLOB ENGINE_SOURCES CONFIGURE_DEPENDS "${VIBROBED_ROOT}/cpp/src/*.cpp")
add_library(vibrobed_core_san STATIC ${ENGINE_SOURCES})
target_include_directories(vibrobed_core_san PUBLIC "${VIBROBED_ROOT}/cpp/include")
target_compile_options(vibrobed_core_san PUBLIC ${SANITIZE} -Wall -Wextra)
target_link_options(vibrobed_core_san PUBLIC -fsanitize=address,undefined)

# The generated header vibrobed/source_identity.hpp, made as in the package build.
include("${VIBROBED_ROOT}/cmake/engine_identity.cmake")
vibrobed_engine_identity(vibrobed_core_san "${VIBROBED_ROOT}")

enable_testing()
# halt_on_error / abort: the first finding fails the test with its stack; leaks are findings too.
set(SAN_ENV
  "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
  "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
foreach(name test_box test_bed test_state test_floor test_queue test_queue_far_future test_drag test_grad_kernel)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE vibrobed_core_san)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "${SAN_ENV}" TIMEOUT 120)
endforeach()
