# A separate CMake project that uses an installed Vantage through find_package: the
# test Install.FindPackageConsumer builds and runs it (see test/CMakeLists.txt).
cmake_minimum_required(VERSION 3.25)
project(vantage_consumer CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(Vantage REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE vantage::planning)
