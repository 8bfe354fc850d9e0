# OpenVDB stays private: public headers carry plain types only (VoxelGrid is a pimpl).
# Debian's libopenvdb-dev ships its FindOpenVDB.cmake (it finds TBB, Blosc, zlib,
# Imath's half and Boost.iostreams as the installed library needs). Imported
# targets' include directories are SYSTEM, so OpenVDB's own warnings stay out of ours.
list(APPEND CMAKE_MODULE_PATH "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB")
find_package(OpenVDB REQUIRED)
find_package(PNG REQUIRED)
vantage_module(mapping PUBLIC_DEPS vantage::storage PRIVATE_DEPS OpenVDB::openvdb TBB::tbb PNG::PNG)
