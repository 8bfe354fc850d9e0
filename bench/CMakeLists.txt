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
