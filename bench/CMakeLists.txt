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

# The store benchmark compares against PCL's binary PCD (PCL only here: it is heavy).
find_package(PCL 1.10 QUIET COMPONENTS common io)
if(PCL_FOUND)
  vantage_bench(store vantage::storage)
  target_include_directories(store_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(store_bench PRIVATE ${PCL_LIBRARIES})
else()
  message(STATUS "PCL not found: bench/store_bench is not built")
endif()
