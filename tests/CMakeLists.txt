# One folder per top-level folder, plus integration/ and bench/. Every test is declared with
# ramone_test() below: it runs with the loopback Cyclone DDS config, its ctest name carries its
# folder (`ctest -R '^sim\.'` runs tests/sim), and a test that uses DDS gets a domain id of its
# own from tests/dds_domains.cmake.
set(RAMONE_TEST_DDS_URI "file://${PROJECT_SOURCE_DIR}/deploy/cyclonedds/loopback.xml")
set(RAMONE_TESTS_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# The DDS domain table: RAMONE_DDS_DOMAIN_<ctest name> for each entry, every id used once.
include(${CMAKE_CURRENT_SOURCE_DIR}/dds_domains.cmake)
list(LENGTH RAMONE_DDS_DOMAINS _n)
math(EXPR _last "${_n} - 1")
set(_ids)
foreach(_i RANGE 0 ${_last} 2)
  math(EXPR _j "${_i} + 1")
  list(GET RAMONE_DDS_DOMAINS ${_i} _name)
  list(GET RAMONE_DDS_DOMAINS ${_j} _id)
  if(DEFINED RAMONE_DDS_DOMAIN_${_name})
    message(FATAL_ERROR "tests/dds_domains.cmake: ${_name} is listed twice")
  endif()
  if(_id IN_LIST _ids)
    message(FATAL_ERROR "tests/dds_domains.cmake: domain ${_id} of ${_name} is already taken")
  endif()
  if(_id LESS 0 OR _id GREATER 232)
    message(FATAL_ERROR "tests/dds_domains.cmake: domain ${_id} of ${_name} is outside 0..232")
  endif()
  list(APPEND _ids ${_id})
  set(RAMONE_DDS_DOMAIN_${_name} ${_id})
endforeach()

# Headers shared by tests ("tests/proto/test_domain.h").
add_library(ramone_test_support INTERFACE)
ramone_layer(ramone_test_support tests)

# ramone_test(<name>
#             SOURCES <file>... [LIBRARIES <target>...]   a GoogleTest program <name>
#           | COMMAND <command> [<arg>...]                 or a script test
#             [DDS_DOMAIN]         takes its id from tests/dds_domains.cmake (RAMONE_TEST_DOMAIN in
#                                  the environment, @DOMAIN@ in COMMAND)
#             [NEEDS <MACRO>=<target>...]  binaries the program runs: built first, their paths
#                                  compiled in as MACRO
#             [TIMEOUT <s>] [SKIP_RETURN_CODE <code>])
# The ctest name is <folder>.<name> for a DDS program and a script test (one ctest test: the
# cases of one program share its domain), <folder>.<Suite>.<Case> for every other program's
# cases; <folder> is the test's folder under tests/ with "/" as ".", e.g. worker.robot.
function(ramone_test name)
  cmake_parse_arguments(PARSE_ARGV 1 T "DDS_DOMAIN" "TIMEOUT;SKIP_RETURN_CODE"
                        "SOURCES;LIBRARIES;COMMAND;NEEDS")
  if(T_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "ramone_test(${name}): unknown arguments ${T_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT T_SOURCES AND NOT T_COMMAND)
    message(FATAL_ERROR "ramone_test(${name}): needs SOURCES or COMMAND")
  endif()
  file(RELATIVE_PATH folder ${RAMONE_TESTS_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  string(REPLACE "/" "." prefix "${folder}")
  set(test_name ${prefix}.${name})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set(env "CYCLONEDDS_URI=${RAMONE_TEST_DDS_URI}")
  set(domain "")
  if(T_DDS_DOMAIN)
    if(NOT DEFINED RAMONE_DDS_DOMAIN_${test_name})
      message(FATAL_ERROR "ramone_test(${name}): ${test_name} has no DDS domain in "
                          "tests/dds_domains.cmake")
    endif()
    set(domain ${RAMONE_DDS_DOMAIN_${test_name}})
    list(APPEND env "RAMONE_TEST_DOMAIN=${domain}")
  endif()

  if(T_SOURCES)
    add_executable(${name} ${T_SOURCES})
    target_link_libraries(${name} PRIVATE ${T_LIBRARIES} ramone_test_support GTest::gtest_main)
    ramone_warnings(${name})
    foreach(need IN LISTS T_NEEDS)
      string(REGEX MATCH "^([A-Za-z_][A-Za-z0-9_]*)=(.+)$" ok "${need}")
      if(NOT ok)
        message(FATAL_ERROR "ramone_test(${name}): NEEDS takes MACRO=target, got ${need}")
      endif()
      target_compile_definitions(${name} PRIVATE
                                 ${CMAKE_MATCH_1}="$<TARGET_FILE:${CMAKE_MATCH_2}>")
      add_dependencies(${name} ${CMAKE_MATCH_2})
    endforeach()
    if(T_DDS_DOMAIN)
      add_test(NAME ${test_name} COMMAND ${name})
    else()
      gtest_discover_tests(${name} TEST_PREFIX ${prefix}. DISCOVERY_TIMEOUT 60
                           PROPERTIES ENVIRONMENT "${env}" TIMEOUT ${T_TIMEOUT})
      return()
    endif()
  else()
    if(T_NEEDS)
      message(FATAL_ERROR "ramone_test(${name}): a script test names its binaries in COMMAND")
    endif()
    list(TRANSFORM T_COMMAND REPLACE "@DOMAIN@" "${domain}")
    add_test(NAME ${test_name} COMMAND ${T_COMMAND})
  endif()
  set_tests_properties(${test_name} PROPERTIES ENVIRONMENT "${env}" TIMEOUT ${T_TIMEOUT})
  if(DEFINED T_SKIP_RETURN_CODE)
    set_tests_properties(${test_name} PROPERTIES SKIP_RETURN_CODE ${T_SKIP_RETURN_CODE})
  endif()
endfunction()

# ramone_test_costs(<ctest name> <s> ...): the longest tests' usual run times on 2 cores, set in
# the folder that declares them. ctest starts the costliest tests first, and a fresh build has no
# timing history of its own (build/Testing/Temporary/CTestCostData.txt): without these the
# longest ones, declared last, would start last and finish alone.
function(ramone_test_costs)
  set(args ${ARGN})
  while(args)
    list(POP_FRONT args name cost)
    set_tests_properties(${name} PROPERTIES COST ${cost})
  endwhile()
endfunction()

foreach(dir sim control worker coordinator proto integration bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
