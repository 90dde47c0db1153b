# One folder per top-level folder, plus integration/ and bench/.
# Every test runs with the loopback Cyclone DDS config and a domain id of its own.
set(RAMONE_TEST_DDS_URI "file://${PROJECT_SOURCE_DIR}/deploy/cyclonedds/loopback.xml")

foreach(dir sim control worker coordinator proto integration bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
