# Test programs and command-line front ends compile at -O1 (docs/testing.md, "Where a fresh
# build's time goes"). A test's own unit builds fixtures and asserts, a front end's `main` parses
# options (CLI11 2.1 defines its validators in every unit that includes it); the work both call,
# the simulation, the controller, CMA-ES and the DDS service, lives in the libraries, which keep
# the build type's optimisation (-O3 for Release). With GCC's defaults and -std=c++20 (no
# -ffast-math, no FMA contraction) the optimisation level does not change a double: results stay
# bit-identical. docs/testing.md has what it saves.
#
# The precompiled headers of these targets (ramone_pch_test, ramone_pch_cli) are built at the
# same level: a header precompiled at -O3 keeps -O3 for every function it holds.

option(RAMONE_FRONT_END_O1
       "Compile test programs and command-line front ends at -O1 (cmake/front_end_optimisation.cmake)"
       ON)

# Gives every target defined in DIR and below that links GoogleTest or CLI11 -O1 in optimised
# build types.
function(ramone_front_end_optimisation dir)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(target IN LISTS targets)
    get_target_property(type ${target} TYPE)
    if(NOT type MATCHES "^(EXECUTABLE|STATIC_LIBRARY|OBJECT_LIBRARY)$")
      continue()
    endif()
    get_target_property(links ${target} LINK_LIBRARIES)
    if("GTest::gtest_main" IN_LIST links OR "GTest::gtest" IN_LIST links OR
       "CLI11::CLI11" IN_LIST links)
      target_compile_options(${target} PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O1>)
    endif()
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub IN LISTS subdirs)
    ramone_front_end_optimisation(${sub})
  endforeach()
endfunction()
