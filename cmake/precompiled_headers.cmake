# Precompiled headers for the heavy third-party headers (docs/testing.md, "Where a fresh build's
# time goes"). Three headers are precompiled once each, in a target of their own:
#   ramone_pch_product  the standard library's common headers, the Protobuf runtime (what every
#                       generated .pb.h includes) and spdlog
#   ramone_pch_test     the product's and GoogleTest
#   ramone_pch_cli      the product's and CLI11
# and every C++ target of the project reuses one of them: a target that links GoogleTest the
# test header, one that links CLI11 the CLI header, every other the product header (a target
# compiled without the project's warnings, generated code, precompiles its own). Their
# compile definitions (spdlog's) are added to every user, since GCC refuses a precompiled header
# built with a macro that the unit does not define; CMake's -Winvalid-pch says when it refuses
# one, so under RAMONE_WERROR a header that stopped matching fails the build instead of silently
# costing the parse again. Eigen is left out: its few units gain less than a larger header costs
# the rest.
#
# With RAMONE_PCH=OFF every unit parses its headers itself (e.g. to check that each file
# includes what it uses). ccache caches units that use a precompiled header only with the
# sloppiness pch_defines,time_macros, which the launcher is then given.

option(RAMONE_PCH "Precompile the heavy third-party headers (cmake/precompiled_headers.cmake)" ON)

set(RAMONE_PCH_PRODUCT_HEADERS
  <algorithm> <array> <atomic> <chrono> <cmath> <cstdint> <cstdio> <filesystem> <fstream>
  <functional> <limits> <map> <memory> <mutex> <optional> <set> <span> <sstream> <stdexcept>
  <string> <string_view> <thread> <vector>
  <google/protobuf/io/coded_stream.h> <google/protobuf/arena.h> <google/protobuf/arenastring.h>
  <google/protobuf/generated_message_util.h> <google/protobuf/metadata_lite.h>
  <google/protobuf/generated_message_reflection.h> <google/protobuf/message.h>
  <google/protobuf/repeated_field.h> <google/protobuf/extension_set.h> <google/protobuf/map.h>
  <google/protobuf/map_entry.h> <google/protobuf/map_field_inl.h>
  <google/protobuf/generated_enum_reflection.h> <google/protobuf/unknown_field_set.h>
  <spdlog/spdlog.h>)

# One donor target per header: an object library of one empty unit that builds the .gch.
function(ramone_pch_donor name)
  set(source ${PROJECT_BINARY_DIR}/pch/${name}.cc)
  if(NOT EXISTS ${source})
    file(WRITE ${source} "")
  endif()
  add_library(${name} OBJECT ${source})
  target_link_libraries(${name} PRIVATE protobuf::libprotobuf spdlog::spdlog ${ARGN})
  target_precompile_headers(${name} PRIVATE ${RAMONE_PCH_PRODUCT_HEADERS})
  ramone_warnings(${name})
endfunction()

# Gives every C++ target defined in DIR and below the precompiled header that fits it.
function(ramone_use_pch dir)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(target IN LISTS targets)
    get_target_property(type ${target} TYPE)
    if(NOT type MATCHES "^(EXECUTABLE|STATIC_LIBRARY|OBJECT_LIBRARY)$" OR
       target MATCHES "^ramone_pch_")
      continue()
    endif()
    get_target_property(sources ${target} SOURCES)
    list(FILTER sources INCLUDE REGEX "\\.cc$")
    if(NOT sources)
      continue()
    endif()
    target_link_libraries(${target} PRIVATE spdlog::spdlog)
    # The warning flags change predefined macros (-Wpedantic: __cpp_runtime_arrays), so a target
    # compiled without the project's warnings (generated code) precompiles its own header.
    get_target_property(options ${target} COMPILE_OPTIONS)
    if(NOT "-Wpedantic" IN_LIST options)
      list(LENGTH sources n)
      if(n GREATER 1)
        target_precompile_headers(${target} PRIVATE ${RAMONE_PCH_PRODUCT_HEADERS})
      endif()
      continue()
    endif()
    get_target_property(links ${target} LINK_LIBRARIES)
    if("GTest::gtest_main" IN_LIST links OR "GTest::gtest" IN_LIST links)
      set(donor ramone_pch_test)
    elseif("CLI11::CLI11" IN_LIST links)
      set(donor ramone_pch_cli)
    else()
      set(donor ramone_pch_product)
    endif()
    target_precompile_headers(${target} REUSE_FROM ${donor})
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub IN LISTS subdirs)
    ramone_use_pch(${sub})
  endforeach()
endfunction()

if(RAMONE_PCH)
  if(CMAKE_CXX_COMPILER_LAUNCHER MATCHES "ccache$")
    set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env
        CCACHE_SLOPPINESS=pch_defines,time_macros ${CMAKE_CXX_COMPILER_LAUNCHER})
  endif()
  ramone_pch_donor(ramone_pch_product)
  ramone_pch_donor(ramone_pch_test GTest::gtest)
  target_precompile_headers(ramone_pch_test PRIVATE <gtest/gtest.h>)
  ramone_pch_donor(ramone_pch_cli CLI11::CLI11)
  target_precompile_headers(ramone_pch_cli PRIVATE <CLI/CLI.hpp>)
endif()
