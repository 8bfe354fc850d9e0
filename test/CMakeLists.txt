find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per module folder under test/: test/<module>/*.cpp -> <module>_tests.
function(vantage_module_tests module)
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp")
  if(NOT sources)
    return()
  endif()
  list(APPEND sources "${CMAKE_CURRENT_SOURCE_DIR}/test_support.cpp"
    "${CMAKE_CURRENT_SOURCE_DIR}/child_process.cpp")
  add_executable(${module}_tests ${sources})
  target_link_libraries(${module}_tests PRIVATE ${ARGN} GTest::gtest GTest::gtest_main
    vantage_warnings)
  target_include_directories(${module}_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_definitions(${module}_tests PRIVATE
    VANTAGE_SHARED_DATA="${VANTAGE_SHARED_DATA}"
    VANTAGE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    VANTAGE_CLI_PATH="$<TARGET_FILE:vantage>")
  add_dependencies(${module}_tests vantage)
  # Missions cache their coverage ceiling in the build folder, not in the user's cache.
  # Each test is labelled with its module (ctest -L jobs); a sanitizer build runs 2-20
  # times slower, so its tests get ten times the time.
  set(timeout 300)
  set(discovery 60)
  if(VANTAGE_SANITIZE)
    set(timeout 3000)
    set(discovery 600)
  endif()
  gtest_discover_tests(${module}_tests DISCOVERY_TIMEOUT ${discovery} PROPERTIES TIMEOUT ${timeout}
    LABELS ${module} ENVIRONMENT "VANTAGE_CACHE_DIR=${CMAKE_BINARY_DIR}/test-cache")
endfunction()

vantage_module_tests(engine vantage::engine nlohmann_json::nlohmann_json)
vantage_module_tests(storage vantage::storage PkgConfig::SQLITE3 nlohmann_json::nlohmann_json)
vantage_module_tests(hw vantage::hw TBB::tbb nlohmann_json::nlohmann_json)
vantage_module_tests(mapping vantage::mapping TBB::tbb)
target_link_libraries(mapping_tests PRIVATE vantage::hw)  # TSDF tests: simulator scans, surface truth
vantage_module_tests(planning vantage::planning)
vantage_module_tests(registration vantage::registration vantage::hw vantage::jobs TBB::tbb nlohmann_json::nlohmann_json)
vantage_module_tests(localization vantage::localization vantage::hw vantage::jobs)
vantage_module_tests(jobs vantage::jobs nlohmann_json::nlohmann_json)
vantage_module_tests(cli vantage::storage nlohmann_json::nlohmann_json)
if(VANTAGE_WITH_ROS)
  vantage_module_tests(ros vantage::ros vantage::jobs nlohmann_json::nlohmann_json)
  set_target_properties(ros_tests PROPERTIES CXX_STANDARD 17)  # ROS 1's headers (ros/CMakeLists.txt)
  # The node-robot protocol (ros/src/sim_protocol.hpp) is the module's own; its test reads
  # it, and the vantage_msgs headers gencpp made.
  target_include_directories(ros_tests PRIVATE "${PROJECT_SOURCE_DIR}/ros/src" "${PROJECT_BINARY_DIR}/ros/msg_include")
endif()

# find_package(Vantage) from another project, against an install of this build.
add_test(NAME Install.FindPackageConsumerLinksPlanning
  COMMAND ${CMAKE_COMMAND} -DBUILD=${CMAKE_BINARY_DIR} -DSRC=${CMAKE_SOURCE_DIR}
          -DWORK=${CMAKE_BINARY_DIR}/install-test -DSANITIZE=${VANTAGE_SANITIZE} -P ${CMAKE_CURRENT_SOURCE_DIR}/install/run_consumer.cmake)
set_tests_properties(Install.FindPackageConsumerLinksPlanning PROPERTIES TIMEOUT 600)
