cmake_minimum_required(VERSION 3.25)
project(ramone_tune VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(RAMONE_WERROR "Treat compiler warnings as errors (scripts/test turns this on)" OFF)

# Every dependency is a Debian package; nothing is vendored or downloaded.
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(CycloneDDS REQUIRED)
find_package(Protobuf REQUIRED)
find_package(ZLIB REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)

# Warnings for the project's own targets (generated code is compiled without them).
function(ramone_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
  if(RAMONE_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# Headers are included by their folder ("sim/model_params.h"), but each folder's headers are
# reachable only through an include root of its own (build/include/<folder>/<folder>, a link
# to the folder), which a target gets from the libraries it links. So the build refuses an
# include across the layering: coordinator -> worker -> control -> sim, proto under all of
# them; "control/episode.h" compiles only in a target that links a control library.
function(ramone_layer target folder)
  set(root ${PROJECT_BINARY_DIR}/include/${folder})
  if(NOT EXISTS ${root}/${folder})
    file(MAKE_DIRECTORY ${root})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${folder} ${root}/${folder} SYMBOLIC)
  endif()
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    target_include_directories(${target} INTERFACE ${root})
  else()
    target_include_directories(${target} PUBLIC ${root})
  endif()
endfunction()

include(cmake/precompiled_headers.cmake)
include(cmake/front_end_optimisation.cmake)

enable_testing()
include(GoogleTest)

add_subdirectory(proto)
add_subdirectory(sim)
add_subdirectory(control)
add_subdirectory(worker)
add_subdirectory(coordinator)
add_subdirectory(tests)

if(RAMONE_PCH)
  ramone_use_pch(${PROJECT_SOURCE_DIR})
endif()
if(RAMONE_FRONT_END_O1)
  ramone_front_end_optimisation(${PROJECT_SOURCE_DIR})
endif()
