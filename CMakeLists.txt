# Plume — painterly stroke transfer for participating media.
# Targets: plume_core (core/, no GLFW/ImGui), plume_headless (OSMesa context seam),
# plume_ui (ui/), plume and plume-cli (app/), doctest executables (tests/), benchmarks (bench/).
cmake_minimum_required(VERSION 3.22)
project(Plume VERSION 0.1.0 LANGUAGES C CXX)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_BINARY_DIR)
  message(FATAL_ERROR "Plume refuses in-source builds. Use: cmake -S . -B build")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PLUME_BUILD_APP "Build the GUI app (needs GLFW and ImGui)" ON)
option(PLUME_BUILD_TESTS "Build the doctest executables" ON)
option(PLUME_BUILD_BENCH "Build the benchmarks" ON)
option(PLUME_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(PlumeDependencies)
include(PlumeEmbed)

add_library(plume_warnings INTERFACE)
# Designated initialisers leave the other members at their defaults on purpose.
target_compile_options(plume_warnings INTERFACE -Wall -Wextra -Wno-missing-field-initializers)
add_library(plume_sanitize INTERFACE)
if(PLUME_SANITIZE)
  target_compile_options(plume_sanitize INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(plume_sanitize INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(core)
if(PLUME_BUILD_APP AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/ui/CMakeLists.txt")
  add_subdirectory(ui)
else()
  set(PLUME_BUILD_APP OFF)
endif()
add_subdirectory(app)
if(PLUME_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PLUME_BUILD_BENCH)
  add_subdirectory(bench)
endif()
