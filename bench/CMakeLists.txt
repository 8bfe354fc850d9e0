find_package(benchmark REQUIRED)

# One benchmark binary per file bench/<name>_bench.cpp -> <name>_bench.
function(vantage_bench name)
  add_executable(${name}_bench ${name}_bench.cpp)
  target_link_libraries(${name}_bench PRIVATE ${ARGN} benchmark::benchmark vantage_warnings)
  target_compile_definitions(${name}_bench PRIVATE VANTAGE_SHARED_DATA="${VANTAGE_SHARED_DATA}")
endfunction()

if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/engine_bench.cpp")
  vantage_bench(engine vantage::engine)
endif()

# Not a timing benchmark: registration accuracy on finished missions' stores, two settings.
add_executable(batch_registration_ab batch_registration_ab.cpp)
target_link_libraries(batch_registration_ab PRIVATE vantage::registration vantage::storage vantage::engine
  nlohmann_json::nlohmann_json vantage_warnings)

if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/roadmap_bench.cpp")
  vantage_bench(roadmap vantage::planning)
endif()

if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/plan_views_bench.cpp")
  vantage_bench(plan_views vantage::planning)
endif()

# The store benchmark compares against PCL's binary PCD. PCL's CMake config drags in
# VTK, whose Debian config needs MPI targets; only pcl_common and pcl_io are used, so
# they are found directly.
find_path(PCL_INCLUDE_DIR pcl/io/pcd_io.h PATH_SUFFIXES pcl-1.13 pcl-1.12 pcl-1.11)
find_library(PCL_COMMON_LIBRARY pcl_common)
find_library(PCL_IO_LIBRARY pcl_io)
if(PCL_INCLUDE_DIR AND PCL_COMMON_LIBRARY AND PCL_IO_LIBRARY)
  vantage_bench(store vantage::storage)
  target_include_directories(store_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIR})
  target_link_libraries(store_bench PRIVATE ${PCL_IO_LIBRARY} ${PCL_COMMON_LIBRARY})
else()
  message(STATUS "PCL not found: bench/store_bench is not built")
endif()

# Voxel integration against OctoMap's insertPointCloud (liboctomap-dev).
find_package(octomap QUIET)
if(octomap_FOUND AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/voxel_bench.cpp")
  vantage_bench(voxel vantage::mapping TBB::tbb)
  target_include_directories(voxel_bench SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(voxel_bench PRIVATE ${OCTOMAP_LIBRARIES})
else()
  message(STATUS "OctoMap not found: bench/voxel_bench is not built")
endif()
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/nbv_bench.cpp")
  vantage_bench(nbv vantage::planning TBB::tbb)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tour_bench.cpp)
  vantage_bench(tour vantage::planning TBB::tbb)
endif()
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/sim_bench.cpp")
  vantage_bench(sim vantage::hw TBB::tbb)
  target_compile_definitions(sim_bench PRIVATE VANTAGE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/facade_coverage_bench.cpp")
  vantage_bench(facade_coverage vantage::hw vantage::planning TBB::tbb)
  target_compile_definitions(facade_coverage_bench PRIVATE VANTAGE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/tsdf_bench.cpp")
  vantage_bench(tsdf vantage::mapping vantage::hw TBB::tbb)
  target_compile_definitions(tsdf_bench PRIVATE VANTAGE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
# Pairwise ICP against pcl::IterativeClosestPoint(WithNormals); PCL's libraries found
# directly (its CMake config needs VTK/MPI), FLANN's headers come with libflann-dev.
find_library(PCL_REGISTRATION_LIBRARY pcl_registration)
find_library(PCL_FEATURES_LIBRARY pcl_features)
find_library(PCL_SEARCH_LIBRARY pcl_search)
find_library(PCL_KDTREE_LIBRARY pcl_kdtree)
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/icp_bench.cpp" AND PCL_INCLUDE_DIR AND PCL_REGISTRATION_LIBRARY
   AND PCL_FEATURES_LIBRARY AND PCL_SEARCH_LIBRARY AND PCL_KDTREE_LIBRARY AND PCL_COMMON_LIBRARY)
  vantage_bench(icp vantage::registration vantage::hw TBB::tbb)
  target_compile_definitions(icp_bench PRIVATE VANTAGE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_include_directories(icp_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIR})
  # GCC 12 -Warray-bounds false positive in Eigen's SSE code as pcl::NormalEstimation instantiates it.
  target_compile_options(icp_bench PRIVATE -Wno-array-bounds)
  target_link_libraries(icp_bench PRIVATE ${PCL_REGISTRATION_LIBRARY} ${PCL_FEATURES_LIBRARY}
    ${PCL_SEARCH_LIBRARY} ${PCL_KDTREE_LIBRARY} ${PCL_COMMON_LIBRARY})
endif()
# WiFi fingerprint search: inverted index against brute force on UJIIndoorLoc.
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/wifi_bench.cpp")
  vantage_bench(wifi vantage::localization TBB::tbb)
endif()
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/topo_localization_bench.cpp")
  vantage_bench(topo_localization vantage::jobs TBB::tbb)
  target_compile_definitions(topo_localization_bench PRIVATE VANTAGE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
